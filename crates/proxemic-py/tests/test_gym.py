"""The Gymnasium environments."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import proxemic
from conftest import GOLDEN_LEVELS, ROOT, mean_level_difference, read_png_rgb
from proxemic.gym import EnvOptions, FollowEnv, FollowVecEnv


def short(world="crowd_follow", duration_s=3.0):
    w = proxemic.shipped_world(world)
    w.set("run.duration_s", duration_s)
    return w


def test_make_uses_the_default_crowd_world():
    env = gymnasium.make("proxemic/Follow-v0")
    obs, _ = env.reset(seed=1)
    assert env.unwrapped.world.name == "crowd_follow"
    assert obs.shape == env.observation_space.shape == (8 + 36,)


def info_period(env):
    """The longest step of env: ceil(physics steps per `action_repeat` control periods)."""
    run = env.world.spec["run"]
    periods = env.options.action_repeat
    return np.ceil(periods / (run["control_hz"] * run["dt_s"]) - 1e-9) * run["dt_s"]


def test_check_env_passes_with_warnings_as_errors(x_display, monkeypatch):
    import warnings

    # The checker makes an env in every declared mode, "human" too, which needs a display.
    monkeypatch.setenv("DISPLAY", x_display)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Through make, so that the checker can try the other render modes from the spec.
        for render_mode in (None, "rgb_array", "human"):
            env = gymnasium.make("proxemic/Follow-v0", world=short(), nearby_people=3,
                                 render_mode=render_mode, render_size=(64, 48))
            check_env(env.unwrapped)


def test_stable_baselines3_check_env_passes_with_warnings_as_errors():
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3.check_env(FollowEnv(short(), nearby_people=3))


def test_normalised_actions_reach_the_limits_and_zero_stops():
    env = FollowEnv(short())
    assert env.action_space.low.tolist() == [-1.0, -1.0]
    assert env.action_space.high.tolist() == [1.0, 1.0]
    raw = FollowEnv(short(), normalize_actions=False)
    # Velocities by default: the limits themselves, m/s and rad/s.
    assert raw.action_space.low == pytest.approx([-0.5, -2.0])
    assert raw.action_space.high == pytest.approx([1.5, 2.0])
    # References: the limits as model (2)'s steady references.
    model = env.world.spec["robot"]["model"]
    refs = FollowEnv(short(), normalize_actions=False, actions="reference")
    assert refs.action_space.low == pytest.approx([-model["psi2"] * 0.5, -model["psi4"] * 2.0])
    assert refs.action_space.high == pytest.approx([model["psi2"] * 1.5, model["psi4"] * 2.0])
    with pytest.raises(ValueError, match="actions='torque'"):
        FollowEnv(short(), actions="torque")
    # The same episode through both: a normalised action is the raw one scaled, side by side.
    for action in ([1.0, 0.0], [-1.0, -1.0], [0.5, 0.25], [0.0, 0.0], [3.0, -7.0]):
        a = np.clip(action, -1, 1)
        low, high = raw.options.command_bounds(raw.world)
        command = np.where(a >= 0, a * high, -a * low)
        env.reset(seed=2)
        raw.reset(seed=2)
        for _ in range(5):
            o1, r1, *_ = env.step(np.array(action))
            o2, r2, *_ = raw.step(command.astype(np.float64))
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2


def test_observation_bounds_are_finite_and_hold_every_observation():
    env = FollowEnv(short(duration_s=4.0), lidar_sectors=8, nearby_people=3)
    low, high = env.observation_space.low, env.observation_space.high
    assert np.all(np.isfinite(low)) and np.all(np.isfinite(high)) and np.all(low < high)
    range_m = env.world.spec["sensing"]["lidar"]["range_m"]
    assert high[8:16].tolist() == [np.float32(range_m)] * 8 and low[4] == 0 and high[4] == 1
    # No sample is older than the run.
    assert low[5] == 0 and high[5] == np.float32(env.world.spec["run"]["duration_s"])
    # A person's top speed bounds the target's velocity.
    assert high[2] == high[3] == np.float32(12.5)
    env.reset(seed=3)
    env.action_space.seed(3)
    ended = False
    while not ended:
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        ended = terminated or truncated


def test_a_step_is_0_1_s_by_default_and_one_period_jitters_as_documented():
    def step_times(world, **options):
        env = FollowEnv(world, **options)
        env.reset(seed=0)
        times = [0.0]
        ended = False
        while not ended:
            _, _, terminated, truncated, info = env.step(np.zeros(2))
            times.append(info["time_s"])
            ended = terminated or truncated
        return np.array(times)

    # By default a step is five 50 Hz periods: 24 physics steps of 1/240 s, exactly 0.1 s.
    times = step_times(short(duration_s=1.0))
    np.testing.assert_allclose(np.diff(times), 0.1, rtol=0, atol=1e-12)
    # One period, 50 Hz control on 240 Hz physics: 4 or 5 steps, within half a step of k / 50.
    times = step_times(short(duration_s=1.0), action_repeat=1)
    assert set(np.round(np.diff(times) * 240).astype(int)) == {4, 5}
    k = np.arange(len(times))
    assert np.max(np.abs(times - k / 50)) <= 0.5 / 240 + 1e-12
    # At 250 Hz physics one period is exactly 0.02 s.
    world = short(duration_s=1.0)
    world.set("run.dt_s", 0.004)
    np.testing.assert_allclose(np.diff(step_times(world, action_repeat=1)), 0.02, rtol=0,
                               atol=1e-12)


def test_rgb_array_frames_are_the_cli_snapshots(tmp_path):
    import os
    import subprocess

    binary = ROOT / "target" / "debug" / "proxemic"
    env = FollowEnv(short("straight_follow", 3.0), render_mode="rgb_array",
                    render_size=(320, 240))
    env.reset(seed=1)
    first = env.render()
    assert first.shape == (240, 320, 3) and first.dtype == np.uint8
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 10
    assert FollowEnv(short()).render() is None
    # A Sim of the same world, run to 1 s with the world's own controller, drawn as the CLI
    # draws it.
    world = short("straight_follow", 3.0)
    world.set("run.seed", 1)
    sim = proxemic.Sim(world)
    sim.run_until(1.0)
    frame = sim.render(size=(320, 240))
    assert frame.shape == (240, 320, 3)
    if not binary.exists():
        pytest.skip("no target/debug/proxemic to compare with (cargo build first)")
    path = tmp_path / "w.toml"
    path.write_text(world.to_toml())
    out = tmp_path / "snap.png"
    subprocess.run([str(binary), "snapshot", str(path), "--at", "1.0", "--size", "320x240",
                    "--out", str(out)], check=True, capture_output=True,
                   env={**os.environ, "NO_COLOR": "1"})
    snap = read_png_rgb(out)
    assert snap.shape == frame.shape
    assert mean_level_difference(snap, frame) < GOLDEN_LEVELS


def test_observations_are_finite_in_the_space_and_of_the_documented_shape():
    env = FollowEnv(short(), lidar_sectors=12, nearby_people=4)
    obs, _ = env.reset(seed=5)
    assert obs.shape == (8 + 12 + 3 * 4,) and obs.dtype == np.float32
    env.action_space.seed(5)
    done = False
    while not done:
        assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        # At most the following reward of a perfect period.
        assert np.isfinite(reward) and reward <= env.options.w_follow * info_period(env) + 1e-9
        done = terminated or truncated
    # Target seen flag, time since seen, and lidar within range.
    assert obs[4] in (0.0, 1.0)
    assert obs[5] >= 0.0
    range_m = env.world.spec["sensing"]["lidar"]["range_m"]
    assert np.all((obs[8:20] >= 0) & (obs[8:20] <= range_m))


def test_truncated_at_the_worlds_duration():
    env = FollowEnv(short(duration_s=1.0))
    env.reset(seed=0)
    steps = 0
    while True:
        _, _, terminated, truncated, info = env.step(np.zeros(2))
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated
    # Five periods of 50 Hz control a step, over 1 s: 10 steps.
    assert steps == 10
    assert info["time_s"] == pytest.approx(1.0, abs=1e-9)


def rollout(env, seed, steps=60):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(0)
    out = [obs]
    for _ in range(steps):
        a = rng.uniform(env.action_space.low, env.action_space.high)
        obs, r, terminated, truncated, _ = env.step(a)
        out.append(np.append(obs, r))
        if terminated or truncated:
            break
    return out


def test_a_seeded_episode_repeats_exactly_and_seeds_differ():
    env = FollowEnv(short(), nearby_people=3)
    a, b = rollout(env, 7), rollout(env, 7)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    c = rollout(env, 8)
    # Another seed places the crowd elsewhere: the nearby people differ from the start.
    assert not np.array_equal(a[0], c[0])


def test_a_collision_terminates_with_the_collision_penalty():
    # References (the default): velocity actions at full speed bring the robot to rest
    # against the wall without a counted contact (docs/python.md).
    env = FollowEnv(short("crowd_follow", 20.0), w_collision=100.0, terminate_on_collision=True,
                    actions="reference")
    env.reset(seed=0)
    # Full speed ahead along y = 1.8 m ends at the east wall (x = 16 m) at the latest.
    ahead = np.array([env.action_space.high[0], 0.0])
    for _ in range(1000):
        _, reward, terminated, truncated, info = env.step(ahead)
        if terminated or truncated:
            break
    assert terminated and info["collisions"] >= 1
    assert reward <= -100.0


def test_by_default_a_collision_is_counted_and_the_episode_runs_on():
    env = FollowEnv(short("crowd_follow", 20.0), actions="reference")
    env.reset(seed=0)
    ahead = np.array([env.action_space.high[0], 0.0])
    steps, hit = 0, None
    while True:
        _, reward, terminated, truncated, info = env.step(ahead)
        steps += 1
        if info["collisions"] and hit is None:
            hit = reward
        if terminated or truncated:
            break
    # The wall is met, charged, and the episode still lasts the world's 20 s, in 0.1 s steps.
    assert hit is not None and hit <= -env.options.w_collision + env.options.w_follow * info_period(env)
    assert truncated and not terminated and steps == 200


class ObsPid:
    """The `pid` follower's law on the env's observation (target in the robot frame, odometry),
    giving the model's references [v_d, w_d] (``normalize_actions=False``)."""

    def __init__(self, model, rho_d_m=1.0, dt_s=0.02):
        self.model, self.rho_d_m, self.dt_s = model, rho_d_m, dt_s
        self.last, self.integral = None, 0.0

    def __call__(self, obs):
        x, y = float(obs[0]), float(obs[1])
        if obs[4] == 0.0 and x == 0.0 and y == 0.0:
            return np.zeros(2)
        e = (np.hypot(x, y) - self.rho_d_m, np.arctan2(y, x))
        self.integral = float(np.clip(self.integral + e[0] * self.dt_s, -5.0, 5.0))
        rate = (0.0, 0.0) if self.last is None else (
            (e[0] - self.last[0]) / self.dt_s, (e[1] - self.last[1]) / self.dt_s)
        self.last = e
        push = e[0] + 0.1 * self.integral + 0.1 * rate[0]
        v = float(np.clip(np.cos(e[1]) * push + float(obs[2]), -0.5, 1.5))
        w = float(np.clip(2.0 * e[1] + 0.1 * rate[1], -2.0, 2.0))
        m = self.model
        return np.array([m["psi2"] * v + m["psi1"] * (v - float(obs[6])) / 0.2,
                         m["psi4"] * w + m["psi3"] * (w - float(obs[7])) / 0.2])


def test_the_default_reward_ranks_following_above_standing_still_and_random_actions():
    # The requirement: a default reward that rewards following. A follower must earn
    # more than a robot that stands (and so falls behind) and than random actions.
    world = short("crowd_follow", 10.0)
    env = FollowEnv(world, normalize_actions=False, actions="reference", action_repeat=1)
    model = world.spec["robot"]["model"]
    rng = np.random.default_rng(3)
    policies = {
        "follow": lambda: ObsPid(model),
        "stand": lambda: (lambda obs: np.zeros(2)),
        "random": lambda: (lambda obs: rng.uniform(env.action_space.low, env.action_space.high)),
    }
    returns = {}
    for name, make in policies.items():
        total = 0.0
        for seed in (0, 1):
            policy, (obs, _) = make(), env.reset(seed=seed)
            while True:
                obs, reward, terminated, truncated, _ = env.step(policy(obs))
                total += reward
                if terminated or truncated:
                    break
        returns[name] = total / 2
    assert returns["follow"] > max(returns["stand"], returns["random"]) + 1.0, returns
    # Following earns: more than half the perfect following reward of the 10 s.
    assert returns["follow"] > 0.5 * env.options.w_follow * 10.0, returns


def test_the_approach_term_is_the_change_in_the_distance_error():
    # Only the approach term, on a robot that stands while the target of straight_follow
    # walks straight away from it at 0.8 m/s for the run's 20 s. The term's per-step values
    # are the error's decrease, so their sum telescopes to the first error less the last:
    # -(rho_last - rho_first), about -0.8 m per second walked, where a term that charged the
    # error itself (its integral) would sum to about -170.
    only = dict(w_follow=0.0, w_distance=0.0, w_bearing=0.0, w_intimate=0.0, w_entry=0.0,
                w_collision=0.0, w_approach=1.0)
    env = FollowEnv("straight_follow", metrics=True, **only)
    env.reset(seed=1)
    rewards = []
    while True:
        _, reward, terminated, truncated, _ = env.step(np.zeros(2))
        rewards.append(reward)
        if terminated or truncated:
            break
    # The distance only grows: no step closes it.
    assert max(rewards) <= 1e-9
    rho_first = env.metrics()["following"]["min_rho_m"]
    assert rho_first == pytest.approx(np.hypot(3.0 - 1.0, 3.0 - 2.2), abs=1e-6)
    # The target starts at (3, 3) and the robot stands at (1, 2.2): after 20 s at 0.8 m/s the
    # target is at x = 19 m. The last sample comes before the last 1/240 s physics step, so
    # within two steps' walk (0.8 m/s x 2/240 s) of that.
    rho_last = np.hypot(3.0 + 0.8 * 20.0 - 1.0, 3.0 - 2.2)
    assert sum(rewards) == pytest.approx(-(rho_last - rho_first), abs=0.8 * 2.0 / 240.0)


def standing_return(**weight):
    """The return of straight_follow's robot standing still (seed 1) under the one reward
    term of `weight`, every other weight 0."""
    only = dict(w_follow=0.0, w_distance=0.0, w_bearing=0.0, w_intimate=0.0, w_entry=0.0,
                w_collision=0.0, w_approach=0.0, **weight)
    env = FollowEnv("straight_follow", **only)
    env.reset(seed=1)
    total = 0.0
    while True:
        _, reward, terminated, truncated, _ = env.step(np.zeros(2))
        total += reward
        if terminated or truncated:
            return total


def test_the_place_term_is_the_change_in_the_distance_to_the_point_behind():
    # As the approach term, on the place rho_d = 1 m straight behind the target: the robot
    # stands at (1, 2.2) while the target walks from (3, 3) along +x, so the point behind it
    # goes from (2, 3) to (18, 3) in the 20 s, and the sum is the first distance to it less
    # the last (within two physics steps' walk, as above). Off by default.
    assert EnvOptions().w_place == 0.0
    total = standing_return(w_place=1.0)
    first = np.hypot(2.0 - 1.0, 3.0 - 2.2)
    last = np.hypot(18.0 - 1.0, 3.0 - 2.2)
    assert total == pytest.approx(-(last - first), abs=0.8 * 2.0 / 240.0)


def test_the_place_following_reward_pays_for_seconds_near_the_point_behind():
    # Only the place-following term, on the standing robot of straight_follow: the point
    # rho_d = 1 m behind the target starts at (2, 3), 1.28 m from the robot at (1, 2.2), and
    # leaves the 1.5 m band after 0.34 s, so the term sums 1 - d(t)/1.5 over those seconds
    # (the target walks +x at 0.8 m/s): about half of 0.15 x 0.34 s. Within two physics steps
    # of that integrand (at most 0.15 per second). Off by default.
    assert EnvOptions().w_follow_place == 0.0
    total = standing_return(w_follow_place=1.0)
    dt = 1.0 / 240.0
    t = np.arange(0.0, 1.0, dt)
    distance = np.hypot(1.0 + 0.8 * t, 0.8)
    expected = float(np.sum(np.clip(1.0 - distance / 1.5, 0.0, None)) * dt)
    assert 0.02 < expected < 0.03
    assert total == pytest.approx(expected, abs=2 * dt * 0.15)


def test_action_repeat_holds_an_action_for_that_many_control_periods():
    # Five 50 Hz periods are 24 physics steps of 1/240 s: one step of the repeating env is
    # exactly 0.1 s, five steps of the single-period env with the same action, its reward
    # their sum, and its episode a fifth as many steps.
    rng = np.random.default_rng(3)
    actions = rng.uniform(-1.0, 1.0, size=(400, 2)).astype(np.float32)
    five = FollowEnv(short(duration_s=2.0), action_repeat=5, actions="velocity")
    one = FollowEnv(short(duration_s=2.0), actions="velocity", action_repeat=1)
    assert five.metadata["render_fps"] == pytest.approx(10.0)
    obs5, _ = five.reset(seed=4)
    obs1, _ = one.reset(seed=4)
    steps = 0
    for k, action in enumerate(actions):
        obs5, r5, term5, trunc5, info5 = five.step(action)
        total = 0.0
        for _ in range(5):
            obs1, r1, term1, trunc1, info1 = one.step(action)
            total += r1
            if term1 or trunc1:
                break
        steps += 1
        np.testing.assert_array_equal(obs5, obs1)
        assert r5 == pytest.approx(total, abs=1e-9)
        assert info5["time_s"] == pytest.approx(0.1 * (k + 1), abs=1e-9)
        assert (term5, trunc5) == (term1, trunc1)
        if term5 or trunc5:
            break
    assert steps == 20
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="action_repeat"):
            FollowEnv(short(), action_repeat=bad)


def test_the_vector_env_matches_single_envs():
    vec = FollowVecEnv(2, short())
    singles = [FollowEnv(short()), FollowEnv(short())]
    obs, _ = vec.reset(seed=10)
    # The vector env seeds environment i with seed + i.
    first = [env.reset(seed=10 + i)[0] for i, env in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.stack(first))
    rng = np.random.default_rng(1)
    for _ in range(30):
        actions = rng.uniform(vec.single_action_space.low, vec.single_action_space.high, (2, 2))
        vo, vr, vterm, vtrunc, vinfo = vec.step(actions)
        for i, env in enumerate(singles):
            o, r, term, trunc, info = env.step(actions[i])
            np.testing.assert_array_equal(vo[i], o)
            assert vr[i] == r and vterm[i] == term and vtrunc[i] == trunc
            # Info per environment, with the single env's keys and Gymnasium's masks.
            for key, value in info.items():
                assert vinfo[key][i] == value and vinfo["_" + key][i], key


def test_the_vector_envs_reset_rule_is_the_single_envs():
    # The command: env i of FollowVecEnv(2).reset(seed=10) is FollowEnv().reset(seed=10 + i).
    vec_obs, vec_info = FollowVecEnv(2, short()).reset(seed=10)
    for i in range(2):
        obs, info = FollowEnv(short()).reset(seed=10 + i)
        np.testing.assert_array_equal(vec_obs[i], obs)
        assert info["seed"] == 10 + i == vec_info["seed"][i]
    # options={"world_seed": n} is honoured by both, and wins over seed for the world.
    a, _ = FollowEnv(short()).reset(seed=3, options={"world_seed": 11})
    b, _ = FollowEnv(short()).reset(seed=11)
    np.testing.assert_array_equal(a, b)
    v, _ = FollowVecEnv(2, short()).reset(options={"world_seed": 10})
    np.testing.assert_array_equal(v, vec_obs)
    for env in (FollowEnv(short()), FollowVecEnv(2, short())):
        with pytest.raises(ValueError, match="unknown reset option"):
            env.reset(options={"wold_seed": 1})
        with pytest.raises(ValueError, match="integer >= 0"):
            env.reset(options={"world_seed": -1})


def test_the_vector_env_autoresets_as_single_envs_reset_with_its_seeds():
    # Three envs on the worker threads (uneven over two cores), episodes of 15 steps: each
    # environment is stepped and reset exactly as a single one would be.
    n, seed = 3, 20
    vec = FollowVecEnv(n, short(duration_s=0.3), nearby_people=2)
    singles = [FollowEnv(short(duration_s=0.3), nearby_people=2) for _ in range(n)]
    obs, _ = vec.reset(seed=seed)
    next_seed = [seed + i for i in range(n)]
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(obs[i], env.reset(seed=next_seed[i])[0])
        next_seed[i] += n
    ended = [False] * n
    rng = np.random.default_rng(2)
    resets = 0
    for _ in range(40):
        actions = rng.uniform(vec.single_action_space.low, vec.single_action_space.high, (n, 2))
        vo, vr, vterm, vtrunc, _ = vec.step(actions)
        for i, env in enumerate(singles):
            if ended[i]:
                o, r, term, trunc = env.reset(seed=next_seed[i])[0], 0.0, False, False
                next_seed[i] += n
                resets += 1
            else:
                o, r, term, trunc, _ = env.step(actions[i])
            ended[i] = term or trunc
            np.testing.assert_array_equal(vo[i], o)
            assert vr[i] == r and vterm[i] == term and vtrunc[i] == trunc
    assert resets >= n


def test_an_env_pickles_to_one_that_gives_the_same_episode():
    import copy
    import pickle

    env = FollowEnv(short(), nearby_people=2, w_distance=2.0)
    for twin in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        a, b = rollout(env, 5), rollout(twin, 5)
        assert len(a) == len(b)
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)
    vec = FollowVecEnv(2, short())
    twin = pickle.loads(pickle.dumps(vec))
    np.testing.assert_array_equal(vec.reset(seed=4)[0], twin.reset(seed=4)[0])


def test_stepping_a_finished_episode_or_before_reset_raises():
    env = FollowEnv(short(duration_s=0.2))
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(env.action_space.sample())
    env.reset(seed=1)
    ended = False
    while not ended:
        _, _, terminated, truncated, _ = env.step(np.zeros(2))
        ended = terminated or truncated
    with pytest.raises(RuntimeError, match="episode has ended"):
        env.step(np.zeros(2))
    env.reset(seed=1)
    env.step(np.zeros(2))


def test_velocity_actions_are_reached_within_the_response_time_and_references_lag():
    # On the model plant, a velocity action is reached as a first-order response of time
    # constant 1 / (psi2/psi1 + 1/0.2 s) for v (0.12 s) and 1 / (psi4/psi3 + 1/0.2 s) for w
    # (0.17 s): after 2 s (12 time constants, 100 ticks of 50 Hz) within 1e-3 of the action.
    # As references the same numbers go through the model's own lags (0.3 s and 1 s): w is
    # still under half its steady value 0.5 s in (1 - e^-0.5 = 0.39 of it).
    world = short("crowd_follow", 4.0)
    world.set("plant", "model")
    fast = FollowEnv(world, normalize_actions=False, actions="velocity", action_repeat=1)
    obs, _ = fast.reset(seed=1)
    for _ in range(100):
        obs, *_ = fast.step(np.array([0.8, 0.5]))
    assert obs[6] == pytest.approx(0.8, abs=1e-3) and obs[7] == pytest.approx(0.5, abs=1e-3)
    model = world.spec["robot"]["model"]
    lagging = FollowEnv(world, normalize_actions=False, actions="reference", action_repeat=1)
    lagging.reset(seed=1)
    fast.reset(seed=1)
    for _ in range(25):
        slow_obs, *_ = lagging.step(np.array([model["psi2"] * 0.8, model["psi4"] * 0.5]))
        fast_obs, *_ = fast.step(np.array([0.8, 0.5]))
    assert slow_obs[7] < 0.5 * 0.5 < 0.9 * 0.5 < fast_obs[7]


def test_an_episodes_metrics_are_those_of_proxemic_run_with_the_same_commands():
    # The fairness: a policy is scored with the metrics the built-in controllers get.
    world = short("crowd_follow", 2.0)
    env = FollowEnv(world, metrics=True, normalize_actions=False, terminate_on_collision=False,
                    actions="reference")
    with pytest.raises(RuntimeError, match="metrics=True"):
        FollowEnv(world).metrics()
    env.reset(seed=4)
    ended = False
    while not ended:
        _, _, terminated, truncated, _ = env.step(np.array([0.05, 0.01]))
        ended = terminated or truncated
    external = world.with_controller("external")
    ran = proxemic.run(external, controllers={"robot": lambda obs: (0.05, 0.01)}, seed=4)
    assert env.metrics() == ran.metrics


# Run under Xvfb in a process of its own (winit makes one event loop per process): a few
# steps in human mode, the window's own picture read back from its surface, then close.
_HUMAN_SCRIPT = r"""
import json, sys, time
import numpy as np
import proxemic
from proxemic.gym import FollowEnv

def world():
    w = proxemic.shipped_world("straight_follow")
    w.set("run.duration_s", 3.0)
    return w

env = FollowEnv(world(), render_mode="human", render_size=(320, 240))
twin = FollowEnv(world(), render_mode="rgb_array", render_size=(320, 240))
env.reset(seed=1)
twin.reset(seed=1)
opened = env._window.is_open
size = env._window.size
start = time.perf_counter()
for _ in range(10):
    env.step(np.array([0.5, 0.1]))
    twin.step(np.array([0.5, 0.1]))
stepped_s = time.perf_counter() - start
returned = env.render()
shown = env._window.draw_and_read_back(env._core)
expected = twin.render()
env.close()
print(json.dumps({
    "opened": opened, "size": size, "returned_none": returned is None,
    "difference": float(np.mean(np.abs(shown.astype(int) - expected.astype(int)))),
    "colours": int(len(np.unique(shown.reshape(-1, 3), axis=0))),
    "stepped_s": stepped_s, "fps": env.metadata["render_fps"],
    "closed": env._window is None,
}))
"""


def test_human_mode_shows_the_episode_in_a_window_under_xvfb(tmp_path):
    import json
    import os
    import shutil
    import subprocess
    import sys

    # As the viewer's window test: CI installs xvfb and xauth; without them this fails.
    assert shutil.which("xvfb-run"), (
        "xvfb-run is missing: install the apt packages `xvfb xauth` (CI must); this test "
        "needs a real X server"
    )
    script = tmp_path / "human.py"
    script.write_text(_HUMAN_SCRIPT)
    runtime = tmp_path / "runtime"
    runtime.mkdir(mode=0o700)
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    done = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 1024x768x24", sys.executable, str(script)],
        capture_output=True, text=True, timeout=300,
        env={**env, "XDG_RUNTIME_DIR": str(runtime)},
    )
    assert done.returncode == 0, done.stdout + done.stderr
    got = json.loads(done.stdout.strip().splitlines()[-1])
    assert got["opened"] and got["size"] == [320, 240]
    assert got["returned_none"] and got["closed"]
    assert got["colours"] > 10
    # The window shows what rgb_array returns for the same episode, within the golden
    # tolerance (the same renderer on the same adapter, drawn into the window's surface).
    assert got["difference"] < GOLDEN_LEVELS, got
    # Ten steps paced to render_fps take at least nine frame periods.
    assert got["stepped_s"] >= 9 / got["fps"], got


def test_human_mode_without_a_display_says_so_and_points_to_rgb_array(monkeypatch):
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"):
        monkeypatch.delenv(name, raising=False)
    with pytest.raises(RuntimeError, match=r"DISPLAY.*render_mode=\"rgb_array\""):
        FollowEnv(short(), render_mode="human")
    with pytest.raises(RuntimeError, match="no display"):
        gymnasium.make("proxemic/Follow-v0", render_mode="human")
    assert "human" in FollowEnv.metadata["render_modes"]
