"""A random-action rollout of `proxemic/Follow-v0` (the shipped crowd_follow world).

    python examples/python/random_rollout.py
"""

import gymnasium

import proxemic  # noqa: F401  (registers proxemic/Follow-v0)

env = gymnasium.make("proxemic/Follow-v0")
obs, info = env.reset(seed=0)
episode_return, steps = 0.0, 0
while True:
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    episode_return += reward
    steps += 1
    if terminated or truncated:
        break
print(f"{steps} steps ({info['time_s']:.2f} s), return {episode_return:.2f}, "
      f"{'terminated' if terminated else 'truncated'}, observation of {obs.shape[0]} entries")
