"""Gymnasium environments: ``FollowEnv`` (registered as ``proxemic/Follow-v0``) and its
vector version ``FollowVecEnv``, which steps N worlds in Rust on all cores.

The agent drives ``[robot]`` of a world with the command ``[v_d, w_d]`` (the references of
the robot's model, held for one control period) and is rewarded for following the target at
the world's distance without entering their intimate zone or colliding. ``docs/python.md``
lists the observation vector's entries and the reward's terms.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from ._proxemic import FollowCore, FollowVecCore, World, load_world, shipped_world

__all__ = ["DEFAULT_WORLD", "FollowEnv", "FollowVecEnv", "register_envs"]

#: The shipped world ``FollowEnv`` uses when given none: twenty walkers on a square.
DEFAULT_WORLD = "crowd_follow"


def _world(world: World | str | None) -> World:
    """A World from a World, a shipped world's name, or a path to a world file."""
    if world is None:
        return shipped_world(DEFAULT_WORLD)
    if isinstance(world, World):
        return world
    from . import worlds

    return shipped_world(world) if world in worlds() else load_world(world)


def _spaces(world: World, lidar_sectors: int, nearby_people: int, max_speed_mps: float,
            max_reverse_mps: float, max_turn_rate_radps: float):
    spec = world.spec
    model = spec["robot"]["model"]
    low = np.array([-model["psi2"] * max_reverse_mps, -model["psi4"] * max_turn_rate_radps])
    high = np.array([model["psi2"] * max_speed_mps, model["psi4"] * max_turn_rate_radps])
    range_m = spec["sensing"]["lidar"]["range_m"]
    n = 8 + lidar_sectors + 3 * nearby_people
    obs_low = np.full(n, -np.inf, dtype=np.float32)
    obs_high = np.full(n, np.inf, dtype=np.float32)
    obs_low[4], obs_high[4] = 0.0, 1.0
    obs_low[5] = 0.0
    obs_low[8 : 8 + lidar_sectors] = 0.0
    obs_high[8 : 8 + lidar_sectors] = range_m
    flags = 8 + lidar_sectors + 2 + 3 * np.arange(nearby_people)
    obs_low[flags], obs_high[flags] = 0.0, 1.0
    action_space = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
    observation_space = spaces.Box(obs_low, obs_high, dtype=np.float32)
    return action_space, observation_space, low, high


_RESET_OPTIONS = ("world_seed",)


def _world_seed(options: dict[str, Any] | None) -> int | None:
    """The ``world_seed`` of a reset's options, refusing any option the envs do not know."""
    if not options:
        return None
    unknown = sorted(set(options) - set(_RESET_OPTIONS))
    if unknown:
        raise ValueError(
            f"unknown reset option(s) {unknown}: the options are {list(_RESET_OPTIONS)}"
        )
    value = options.get("world_seed")
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"options['world_seed'] must be an integer >= 0, not {value!r}")
    return int(value)


class FollowEnv(gymnasium.Env):
    """Follow the target of a world through its crowd (``proxemic/Follow-v0``).

    Args:
        world: a ``proxemic.World``, the name of a shipped world, or a world file's path
            (default: ``crowd_follow``, twenty walkers). ``[robot]`` is driven by the agent.
        lidar_sectors: lidar ranges in the observation, each the nearest of its beams.
        nearby_people: nearest people (target excluded) listed in the observation.
        w_distance: penalty per metre of |rho - rho_d| per second.
        w_bearing: penalty per radian of the target's bearing off the heading per second.
        w_intimate: penalty per second in the target's intimate zone (rho < 0.45 m).
        w_entry: penalty per entry into the threshold zone (rho < rho_d).
        w_collision: penalty per collision (the episode then terminates).
        max_speed_mps, max_reverse_mps, max_turn_rate_radps: the steady velocities the
            action box allows (v_d = psi2 v, w_d = psi4 w).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        world: World | str | None = None,
        *,
        lidar_sectors: int = 36,
        nearby_people: int = 0,
        w_distance: float = 1.0,
        w_bearing: float = 0.5,
        w_intimate: float = 5.0,
        w_entry: float = 2.0,
        w_collision: float = 20.0,
        max_speed_mps: float = 1.5,
        max_reverse_mps: float = 0.5,
        max_turn_rate_radps: float = 2.0,
    ):
        self.world = _world(world)
        # None before the first reset, then whether the episode has ended.
        self._ended: bool | None = None
        # What a pickle holds: the world and the options, from which the env is rebuilt.
        self._options = dict(
            lidar_sectors=lidar_sectors, nearby_people=nearby_people, w_distance=w_distance,
            w_bearing=w_bearing, w_intimate=w_intimate, w_entry=w_entry,
            w_collision=w_collision, max_speed_mps=max_speed_mps,
            max_reverse_mps=max_reverse_mps, max_turn_rate_radps=max_turn_rate_radps,
        )
        self.action_space, self.observation_space, low, high = _spaces(
            self.world, lidar_sectors, nearby_people, max_speed_mps, max_reverse_mps,
            max_turn_rate_radps,
        )
        self._core = FollowCore(
            self.world, lidar_sectors, nearby_people, w_distance, w_bearing, w_intimate,
            w_entry, w_collision, list(low), list(high),
        )

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """A new episode. ``reset(seed=s)`` runs the world with seed ``s`` (crowd placement,
        sensor noise), so it equals environment 0 of ``FollowVecEnv.reset(seed=s)``; without
        a seed the episode's world seed is drawn from Gymnasium's ``np_random``, itself
        seeded by the last seed given, so a seeded sequence of episodes repeats.
        ``options={"world_seed": n}`` gives the world seed directly (and wins over ``seed``
        for the world); any other option is an error."""
        super().reset(seed=seed)
        world_seed = _world_seed(options)
        if world_seed is None:
            world_seed = seed if seed is not None else int(self.np_random.integers(0, 2**63 - 1))
        obs = self._core.reset(world_seed)
        self._ended = False
        return obs, {"seed": world_seed}

    def __getstate__(self):
        # The Rust core cannot be pickled; the env is rebuilt from its world and options, as
        # a new env (AsyncVectorEnv's "spawn" workers and copy.deepcopy take it this way).
        # The episode is not carried: reset the copy, and the same seed gives the same one.
        return {"world": self.world, "options": self._options}

    def __setstate__(self, state):
        self.__init__(state["world"], **state["options"])

    def step(self, action):
        # The common case (a numpy array of two, as policies and action_space.sample() give)
        # skips the conversions; the core builds the info dict.
        if self._ended is not False:
            raise RuntimeError(
                "call reset() before step()" if self._ended is None
                else "the episode has ended (terminated or truncated): call reset() before step()"
            )
        if type(action) is np.ndarray and action.shape == (2,):
            v_d, w_d = action.tolist()
        else:
            v_d, w_d = np.asarray(action, dtype=np.float64).reshape(2).tolist()
        out = self._core.step(v_d, w_d)
        self._ended = out[2] or out[3]
        return out


class FollowVecEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` copies of :class:`FollowEnv` stepped together in Rust, on all cores, with
    the GIL released. Environment i of ``reset(seed=s)`` gets world seed ``s + i``, as
    ``FollowEnv().reset(seed=s + i)`` does, and ``step`` fills ``info`` per environment. An
    episode that ends is reset at the next ``step`` (Gymnasium's next-step autoreset), which
    ignores that environment's action and returns its first observation. Takes the same
    keyword arguments as :class:`FollowEnv`."""

    metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 2, world: World | str | None = None, *,
                 lidar_sectors: int = 36, nearby_people: int = 0, w_distance: float = 1.0,
                 w_bearing: float = 0.5, w_intimate: float = 5.0, w_entry: float = 2.0,
                 w_collision: float = 20.0, max_speed_mps: float = 1.5,
                 max_reverse_mps: float = 0.5, max_turn_rate_radps: float = 2.0):
        self.world = _world(world)
        self.num_envs = num_envs
        self._options = dict(
            lidar_sectors=lidar_sectors, nearby_people=nearby_people, w_distance=w_distance,
            w_bearing=w_bearing, w_intimate=w_intimate, w_entry=w_entry,
            w_collision=w_collision, max_speed_mps=max_speed_mps,
            max_reverse_mps=max_reverse_mps, max_turn_rate_radps=max_turn_rate_radps,
        )
        single_action, single_obs, low, high = _spaces(
            self.world, lidar_sectors, nearby_people, max_speed_mps, max_reverse_mps,
            max_turn_rate_radps,
        )
        self.single_action_space = single_action
        self.single_observation_space = single_obs
        self.action_space = gymnasium.vector.utils.batch_space(single_action, num_envs)
        self.observation_space = gymnasium.vector.utils.batch_space(single_obs, num_envs)
        self._core = FollowVecCore(
            self.world, num_envs, lidar_sectors, nearby_people, w_distance, w_bearing,
            w_intimate, w_entry, w_collision, list(low), list(high),
        )

    @property
    def threads(self) -> int:
        """Threads that step the environments, the calling one included: the smaller of
        ``num_envs`` and the number of cores."""
        return self._core.threads

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Resets every environment: environment i runs the world with seed ``s + i``, where
        ``s`` is ``options["world_seed"]``, else ``seed``, else a random one, so environment i
        equals ``FollowEnv().reset(seed=s + i)``. Any other option is an error."""
        world_seed = _world_seed(options)
        if world_seed is None:
            world_seed = seed if seed is not None else int(np.random.default_rng().integers(0, 2**62))
        self._np_random_seed = world_seed
        obs = self._core.reset(world_seed)
        seeds = np.arange(self.num_envs, dtype=np.uint64) + np.uint64(world_seed)
        return obs, {"seed": seeds, "_seed": np.ones(self.num_envs, dtype=bool)}

    def __getstate__(self):
        # As FollowEnv's: the world, the count and the options, rebuilt as a new vector env.
        return {"world": self.world, "num_envs": self.num_envs, "options": self._options}

    def __setstate__(self, state):
        self.__init__(state["num_envs"], state["world"], **state["options"])

    def step(self, actions):
        a = np.ascontiguousarray(actions, dtype=np.float64).reshape(self.num_envs, 2)
        obs, rewards, terminated, truncated = self._core.step(a)
        return obs, rewards, terminated, truncated, self._core.infos()


def register_envs() -> None:
    """Registers ``proxemic/Follow-v0`` (done when ``proxemic`` is imported)."""
    if "proxemic/Follow-v0" not in gymnasium.registry:
        gymnasium.register(
            id="proxemic/Follow-v0",
            entry_point="proxemic.gym:FollowEnv",
            vector_entry_point="proxemic.gym:FollowVecEnv",
        )


register_envs()
