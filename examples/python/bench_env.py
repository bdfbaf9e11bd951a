"""Environment steps per second: FollowEnv (one env), FollowVecEnv (2 and 8 envs) and Gymnasium's
CartPole-v1 as the Python floor, measured in the same run with random actions, medians of 3
interleaved rounds; and the cost of one control tick of a headless Rust run of the same world.

The random actions are drawn ahead, 100 at a time, so the rates are the environments' own:
what a policy costs is the agent's. `action_space.sample()` is timed on its own line (a
Gymnasium Box's costs about a quarter of a FollowEnv step).

    pip install ./crates/proxemic-py gymnasium   # a release build (pip builds one)
    python examples/python/bench_env.py [--seconds 3] [--world crowd_follow] [--envs 2,8]

A vector env steps its environments on min(N, cores) threads and waits for the slowest at
every step; with more environments than cores each thread steps several, so the wait for the
slowest and the per-call Python work are shared by more steps.
"""

import argparse
import statistics
import time

import gymnasium
import numpy as np

import proxemic
from proxemic.gym import FollowEnv, FollowVecEnv


def rate_single(env, seconds: float) -> float:
    """Env steps per second of a single env with random actions (resets included)."""
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    space = env.action_space
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        if isinstance(space, gymnasium.spaces.Discrete):
            actions = rng.integers(0, space.n, 100).tolist()
        else:
            actions = rng.uniform(space.low, space.high, (100, *space.shape)).astype(space.dtype)
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            steps += 1
            if terminated or truncated:
                env.reset()
    return steps / (time.perf_counter() - start)


def rate_vector(env, seconds: float) -> float:
    """Env steps per second (all envs counted) of a vector env with random actions."""
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    space = env.action_space
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for actions in rng.uniform(space.low, space.high, (100, *space.shape)):
            env.step(actions)
            steps += env.num_envs
    return steps / (time.perf_counter() - start)


def sample_cost_s(space, n: int = 20000) -> float:
    """Seconds per `space.sample()`."""
    space.seed(0)
    start = time.perf_counter()
    for _ in range(n):
        space.sample()
    return (time.perf_counter() - start) / n


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--world", default="crowd_follow")
    parser.add_argument("--envs", default="2,8", help="vector env sizes, comma-separated")
    args = parser.parse_args()
    sizes = [int(n) for n in args.envs.split(",")]
    world = proxemic.shipped_world(args.world)
    spec = world.spec
    people = len(spec["people"]) + sum(g["count"] for g in spec["crowd"]["groups"])
    follow = FollowEnv(world)
    vecs = [FollowVecEnv(n, world) for n in sizes]
    cartpole = gymnasium.make("CartPole-v1")
    # Interleaved rounds, so a change of the machine's load falls on all alike.
    rounds = [
        [rate_single(follow, args.seconds)]
        + [rate_vector(vec, args.seconds) for vec in vecs]
        + [rate_single(cartpole, args.seconds)]
        for _ in range(3)
    ]
    medians = [statistics.median(r[k] for r in rounds) for k in range(len(rounds[0]))]
    single, vectors, floor = medians[0], medians[1:-1], medians[-1]
    tick_s = statistics.median(proxemic.control_tick_cost_s(world) for _ in range(3))
    sample_s = sample_cost_s(follow.action_space)
    step_s = 1.0 / single
    print(f"world {args.world}: {people} people, physics {1 / spec['run']['dt_s']:.0f} Hz, "
          f"control {spec['run']['control_hz']:.0f} Hz")
    print(f"{'FollowEnv (1 env)':<28}{single:>12.0f} steps/s")
    for n, vec, vector in zip(sizes, vecs, vectors):
        label = f"FollowVecEnv ({n} envs)"
        print(f"{label:<28}{vector:>12.0f} steps/s  ({vector / single:.2f}x one env, "
              f"{vec.threads} threads)")
    print(f"{'CartPole-v1':<28}{floor:>12.0f} steps/s")
    print(f"{'Rust headless control tick':<28}{1 / tick_s:>12.0f} ticks/s  "
          f"({tick_s * 1e6:.1f} us; one env step costs {step_s / tick_s:.2f}x)")
    print(f"{'FollowEnv action_space.sample()':<28}{sample_s * 1e6:>12.1f} us  "
          f"(with it, FollowEnv {1 / (step_s + sample_s):.0f} steps/s)")


if __name__ == "__main__":
    main()
