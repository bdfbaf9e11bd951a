"""Gymnasium environments: ``FollowEnv`` (registered as ``proxemic/Follow-v0``) and its
vector version ``FollowVecEnv``, which steps N worlds in Rust on all cores.

The agent drives ``[robot]`` of a world with an action in [-1, 1]^2, scaled to the robot's
speed and turn-rate limits: by default the velocities ``[v, w]`` the robot is to reach, held
for five control periods (0.1 s in the shipped worlds). It is rewarded for following the
target at the world's distance without entering their intimate zone or colliding.
``docs/python.md`` lists the observation vector's entries and the reward's terms, with the
reason for each weight and each default.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from ._proxemic import (
    FollowCore,
    FollowVecCore,
    HumanWindow,
    World,
    display_problem,
    load_world,
    shipped_world,
)

__all__ = ["DEFAULT_WORLD", "EnvOptions", "FollowEnv", "FollowVecEnv", "register_envs"]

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


@dataclasses.dataclass(frozen=True)
class EnvOptions:
    """The keyword options of :class:`FollowEnv` and :class:`FollowVecEnv` (one set, the
    same for both; ``docs/python.md`` gives each one's reason).

    Attributes:
        lidar_sectors: lidar ranges in the observation, each the nearest of its beams.
        nearby_people: nearest people (target excluded) listed in the observation.
        actions: ``"velocity"`` (the default): the velocities ``[v, w]`` (m/s, rad/s) the
            robot is to reach, turned into model (2)'s references each tick as the pid and
            potential-field followers turn theirs (a first-order response of
            ``response_time_s``); ``"reference"``: the action is ``[v_d, w_d]`` in the
            model's reference units, behind its own lags of 0.3 s and 1 s.
        response_time_s: the time constant velocity actions are reached with, s.
        action_repeat: control periods each action is held for (a step is that many
            periods of the world's ``control_hz``, its reward their sum; 5, 0.1 s at 50 Hz).
        normalize_actions: actions in [-1, 1]^2, 0 meaning stop and 1 the limit below in
            each direction; False takes them in their own units (``actions``).
        w_follow: reward per second of following: 1 at rho = rho_d, falling linearly to 0
            at ``follow_band_m`` from it.
        follow_band_m: how far from rho_d the following reward reaches, m.
        w_follow_place: reward per second at the place X_d rho_d straight behind the
            target: 1 there, falling linearly to 0 at ``follow_band_m`` from it.
        w_approach: reward per metre by which a step closes |rho - rho_d| (negative when
            it opens it); potential-based shaping, so its episode sum is the first error
            less the last.
        w_place: reward per metre by which a step closes |X_r - X_d|, the distance to the
            point rho_d straight behind the target (potential-based shaping; 0, off, by
            default).
        w_distance: penalty per metre of |rho - rho_d| per second.
        w_bearing: penalty per radian of the target's bearing off the heading per second.
        w_intimate: penalty per second in the target's intimate zone (rho < 0.45 m).
        w_entry: penalty per entry into the threshold zone (rho < rho_d).
        w_collision: penalty per collision.
        terminate_on_collision: a collision ends the episode (terminated); False runs on to
            the world's duration, as ``proxemic run`` does (for evaluating a policy beside
            the built-in controllers).
        max_speed_mps, max_reverse_mps, max_turn_rate_radps: the bounds of the actions'
            velocities (as references: the steady velocities they reach, v_d = psi2 v,
            w_d = psi4 w).
    """

    lidar_sectors: int = 36
    nearby_people: int = 0
    actions: str = "velocity"
    response_time_s: float = 0.2
    action_repeat: int = 5
    normalize_actions: bool = True
    w_follow: float = 2.0
    follow_band_m: float = 1.5
    w_follow_place: float = 0.0
    w_approach: float = 2.0
    w_place: float = 0.0
    w_distance: float = 0.2
    w_bearing: float = 0.2
    w_intimate: float = 5.0
    w_entry: float = 0.5
    w_collision: float = 10.0
    terminate_on_collision: bool = False
    max_speed_mps: float = 1.5
    max_reverse_mps: float = 0.5
    max_turn_rate_radps: float = 2.0

    def __post_init__(self) -> None:
        if self.actions not in ("velocity", "reference"):
            raise ValueError(f"actions={self.actions!r}: give \"velocity\" or \"reference\"")
        if not self.response_time_s > 0.0:
            raise ValueError(f"response_time_s={self.response_time_s}: give a time above 0 s")
        if isinstance(self.action_repeat, bool) or not isinstance(self.action_repeat, int) \
                or self.action_repeat < 1:
            raise ValueError(
                f"action_repeat={self.action_repeat!r}: give a whole number of control "
                "periods, at least 1"
            )

    def velocity_response_s(self) -> float | None:
        """The response time the core reaches velocity actions with; None for references."""
        return self.response_time_s if self.actions == "velocity" else None

    def weights(self) -> dict[str, float]:
        """The reward's weights as the Rust core takes them."""
        return {
            "follow": self.w_follow, "follow_band_m": self.follow_band_m,
            "follow_place": self.w_follow_place,
            "approach": self.w_approach, "place": self.w_place,
            "distance": self.w_distance, "bearing": self.w_bearing,
            "intimate": self.w_intimate, "entry": self.w_entry,
            "collision": self.w_collision,
            "terminate_on_collision": float(self.terminate_on_collision),
        }

    def command_bounds(self, world: World) -> tuple[np.ndarray, np.ndarray]:
        """The bounds of the action in its own units: ``[v, w]`` in m/s and rad/s, or
        ``[v_d, w_d]`` in the model's reference units for ``world``'s robot."""
        if self.actions == "velocity":
            return (np.array([-self.max_reverse_mps, -self.max_turn_rate_radps]),
                    np.array([self.max_speed_mps, self.max_turn_rate_radps]))
        model = world.spec["robot"]["model"]
        low = np.array([-model["psi2"] * self.max_reverse_mps,
                        -model["psi4"] * self.max_turn_rate_radps])
        high = np.array([model["psi2"] * self.max_speed_mps,
                         model["psi4"] * self.max_turn_rate_radps])
        return low, high

    def action_space(self, low: np.ndarray, high: np.ndarray) -> spaces.Box:
        """One env's action space: [-1, 1]^2, or the command bounds themselves."""
        if self.normalize_actions:
            return spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        return spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)


def _observation_space(bounds: tuple[np.ndarray, np.ndarray]) -> spaces.Box:
    low, high = bounds
    return spaces.Box(np.asarray(low, np.float32), np.asarray(high, np.float32),
                      dtype=np.float32)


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
        render_mode: None; ``"rgb_array"``: ``render()`` returns the episode now as an
            ``(H, W, 3)`` uint8 frame of the project's renderer (``render_size``); or
            ``"human"``: a window (``render_size``, opened at the first ``reset()``) shows the
            episode as it steps, every ``reset()`` and ``step()`` drawing a frame, paced to
            ``metadata["render_fps"]`` (no faster than real time); ``render()`` returns None
            and ``close()`` closes the window. ``"human"`` needs a display (``DISPLAY`` or
            ``WAYLAND_DISPLAY``): without one, making the env raises RuntimeError.
        render_size: ``(width, height)`` of rendered frames and of the window, pixels.
        metrics: keep ``[robot]``'s metrics through each episode, for :meth:`metrics` (off by
            default: they cost time at every physics step).
        **options: the fields of :class:`EnvOptions` (observation layout, action scaling,
            reward weights, speed limits).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}

    def __init__(self, world: World | str | None = None, *, render_mode: str | None = None,
                 render_size: tuple[int, int] = (800, 600), metrics: bool = False,
                 **options: Any):
        self.world = _world(world)
        self.options = EnvOptions(**options)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode={render_mode!r}: the modes are {self.metadata['render_modes']} "
                "or None"
            )
        if render_mode == "human":
            problem = display_problem()
            if problem is not None:
                raise RuntimeError(
                    f"render_mode=\"human\" opens a window, but {problem}; "
                    "render_mode=\"rgb_array\" draws the same frames without a display"
                )
        self.render_mode = render_mode
        self.render_size = tuple(render_size)
        # The human-mode window (opened at the first frame) and when it last drew, for pacing.
        self._window: HumanWindow | None = None
        self._shown_at: float | None = None
        self.metadata = {**self.metadata, "render_fps":
                         self.world.spec["run"]["control_hz"] / self.options.action_repeat}
        # None before the first reset, then whether the episode has ended.
        self._ended: bool | None = None
        low, high = self.options.command_bounds(self.world)
        self.action_space = self.options.action_space(low, high)
        o = self.options
        # The core scales normalised actions (for the vector env too).
        self._core = FollowCore(self.world, o.lidar_sectors, o.nearby_people, o.weights(),
                                list(low), list(high), o.normalize_actions,
                                o.velocity_response_s(), o.action_repeat)
        self.observation_space = _observation_space(self._core.observation_bounds)
        if render_mode is not None:
            self._core.keep_traces()
        self._metrics = metrics
        if metrics:
            self._core.keep_metrics()

    def metrics(self) -> dict[str, Any]:
        """``[robot]``'s metrics of the episode so far, as ``summary.json``'s ``metrics`` (and
        ``proxemic.run``'s) would hold them if the run ended now; the env must be made with
        ``metrics=True``."""
        m = self._core.metrics()
        if m is None:
            raise RuntimeError("make the env with metrics=True to keep its metrics")
        return m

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
        if self.render_mode == "human":
            self._show()
        return obs, {"seed": world_seed}

    def __getstate__(self):
        # The Rust core cannot be pickled; the env is rebuilt from its world and options, as
        # a new env (AsyncVectorEnv's "spawn" workers and copy.deepcopy take it this way).
        # The episode is not carried: reset the copy, and the same seed gives the same one.
        return {"world": self.world, "options": dataclasses.asdict(self.options),
                "render_mode": self.render_mode, "render_size": self.render_size,
                "metrics": self._metrics}

    def __setstate__(self, state):
        self.__init__(state["world"], render_mode=state["render_mode"],
                      render_size=state["render_size"], metrics=state["metrics"],
                      **state["options"])

    def render(self):
        """The episode now as an ``(H, W, 3)`` uint8 frame (``render_mode="rgb_array"``), as
        ``proxemic snapshot`` draws it: the arena fitted, the last 10 s of paths, labels and
        legend. None without a render mode, and None in ``"human"`` mode (whose window
        ``reset()`` and ``step()`` draw; this draws it once more), as Gymnasium's API asks."""
        if self.render_mode is None:
            gymnasium.logger.warn(
                "render() without a render_mode: make the env with render_mode=\"rgb_array\""
            )
            return None
        if self.render_mode == "human":
            if self._ended is not None:
                self._show()
            return None
        return self._core.render(self.render_size)

    def _show(self) -> None:
        """Draws the episode now into the window (opened at the first frame), then waits out
        the rest of a frame period so that the episode plays no faster than real time. A
        window the user closed stays closed: the episode goes on undrawn."""
        if self._window is None:
            w, h = self.render_size
            self._window = HumanWindow((w, h), f"proxemic: {self.world.name}")
        if not self._window.draw(self._core):
            return
        period_s = 1.0 / self.metadata["render_fps"]
        now = time.perf_counter()
        if self._shown_at is not None and now - self._shown_at < period_s:
            time.sleep(period_s - (now - self._shown_at))
            now = time.perf_counter()
        self._shown_at = now

    def close(self):
        """Closes the human-mode window, if one is open."""
        if self._window is not None:
            self._window.close()
            self._window = None
            self._shown_at = None
        super().close()

    def step(self, action):
        # The common case (a numpy array of two, as policies and action_space.sample() give)
        # skips the conversions; the core builds the info dict.
        if self._ended is not False:
            raise RuntimeError(
                "call reset() before step()" if self._ended is None
                else "the episode has ended (terminated or truncated): call reset() before step()"
            )
        if type(action) is np.ndarray and action.shape == (2,):
            a, b = action.tolist()
        else:
            a, b = np.asarray(action, dtype=np.float64).reshape(2).tolist()
        out = self._core.step(a, b)
        self._ended = out[2] or out[3]
        if self.render_mode == "human":
            self._show()
        return out


class FollowVecEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` copies of :class:`FollowEnv` stepped together in Rust, on all cores, with
    the GIL released. Environment i of ``reset(seed=s)`` gets world seed ``s + i``, as
    ``FollowEnv().reset(seed=s + i)`` does, and ``step`` fills ``info`` per environment. An
    episode that ends is reset at the next ``step`` (Gymnasium's next-step autoreset), which
    ignores that environment's action and returns its first observation. Takes the options of
    :class:`EnvOptions`, as :class:`FollowEnv` does."""

    metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 2, world: World | str | None = None, **options: Any):
        self.world = _world(world)
        self.num_envs = num_envs
        self.options = EnvOptions(**options)
        low, high = self.options.command_bounds(self.world)
        o = self.options
        self._core = FollowVecCore(self.world, num_envs, o.lidar_sectors, o.nearby_people,
                                   o.weights(), list(low), list(high), o.normalize_actions,
                                   o.velocity_response_s(), o.action_repeat)
        self.single_action_space = self.options.action_space(low, high)
        self.single_observation_space = _observation_space(self._core.observation_bounds)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)
        self.observation_space = gymnasium.vector.utils.batch_space(
            self.single_observation_space, num_envs)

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
        return {"world": self.world, "num_envs": self.num_envs,
                "options": dataclasses.asdict(self.options)}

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
