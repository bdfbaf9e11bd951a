"""A real JuPedSim run replayed by proxemic (skipped where jupedsim is not installed)."""

import pytest

import proxemic

pytest.importorskip("jupedsim")

from jupedsim_replay_check import TOLERANCE_M, replay_check  # noqa: E402  (scripts/)


def test_a_jupedsim_crowd_is_replayed_where_jupedsim_put_it():
    def run_world(world_path, out):
        proxemic.run(proxemic.load_world(str(world_path)), out=str(out))

    checked, total, mismatches = replay_check(run_world)
    assert mismatches == [], f"off by more than {TOLERANCE_M} m: {mismatches[:5]}"
    # The run lasts to JuPedSim's last frame and its 50 Hz ticks fall on every one of the
    # 10 fps frames: every sample has its trace row.
    assert checked == total > 0
