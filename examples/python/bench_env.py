"""Environment steps per second: FollowEnv (one env), FollowVecEnv (2 and 8 envs), one FollowEnv
process per core at once (what the machine's cores give: the ceiling of any vector env), and
Gymnasium's CartPole-v1 as the Python floor, measured in the same run with random actions,
medians of interleaved rounds; and the cost of one control tick of a headless Rust run of the
same world.

The random actions are drawn ahead, 100 at a time, so the rates are the environments' own:
what a policy costs is the agent's. `action_space.sample()` is timed on its own line (a
Gymnasium Box's costs about a quarter of a FollowEnv step).

    pip install ./crates/proxemic-py gymnasium   # a release build (pip builds one)
    python examples/python/bench_env.py [--seconds 3] [--rounds 3] [--world crowd_follow] [--envs 2,8]

A vector env steps its environments on min(N, cores) threads and waits for the slowest at
every step. With as many environments as cores, that wait alone caps it below N times one env
(the "lockstep bound" line: steps of a crowd world vary by tens of percent); with more
environments than cores each thread steps several, so the wait for the last one and the
per-call Python work are shared by more steps.
"""

import argparse
import multiprocessing
import os
import statistics
import time

import gymnasium
import numpy as np

import proxemic
from proxemic.gym import FollowEnv, FollowVecEnv

# A step of one control period with the model's references: the unit the goals (a step
# against a headless tick) are stated in, and the one the earlier numbers were measured in
# (the env's default step is five periods of velocity actions).
ONE_PERIOD = {"action_repeat": 1, "actions": "reference"}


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


def lockstep_bound(world, n: int, seconds: float) -> float:
    """The most n envs on n threads can give over one env when every call waits for the
    slowest: n mean(t) / mean(max t), from the step times of n FollowEnvs stepped in turn."""
    envs = [FollowEnv(world, **ONE_PERIOD) for _ in range(n)]
    for i, env in enumerate(envs):
        env.reset(seed=i)
    rng = np.random.default_rng(0)
    space = envs[0].action_space
    rows, start = [], time.perf_counter()
    while time.perf_counter() - start < seconds:
        for actions in rng.uniform(space.low, space.high, (100, n, *space.shape)):
            row = []
            for env, action in zip(envs, actions):
                t = time.perf_counter()
                _, _, terminated, truncated, _ = env.step(action)
                row.append(time.perf_counter() - t)
                if terminated or truncated:
                    env.reset()
            rows.append(row)
    times = np.array(rows)
    return n * times.mean() / times.max(axis=1).mean()


def _process_loop(world_name: str, conn) -> None:
    """A FollowEnv in its own process: one rate_single(seconds) per request, until None."""
    env = FollowEnv(proxemic.shipped_world(world_name), **ONE_PERIOD)
    conn.send("ready")
    while (seconds := conn.recv()) is not None:
        conn.send(rate_single(env, seconds))


class Processes:
    """FollowEnvs in separate processes, started once and measured all at once: the machine's
    own scaling, with nothing shared but the hardware."""

    def __init__(self, world_name: str, n: int):
        ctx = multiprocessing.get_context("spawn")
        self.conns, self.procs = [], []
        for _ in range(n):
            ours, theirs = ctx.Pipe()
            proc = ctx.Process(target=_process_loop, args=(world_name, theirs), daemon=True)
            proc.start()
            self.conns.append(ours)
            self.procs.append(proc)
        for conn in self.conns:
            assert conn.recv() == "ready"

    def rate(self, seconds: float) -> float:
        """Steps per second of all the processes together."""
        for conn in self.conns:
            conn.send(seconds)
        return sum(conn.recv() for conn in self.conns)

    def close(self) -> None:
        for conn, proc in zip(self.conns, self.procs):
            conn.send(None)
            proc.join()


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
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--envs", default="2,8", help="vector env sizes, comma-separated")
    args = parser.parse_args()
    sizes = [int(n) for n in args.envs.split(",")]
    world = proxemic.shipped_world(args.world)
    spec = world.spec
    people = len(spec["people"]) + sum(g["count"] for g in spec["crowd"]["groups"])
    follow = FollowEnv(world, **ONE_PERIOD)
    vecs = [FollowVecEnv(n, world, **ONE_PERIOD) for n in sizes]
    cartpole = gymnasium.make("CartPole-v1")
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    processes = Processes(args.world, cores)
    # Interleaved rounds, so a change of the machine's load falls on all alike.
    rounds = [
        [rate_single(follow, args.seconds)]
        + [rate_vector(vec, args.seconds) for vec in vecs]
        + [processes.rate(args.seconds), rate_single(cartpole, args.seconds)]
        for _ in range(args.rounds)
    ]
    processes.close()
    medians = [statistics.median(r[k] for r in rounds) for k in range(len(rounds[0]))]
    single, vectors, ceiling, floor = medians[0], medians[1:-2], medians[-2], medians[-1]
    # Ratios within a round, then their median: a slow spell of the host moves both sides.
    ratios = [
        statistics.median(r[k] / r[0] for r in rounds) for k in range(1, len(rounds[0]) - 1)
    ]
    tick_s = statistics.median(proxemic.control_tick_cost_s(world) for _ in range(3))
    sample_s = sample_cost_s(follow.action_space)
    bound = lockstep_bound(world, cores, args.seconds)
    step_s = 1.0 / single
    print(f"world {args.world}: {people} people, physics {1 / spec['run']['dt_s']:.0f} Hz, "
          f"control {spec['run']['control_hz']:.0f} Hz")
    print(f"{'FollowEnv (1 env)':<28}{single:>12.0f} steps/s")
    for n, vec, vector, ratio in zip(sizes, vecs, vectors, ratios):
        label = f"FollowVecEnv ({n} envs)"
        print(f"{label:<28}{vector:>12.0f} steps/s  ({ratio:.2f}x one env, "
              f"{vec.threads} threads)")
    label = f"{cores} FollowEnv processes"
    print(f"{label:<28}{ceiling:>12.0f} steps/s  ({ratios[-1]:.2f}x one env: the machine's "
          f"{cores} cores)")
    print(f"{'lockstep bound':<28}{bound:>12.2f}x    ({cores} envs on {cores} threads, each "
          f"call waiting for the slowest step)")
    print(f"{'CartPole-v1':<28}{floor:>12.0f} steps/s")
    print(f"{'Rust headless control tick':<28}{1 / tick_s:>12.0f} ticks/s  "
          f"({tick_s * 1e6:.1f} us; one env step costs {step_s / tick_s:.2f}x)")
    print(f"{'FollowEnv action_space.sample()':<28}{sample_s * 1e6:>12.1f} us  "
          f"(with it, FollowEnv {1 / (step_s + sample_s):.0f} steps/s)")


if __name__ == "__main__":
    main()
