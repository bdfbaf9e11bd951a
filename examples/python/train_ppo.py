"""A short PPO run on `proxemic/Follow-v0` with stable-baselines3 (not run by CI).

    pip install ./crates/proxemic-py stable-baselines3
    python examples/python/train_ppo.py --steps 200000

It trains on four environments, then compares the mean return of the trained policy with
that of random actions over ten seeded episodes.
"""

import argparse

import gymnasium
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

import proxemic  # noqa: F401  (registers proxemic/Follow-v0)


def mean_return(env, act, episodes: int = 10) -> float:
    returns = []
    for k in range(episodes):
        obs, _ = env.reset(seed=1000 + k)
        total, done = 0.0, False
        while not done:
            obs, r, terminated, truncated, _ = env.step(act(obs))
            total += r
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=200_000)
    args = parser.parse_args()
    vec = make_vec_env("proxemic/Follow-v0", n_envs=4, seed=0)
    model = PPO("MlpPolicy", vec, n_steps=512, batch_size=256, verbose=1, seed=0)
    model.learn(total_timesteps=args.steps)
    env = gymnasium.make("proxemic/Follow-v0")
    trained = mean_return(env, lambda o: model.predict(o, deterministic=True)[0])
    random = mean_return(env, lambda o: env.action_space.sample())
    print(f"after {args.steps} steps: mean return {trained:.1f} (random actions {random:.1f})")


if __name__ == "__main__":
    main()
