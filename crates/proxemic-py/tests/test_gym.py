"""The Gymnasium environments."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import proxemic
from proxemic.gym import FollowEnv, FollowVecEnv


def short(world="crowd_follow", duration_s=3.0):
    w = proxemic.shipped_world(world)
    w.set("run.duration_s", duration_s)
    return w


def test_make_uses_the_default_crowd_world():
    env = gymnasium.make("proxemic/Follow-v0")
    obs, _ = env.reset(seed=1)
    assert env.unwrapped.world.name == "crowd_follow"
    assert obs.shape == env.observation_space.shape == (8 + 36,)


def test_check_env_passes():
    check_env(FollowEnv(short(), nearby_people=3), skip_render_check=True)


def test_observations_are_finite_in_the_space_and_of_the_documented_shape():
    env = FollowEnv(short(), lidar_sectors=12, nearby_people=4)
    obs, _ = env.reset(seed=5)
    assert obs.shape == (8 + 12 + 3 * 4,) and obs.dtype == np.float32
    env.action_space.seed(5)
    done = False
    while not done:
        assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.isfinite(reward) and reward <= 0.0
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
    # 50 Hz control over 1 s: 50 periods.
    assert steps == 50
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
    env = FollowEnv(short("crowd_follow", 20.0), w_collision=100.0)
    env.reset(seed=0)
    # Full speed ahead along y = 1.8 m ends at the east wall (x = 16 m) at the latest.
    ahead = np.array([env.action_space.high[0], 0.0])
    for _ in range(1000):
        _, reward, terminated, truncated, info = env.step(ahead)
        if terminated or truncated:
            break
    assert terminated and info["collisions"] >= 1
    assert reward <= -100.0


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
