"""Sim: stepping, observations and state; Python controllers; proxemic.run."""

import json
import math

import numpy as np
import pytest

import proxemic
from pid_follower import PidFollower


def test_step_and_run_until_advance_the_clock():
    world = proxemic.shipped_world("straight_follow")
    sim = proxemic.Sim(world, seed=3)
    assert sim.time_s == 0.0
    assert sim.step()
    assert sim.time_s == pytest.approx(sim.dt_s, abs=1e-12)
    sim.run_until(1.0)
    # The first physics step at or after 1 s.
    assert 1.0 - 1e-9 <= sim.time_s < 1.0 + sim.dt_s


def test_observation_and_state_have_the_documented_shapes():
    world = proxemic.shipped_world("crowd_follow")
    sim = proxemic.Sim(world)
    sim.run_until(0.5)
    obs = sim.observation(robot=0)
    lidar = world.spec["sensing"]["lidar"]
    assert obs.lidar_ranges_m.shape == (lidar["beams"],)
    assert obs.lidar_bearings_rad.shape == (lidar["beams"],)
    hits = obs.lidar_ranges_m[np.isfinite(obs.lidar_ranges_m)]
    assert np.all((hits >= 0) & (hits <= lidar["range_m"] + 5 * lidar["noise_m"] + 1e-9))
    assert obs.obstacles.ndim == 2 and obs.obstacles.shape[1] == 3
    assert obs.target is not None and math.isfinite(obs.target.x_m)
    state = sim.state()
    people = 1 + sum(g["count"] for g in world.spec["crowd"]["groups"])
    assert state["people"].shape == (people, 3)
    assert len(state["people_ids"]) == people
    assert state["robots"].shape == (1, 3)
    assert np.all(np.isfinite(state["people"]))
    r = obs.robot
    assert state["robots"][0] == pytest.approx([r.x_m, r.y_m, r.theta_rad], abs=1e-12)
    with pytest.raises(IndexError):
        sim.observation(robot=1)


def test_a_python_pid_port_matches_the_builtin_pid_to_1e_9():
    base = proxemic.shipped_world("straight_follow")
    builtin = proxemic.run(base.with_controller("pid"))
    world = base.with_controller("external")
    ported = proxemic.run(world, controllers={"robot": PidFollower(world.spec["robot"]["model"])})
    a, b = builtin.trace, ported.trace
    assert len(a) == len(b) == builtin.summary["trace_rows"]
    for name in ["time_s", "robot_x_m", "robot_y_m", "robot_theta_rad", "robot_v_mps",
                 "robot_w_radps", "v_ref", "w_ref", "rho_m", "alpha_rad", "beta_rad"]:
        np.testing.assert_allclose(b[name], a[name], rtol=0, atol=1e-9, err_msg=name)
    assert ported.summary["controller"] == "external"


def test_a_callable_drives_an_external_robot_and_run_writes_the_cli_files(tmp_path):
    world = proxemic.shipped_world("straight").with_controller("external")
    world.set("run.duration_s", 2.0)
    ticks = []

    def forward(obs):
        ticks.append(obs.time_s)
        return (0.05, 0.0)

    result = proxemic.run(world, controllers={"robot": forward}, out=tmp_path)
    assert result.outcome == "completed"
    assert len(ticks) == len(result.trace)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["metrics"] == result.metrics
    header = (tmp_path / "trace.csv").read_text().splitlines()[0].split(",")
    assert list(result.trace.dtype.names) == header
    # Held v_d = 0.05 settles at v = v_d / psi2.
    psi2 = world.spec["robot"]["model"]["psi2"]
    assert np.all(result.trace["v_ref"] == 0.05)
    assert result.trace["robot_v_mps"][-1] == pytest.approx(0.05 / psi2, rel=0.1)


def test_a_controller_error_is_raised():
    world = proxemic.shipped_world("straight").with_controller("external")

    def broken(obs):
        raise ZeroDivisionError("inside the controller")

    with pytest.raises(ZeroDivisionError, match="inside the controller"):
        proxemic.run(world, controllers={"robot": broken})
    sim = proxemic.Sim(world, controllers={"robot": lambda obs: (0.0, 0.0, 0.0)})
    with pytest.raises(TypeError, match=r"\(v_d, w_d\)"):
        sim.step()


def test_external_robots_need_a_controller():
    world = proxemic.shipped_world("straight").with_controller("external")
    with pytest.raises(ValueError, match="external"):
        proxemic.Sim(world)
    with pytest.raises(ValueError, match="not a kind"):
        proxemic.Sim(proxemic.shipped_world("straight"), controllers={"robot": lambda o: (0, 0)})


def test_to_pandas_gives_the_trace_as_a_data_frame():
    pd = pytest.importorskip("pandas")
    world = proxemic.shipped_world("straight")
    world.set("run.duration_s", 1.0)
    result = proxemic.run(world)
    frame = result.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == list(result.trace.dtype.names)
    np.testing.assert_array_equal(frame["robot_x_m"].to_numpy(), result.trace["robot_x_m"])


def test_run_takes_a_seed_and_leaves_the_world_as_it_was():
    world = proxemic.shipped_world("crowd_follow")
    world.set("run.duration_s", 2.0)
    before = world.to_toml()
    a = proxemic.run(world, seed=5)
    world5 = proxemic.shipped_world("crowd_follow")
    world5.set("run.duration_s", 2.0)
    world5.set("run.seed", 5)
    b = proxemic.run(world5)
    assert world.to_toml() == before
    assert a.summary["seed"] == b.summary["seed"] == 5
    assert a.summary["metrics"] == b.summary["metrics"]


def test_robot_state_and_target_print_their_numbers():
    world = proxemic.shipped_world("straight").with_controller("external")
    sim = proxemic.Sim(world, controllers={"robot": lambda obs: (0.0, 0.0)})
    obs = sim.observation(0)
    assert repr(obs.robot).startswith("RobotState(x_m=")
    assert repr(obs.target).startswith("Target(x_m=")


def test_a_nan_command_is_reported_as_the_controllers_naming_the_tick():
    world = proxemic.shipped_world("straight").with_controller("external")
    world.set("run.duration_s", 1.0)
    with pytest.raises(ValueError, match=r"controller of robot \"robot\" returned .*NaN.* at the tick at t = "):
        proxemic.run(world, controllers={"robot": lambda obs: (float("nan"), 0.0)})


def test_a_missing_controller_is_explained_in_python_words():
    world = proxemic.shipped_world("straight").with_controller("external")
    with pytest.raises(ValueError, match=r"controllers=\{\"robot\": controller\}") as err:
        proxemic.Sim(world)
    assert "with_controllers" not in str(err.value)
    with pytest.raises(ValueError, match="pass its controller"):
        proxemic.run(world)


def test_metrics_mid_run_and_at_the_end_are_the_runs():
    world = proxemic.shipped_world("straight_follow")
    world.set("run.duration_s", 3.0)
    sim = proxemic.Sim(world)
    sim.run_until(1.5)
    mid = sim.metrics()
    assert 1.4 < mid["covered_s"] < 1.6
    sim.run_until(10.0)
    assert sim.metrics() == proxemic.run(world).metrics
    assert sim.metrics("robot") == sim.metrics(0)
    with pytest.raises(KeyError, match="no robot"):
        sim.metrics("robot_9")
    # observation() takes the ids that controllers= takes, as well as an index.
    assert sim.observation("robot").time_s == sim.observation(0).time_s


def _same_run(a, b):
    """Two sims run on to their ends the same: every pose at every 0.5 s, and the metrics."""
    while not a.finished:
        a.run_until(a.time_s + 0.5)
        b.run_until(b.time_s + 0.5)
        sa, sb = a.state(), b.state()
        assert sa["time_s"] == sb["time_s"]
        np.testing.assert_array_equal(sa["people"], sb["people"])
        np.testing.assert_array_equal(sa["robots"], sb["robots"])
    assert b.finished
    assert json.dumps(a.metrics()) == json.dumps(b.metrics())


def test_save_state_and_restore_go_on_as_the_run_would():
    world = proxemic.shipped_world("crowd_follow")
    world.set("run.duration_s", 4.0)
    sim = proxemic.Sim(world, seed=5)
    sim.run_until(1.7)
    state = sim.save_state()
    assert isinstance(state, bytes)
    restored = proxemic.Sim.restore(state)
    assert restored.time_s == sim.time_s
    _same_run(sim, restored)
    # Saved before the first step, the tick at t = 0 is still to come.
    fresh = proxemic.Sim(world, seed=5)
    _same_run(fresh, proxemic.Sim.restore(fresh.save_state()))


def test_restore_takes_python_controllers_and_refuses_damaged_state():
    world = proxemic.shipped_world("straight_follow").with_controller("external")
    world.set("run.duration_s", 3.0)
    sim = proxemic.Sim(world, controllers={"robot": lambda obs: (0.05, 0.01)})
    sim.run_until(1.0)
    state = sim.save_state()
    restored = proxemic.Sim.restore(state, controllers={"robot": lambda obs: (0.05, 0.01)})
    _same_run(sim, restored)
    with pytest.raises(ValueError, match="kind = \"external\""):
        proxemic.Sim.restore(state)
    damaged = bytearray(state)
    damaged[len(damaged) // 2] ^= 0xFF
    with pytest.raises(ValueError, match="damaged"):
        proxemic.Sim.restore(bytes(damaged))
    with pytest.raises(ValueError, match="not a proxemic checkpoint"):
        proxemic.Sim.restore(b"hello")


def test_a_python_controllers_run_is_drawn_into_an_animation(tmp_path):
    world = proxemic.shipped_world("straight_follow").with_controller("external")
    world.set("run.duration_s", 1.0)
    gif = tmp_path / "run.gif"
    result = proxemic.run(world, controllers={"robot": lambda obs: (0.05, 0.0)},
                          animation=str(gif), every_ticks=10, size=(160, 120))
    assert result.outcome == "completed"
    data = gif.read_bytes()
    assert data[:6] == b"GIF89a"
    # Width and height of the logical screen, then one image descriptor per frame: 50 ticks
    # in 1 s at 50 Hz, a frame every 10th from the first (ticks 0, 10, ..., 50).
    assert int.from_bytes(data[6:8], "little") == 160
    assert int.from_bytes(data[8:10], "little") == 120
    with pytest.raises(ValueError, match=".gif or .mp4"):
        proxemic.run(world, controllers={"robot": lambda obs: (0.0, 0.0)},
                     animation=str(tmp_path / "run.avi"))


def test_the_cli_renders_a_python_controllers_run_from_its_folder(tmp_path):
    import subprocess

    from conftest import ROOT

    binary = ROOT / "target" / "debug" / "proxemic"
    if not binary.exists():
        pytest.skip("no target/debug/proxemic (cargo build first)")
    world = proxemic.shipped_world("straight_follow").with_controller("external")
    world.set("run.duration_s", 2.0)
    model = world.spec["robot"]["model"]
    proxemic.run(world, controllers={"robot": PidFollower(model)}, out=str(tmp_path))
    assert (tmp_path / "world.toml").read_text() == world.to_toml()
    done = subprocess.run([str(binary), "render", str(tmp_path), "--size", "160x120"],
                          check=True, capture_output=True, text=True)
    assert (tmp_path / "animation.gif").read_bytes()[:6] == b"GIF89a"
    within = float(done.stdout.split("within ")[1].split(" ")[0])
    # Commands recorded to 6 decimals move a 2 s run by far less than a millimetre.
    assert within < 1e-3, done.stdout


def _pid_run(duration_s, out=None):
    """straight_follow with its robot driven by the Python PID port, run to `duration_s`."""
    world = proxemic.shipped_world("straight_follow").with_controller("external")
    world.set("run.duration_s", duration_s)
    model = world.spec["robot"]["model"]
    result = proxemic.run(world, controllers={"robot": PidFollower(model)}, out=out)
    return world, result


def _sim_frame(world, t_s, size):
    """The world run live to `t_s` with a fresh Python PID port, drawn by `Sim.render`."""
    sim = proxemic.Sim(world, controllers={"robot": PidFollower(world.spec["robot"]["model"])})
    sim.run_until(t_s)
    return sim.time_s, sim.render(size=size)


def test_a_runs_snapshot_is_the_live_run_drawn_at_that_time(tmp_path):
    from conftest import GOLDEN_LEVELS, mean_level_difference, read_png_rgb

    world, result = _pid_run(3.0)
    assert result.out is None
    # Edits after the run do not reach its replay.
    world.set("run.seed", 99)
    png = tmp_path / "t.png"
    drawn_s = result.snapshot(png, at_s=1.5, size=(320, 240))
    world.set("run.seed", result.summary["seed"])
    live_s, live = _sim_frame(world, 1.5, (320, 240))
    assert drawn_s == pytest.approx(live_s, abs=1e-12)
    snap = read_png_rgb(png)
    assert snap.shape == (240, 320, 3)
    assert len(np.unique(snap.reshape(-1, 3), axis=0)) > 10
    # The replay follows the recorded commands (6 decimals) within far less than a pixel, so
    # the two drawings agree as two drawings of one frame do.
    assert mean_level_difference(snap, live) < GOLDEN_LEVELS
    # At the end by default.
    assert result.snapshot(tmp_path / "end.png", size=(64, 48)) == pytest.approx(3.0, abs=0.01)


def test_a_runs_animation_shows_its_ticks_as_the_live_run_drew_them(tmp_path):
    from conftest import GOLDEN_LEVELS, in_gif_palette, mean_level_difference, read_gif_frames

    world, result = _pid_run(2.0)
    gif = tmp_path / "run.gif"
    frames = result.animation(gif, size=(160, 120))
    # A frame at t = 0 and every 5th control tick after it (the trace has a row per tick).
    ticks = len(result.trace)
    assert world.spec["run"]["control_hz"] == 240.0 and ticks == 481
    assert frames == (ticks - 1) // 5 + 1
    shown, palette = read_gif_frames(gif)
    assert len(shown) == frames and shown[0].shape == (120, 160, 3)
    assert len(np.unique(shown[-1].reshape(-1, 3), axis=0)) > 10
    # Its first and last frames are the live run's at 0 and 2 s, within the golden tolerance
    # once the live frames are put in the GIF's palette as its writer puts them.
    for index, t_s in [(0, 0.0), (-1, 2.0)]:
        _, live = _sim_frame(world, t_s, (160, 120))
        live = in_gif_palette(live, palette)
        assert mean_level_difference(shown[index], live) < GOLDEN_LEVELS, index
    # fps=24 at 240 Hz: every 10th tick.
    assert result.animation(tmp_path / "slow.gif", fps=24, size=(64, 48)) == (ticks - 1) // 10 + 1
    # Commands the trace holds exactly (6 decimals) replay bit for bit: the same file as the
    # run drew as it went.
    world.set("run.duration_s", 1.0)
    live_gif = tmp_path / "live.gif"
    exact = proxemic.run(world, controllers={"robot": lambda obs: (0.05, 0.0)},
                         animation=str(live_gif), every_ticks=5, size=(160, 120))
    exact.animation(tmp_path / "replayed.gif", size=(160, 120))
    assert (tmp_path / "replayed.gif").read_bytes() == live_gif.read_bytes()


def test_a_runs_animation_is_what_proxemic_render_writes_of_its_folder(tmp_path):
    import subprocess

    from conftest import ROOT

    binary = ROOT / "target" / "debug" / "proxemic"
    if not binary.exists():
        pytest.skip("no target/debug/proxemic to compare with (cargo build first)")
    world = proxemic.shipped_world("straight_follow")
    world.set("run.duration_s", 2.0)
    result = proxemic.run(world, out=str(tmp_path / "run"))
    gif = tmp_path / "run.gif"
    result.animation(gif, size=(160, 120))
    subprocess.run([str(binary), "render", str(tmp_path / "run"), "--size", "160x120",
                    "--out", str(tmp_path / "cli")], check=True, capture_output=True)
    assert (tmp_path / "cli" / "animation.gif").read_bytes() == gif.read_bytes()


def test_snapshot_and_animation_refuse_times_and_rates_outside_the_run(tmp_path):
    _, result = _pid_run(1.0)
    with pytest.raises(ValueError, match=r"at_s=1.5: the run lasted 1.0 s"):
        result.snapshot(tmp_path / "t.png", at_s=1.5)
    with pytest.raises(ValueError, match=r"fps=500: at most one frame per control tick"):
        result.animation(tmp_path / "a.gif", fps=500)
    with pytest.raises(ValueError, match=r"\.gif or \.mp4"):
        result.animation(tmp_path / "a.avi")
    with pytest.raises(ValueError, match="each side must be 16 to 8192"):
        result.snapshot(tmp_path / "t.png", size=(8, 8))
