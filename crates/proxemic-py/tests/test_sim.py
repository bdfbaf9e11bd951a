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
