"""PPO on `proxemic/Follow-v0` with stable-baselines3's default hyperparameters (not run by CI).

    pip install ./crates/proxemic-py stable-baselines3 matplotlib
    python examples/python/train_ppo.py --world s_curve --steps 1000000 --out runs/ppo-s_curve

It trains on one environment (`--envs`) of a shipped world (`--world`, by default the env's,
`crowd_follow`) with the environment's defaults (`--option NAME=VALUE` changes one), and
writes the learning curve (`learning_curve.csv` and `.png`: the mean return and length of the
latest training episodes against environment steps) and the model (`ppo_follow.zip`, with
`vecnormalize.pkl`: the observation is scaled by SB3's `VecNormalize`, as its docs advise,
unless `--raw-observations`), with a checkpoint every 100 000 steps (`checkpoints/`) and the
policy of the best training return (`best/`). Then it scores the final and the best policy
beside the built-in controllers on the same world seeds with the metrics of `summary.json`
(`evaluation.csv`, and a table on stdout). The policies are scored in episodes that run to the
world's duration, as `proxemic run` does (a collision is counted, not an end), so their
numbers and the built-in controllers' mean the same. `--evaluate MODEL` scores a saved model
(and the `vecnormalize.pkl` beside it) without training; `--snapshot S` also draws each
policy's first evaluation episode at S s.
"""

from __future__ import annotations

import argparse
import csv
import pathlib
import time

import gymnasium
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import proxemic
from proxemic.gym import DEFAULT_WORLD, EnvOptions, FollowEnv

BUILTIN = ["impedance", "impedance_plus", "pid", "potential_field"]

# (column, path into the metrics, unit)
COLUMNS = [
    ("rho_error_rms_run_m", ("following", "rho_error_rms_run_m"), "m"),
    ("alpha_error_rms_run_rad", ("following", "alpha_error_rms_run_rad"), "rad"),
    ("min_rho_m", ("following", "min_rho_m"), "m"),
    ("intimate_zone_s", ("following", "intimate_zone_s"), "s"),
    ("collisions", None, "count"),
    ("bystander_closest_m", ("bystanders", "closest_m"), "m"),
    ("path_m", ("motion", "path_m"), "m"),
]


def value(metrics: dict, column: str, path) -> float:
    if column == "collisions":
        return float(sum(c["count"] for c in metrics["collisions"]))
    v = metrics
    for key in path:
        v = v[key]
    return float("nan") if v is None else float(v)


class Curve(BaseCallback):
    """The mean return and length of the latest 20 training episodes after every rollout,
    appended to `learning_curve.csv` as it goes (a long run can be watched, and a killed one
    keeps its curve). Every 100 000 steps the model is saved under `checkpoints/` (with its
    `VecNormalize` statistics), and whenever the mean return of the latest 20 episodes is the
    best yet, under `best/`: PPO with default hyperparameters can collapse late in a run, and
    the best policy seen in training is the one a user would keep."""

    def __init__(self, out: pathlib.Path):
        super().__init__()
        self.out = out
        self.rows: list[tuple[int, float, float, float]] = []
        self.started = time.perf_counter()
        self.saved_at = 0
        self.best_return = -np.inf
        self.best_at = 0
        with open(out / "learning_curve.csv", "w", newline="") as f:
            csv.writer(f).writerow(["env_steps", "mean_return", "mean_episode_steps", "wall_s"])

    def _on_step(self) -> bool:
        return True

    def save(self, folder: pathlib.Path) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        self.model.save(folder / "ppo_follow.zip")
        normalized = self.model.get_vec_normalize_env()
        if normalized is not None:
            normalized.save(str(folder / "vecnormalize.pkl"))

    def _on_rollout_end(self) -> None:
        episodes = list(self.model.ep_info_buffer)[-20:]
        if episodes:
            row = (
                self.num_timesteps,
                float(np.mean([e["r"] for e in episodes])),
                float(np.mean([e["l"] for e in episodes])),
                time.perf_counter() - self.started,
            )
            self.rows.append(row)
            with open(self.out / "learning_curve.csv", "a", newline="") as f:
                csv.writer(f).writerow(row)
            if len(episodes) == 20 and row[1] > self.best_return:
                self.best_return, self.best_at = row[1], self.num_timesteps
                self.save(self.out / "best")
        if self.num_timesteps - self.saved_at >= 100_000:
            self.saved_at = self.num_timesteps
            self.save(self.out / "checkpoints" / f"{self.num_timesteps // 1000}k")


def train(world: str, options: dict, steps: int, envs: int, out: pathlib.Path,
          normalize: bool) -> tuple[PPO, VecNormalize | None]:
    import torch

    # A small MLP: one thread is fastest, and leaves the other cores to the environments.
    torch.set_num_threads(1)
    vec = make_vec_env("proxemic/Follow-v0", n_envs=envs, seed=0, env_kwargs={"world": world, **options})
    # The lidar's ranges (up to 8 m in 36 entries) outweigh the target's position (about 1 m)
    # and saturate the default MLP's tanh units; VecNormalize scales each entry by its running
    # mean and deviation (and the reward by its running return's), as SB3's docs advise for
    # unnormalised observations. PPO's own hyperparameters stay the defaults.
    normalized = VecNormalize(vec) if normalize else None
    model = PPO("MlpPolicy", normalized or vec, seed=0, verbose=0)
    curve = Curve(out)
    model.learn(total_timesteps=steps, callback=curve)
    wall_s = time.perf_counter() - curve.started
    curve.save(out)
    plot_curve(curve.rows, world, envs, wall_s, out, normalize)
    print(f"trained {steps} steps in {wall_s:.0f} s wall ({steps / wall_s:.0f} steps/s); "
          f"best mean return {curve.best_return:.1f} at {curve.best_at} steps (best/)")
    return model, normalized


def plot_curve(rows, world: str, envs: int, wall_s: float, out: pathlib.Path,
               normalize: bool) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps_axis = [r[0] for r in rows]
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    a.plot(steps_axis, [r[1] for r in rows])
    a.set_ylabel("mean return (latest 20 episodes)")
    b.plot(steps_axis, [r[2] for r in rows])
    b.set_ylabel("mean episode length, steps")
    b.set_xlabel("environment steps")
    wrapped = ", VecNormalize" if normalize else ""
    plural = "s" if envs > 1 else ""
    a.set_title(f"PPO (SB3 defaults{wrapped}) on {world}, {envs} env{plural}, "
                f"{wall_s / 60:.0f} min")
    fig.tight_layout()
    fig.savefig(out / "learning_curve.png", dpi=100)


def load(path: pathlib.Path, world: str, options: dict) -> tuple[PPO, VecNormalize | None]:
    """A saved model and the `vecnormalize.pkl` beside it, if there is one."""
    model, normalized = PPO.load(path), None
    stats = path.parent / "vecnormalize.pkl"
    if stats.exists():
        dummy = DummyVecEnv([lambda: FollowEnv(world, **options)])
        normalized = VecNormalize.load(str(stats), dummy)
    return model, normalized


def evaluate(policies: dict[str, tuple[PPO, VecNormalize | None]], world_name: str,
             options: dict, seeds: list[int], out: pathlib.Path,
             snapshot_s: float | None = None) -> None:
    world = proxemic.shipped_world(world_name)
    options = {**options, "terminate_on_collision": False}
    drawn = {"render_mode": "rgb_array", "render_size": (900, 450)} if snapshot_s else {}
    env = FollowEnv(world, metrics=True, **drawn, **options)
    rows = []
    for seed in seeds:
        for name, (model, normalized) in policies.items():
            if normalized is not None:
                normalized.training = False  # score with the statistics training ended with
            obs, info = env.reset(seed=seed)
            ended = False
            while not ended:
                seen = obs if normalized is None else normalized.normalize_obs(obs)
                action, _ = model.predict(seen, deterministic=True)
                obs, _, terminated, truncated, info = env.step(action)
                ended = terminated or truncated
                if snapshot_s is not None and seed == seeds[0] \
                        and abs(info["time_s"] - snapshot_s) < 1e-6:
                    import matplotlib.image

                    matplotlib.image.imsave(out / f"{name}_at_{snapshot_s:g}s.png", env.render())
            rows.append((name, seed, env.metrics()))
        for kind in BUILTIN:
            rows.append((kind, seed, proxemic.run(world.with_controller(kind), seed=seed).metrics))
    with open(out / "evaluation.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["controller", "seed"] + [c for c, _, _ in COLUMNS])
        for name, seed, m in rows:
            w.writerow([name, seed] + [value(m, c, p) for c, p, _ in COLUMNS])
    print(f"{len(seeds)} seeds of {world_name}, mean over seeds:")
    print("controller".ljust(16) + "".join(f"{c} ({u})".rjust(28) for c, _, u in COLUMNS))
    for name in list(policies) + BUILTIN:
        means = [np.nanmean([value(m, c, p) for n, _, m in rows if n == name])
                 for c, p, _ in COLUMNS]
        print(name.ljust(16) + "".join(f"{v:28.3f}" for v in means))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--world", default=DEFAULT_WORLD, help="a shipped world's name")
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--envs", type=int, default=1)
    parser.add_argument("--seeds", type=int, default=10, help="evaluation seeds (from 1000)")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("runs/ppo"))
    parser.add_argument("--evaluate", type=pathlib.Path,
                        help="score this saved model only (ppo_follow.zip, with the "
                             "vecnormalize.pkl beside it)")
    parser.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                        help="an EnvOptions field for training and evaluation (w_place=2.0)")
    parser.add_argument("--snapshot", type=float, metavar="S",
                        help="also draw each policy's first evaluation episode at S s "
                             "(NAME_at_Ss.png; S a multiple of the step, 0.1 s by default)")
    parser.add_argument("--raw-observations", action="store_true",
                        help="train without VecNormalize (the observation as the env gives it)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    options = {}
    for item in args.option:
        name, _, text = item.partition("=")
        kind = type(getattr(EnvOptions, name, None))
        if kind not in (int, float, bool, str):
            parser.error(f"--option {item}: {name!r} is no EnvOptions field")
        options[name] = text.lower() in ("1", "true") if kind is bool else kind(text)
    gymnasium.make("proxemic/Follow-v0")  # fails early if the package is missing
    if args.evaluate:
        policies = {"ppo": load(args.evaluate, args.world, options)}
    else:
        policies = {"ppo": train(args.world, options, args.steps, args.envs, args.out,
                                 not args.raw_observations)}
        best = args.out / "best" / "ppo_follow.zip"
        if best.exists():
            policies["ppo_best"] = load(best, args.world, options)
    evaluate(policies, args.world, options, list(range(1000, 1000 + args.seeds)), args.out,
             args.snapshot)


if __name__ == "__main__":
    main()
