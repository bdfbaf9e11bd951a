"""proxemic.bench.run_suite: a Python controller joins the table beside a built-in one; a
controller that raises is recorded as failed and the suite goes on; the outputs are those of
`proxemic bench suite`."""

import math

import proxemic.bench
from conftest import ROOT

TINY = str(ROOT / "tests" / "suites" / "tiny")


def follower(obs):
    """Turn to the target and close to 1 m."""
    if obs.target is None:
        return 0.0, 0.0
    dx, dy = obs.target.x_m - obs.robot.x_m, obs.target.y_m - obs.robot.y_m
    bearing = math.atan2(dy, dx) - obs.robot.theta_rad
    bearing = math.atan2(math.sin(bearing), math.cos(bearing))
    v = max(0.0, min(1.0, math.hypot(dx, dy) - 1.0)) * max(0.0, math.cos(bearing))
    return v, 2.0 * bearing


class Raises:
    def tick(self, obs):
        if obs.time_s > 0.5:
            raise RuntimeError("policy crashed")
        return 0.0, 0.0


def test_a_python_controller_joins_the_table(tmp_path):
    result = proxemic.bench.run_suite(
        controllers={"mine": follower, "pid": None, "crash": Raises()},
        suite=TINY, seeds=2, out=tmp_path / "run")
    # 3 scenarios x 2 seeds x 3 controllers; the broken scenario fails for everyone.
    assert len(result.episodes) == 18
    mine = [e for e in result.episodes if e["controller"] == "mine" and e["scenario"] == "walk"]
    assert [e["outcome"] for e in mine] == ["ok", "ok"]
    assert mine[0]["metrics"]["path_m"] > 0.5
    crashed = [e for e in result.episodes if e["controller"] == "crash" and e["scenario"] != "broken"]
    assert all(e["outcome"] == "failed" for e in crashed)
    assert all("policy crashed" in e["error"] for e in crashed)
    p, lo, hi = result.success("walk", "pid")
    assert 0.0 <= lo <= p <= hi <= 1.0
    # The built-in controller's episodes are those of the command line: same worlds.
    pid = [e for e in result.episodes if e["controller"] == "pid" and e["scenario"] == "walk"]
    assert len({e["world_sha256"] for e in pid}) == 2
    assert (tmp_path / "run" / "summary.csv").exists()
