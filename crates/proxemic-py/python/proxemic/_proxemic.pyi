"""Type stubs of the native module `proxemic._proxemic` (the Rust half of the package).

`./check` holds them to the built module with `mypy.stubtest`; docs/python.md documents the
API.
"""

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "WorldError",
    "World",
    "load_world",
    "shipped_world",
    "worlds",
    "_world_from_pickle",
    "Sim",
    "Observation",
    "RobotState",
    "Target",
    "run_world",
    "control_tick_cost_s",
    "run_suite",
    "FollowCore",
    "FollowVecCore",
    "HumanWindow",
    "display_problem",
    "replay_snapshot",
    "replay_animation",
]

class WorldError(ValueError):
    """A world that does not validate: the message lists every problem at its line:column."""

@final
class World:
    """A validated world (`proxemic.World`)."""

    @staticmethod
    def from_toml(text: str, name: str = "<string>") -> World: ...
    def set(self, path: str, value: bool | int | float | str | Sequence[Any] | None) -> None: ...
    def with_controller(self, kind: str, robot: str | None = None) -> World: ...
    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def spec(self) -> dict[str, Any]: ...
    @property
    def robot_ids(self) -> list[str]: ...
    def to_toml(self) -> str: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class RobotState:
    """The robot's odometry (`Observation.robot`), world frame."""

    @property
    def x_m(self) -> float: ...
    @property
    def y_m(self) -> float: ...
    @property
    def theta_rad(self) -> float: ...
    @property
    def v_mps(self) -> float: ...
    @property
    def w_radps(self) -> float: ...

@final
class Target:
    """The target as the tracker sees them (`Observation.target`), world frame."""

    @property
    def x_m(self) -> float: ...
    @property
    def y_m(self) -> float: ...
    @property
    def theta_rad(self) -> float: ...
    @property
    def vx_mps(self) -> float: ...
    @property
    def vy_mps(self) -> float: ...
    @property
    def w_radps(self) -> float: ...
    @property
    def visible(self) -> bool: ...
    @property
    def seen_at_s(self) -> float: ...
    @property
    def age_s(self) -> float: ...
    @property
    def tracked_id(self) -> int | None: ...

@final
class Observation:
    """What a controller reads at a control tick."""

    @property
    def time_s(self) -> float: ...
    @property
    def period_s(self) -> float: ...
    @property
    def robot(self) -> RobotState: ...
    @property
    def target(self) -> Target | None: ...
    @property
    def obstacles(self) -> npt.NDArray[np.float64]: ...
    @property
    def lidar_ranges_m(self) -> npt.NDArray[np.float64] | None: ...
    @property
    def lidar_bearings_rad(self) -> npt.NDArray[np.float64] | None: ...

_Controller = Callable[[Observation], tuple[float, float]] | Any

@final
class Sim:
    """A running simulation (`proxemic.Sim`)."""

    def __new__(
        cls,
        world: World,
        seed: int | None = None,
        controllers: Mapping[str, _Controller] | None = None,
    ) -> Sim: ...
    def step(self) -> bool: ...
    def run_until(self, t_s: float) -> None: ...
    def metrics(self, robot: str | int | None = None) -> dict[str, Any]: ...
    def observation(self, robot: str | int | None = None) -> Observation: ...
    def state(self) -> dict[str, Any]: ...
    def save_state(self) -> bytes: ...
    def render(
        self, size: tuple[int, int] = ..., labels: bool = True
    ) -> npt.NDArray[np.uint8]: ...
    @staticmethod
    def restore(state: bytes, controllers: Mapping[str, _Controller] | None = None) -> Sim: ...
    @property
    def time_s(self) -> float: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def finished(self) -> bool: ...
    @property
    def divergence(self) -> str | None: ...

@final
class FollowCore:
    """The Rust core of `proxemic.gym.FollowEnv`."""

    def __new__(
        cls,
        world: World,
        lidar_sectors: int,
        nearby_people: int,
        weights: Mapping[str, float],
        action_low: Sequence[float],
        action_high: Sequence[float],
        normalize_actions: bool = False,
        velocity_response_s: float | None = None,
        action_repeat: int = 1,
    ) -> FollowCore: ...
    def reset(self, seed: int | None = None) -> npt.NDArray[np.float32]: ...
    def step(
        self, v_d: float, w_d: float
    ) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any]]: ...
    @property
    def obs_len(self) -> int: ...
    @property
    def observation_bounds(self) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...
    def keep_traces(self) -> None: ...
    def keep_metrics(self) -> None: ...
    def metrics(self) -> dict[str, Any] | None: ...
    def render(
        self, size: tuple[int, int] = ..., labels: bool = True
    ) -> npt.NDArray[np.uint8]: ...
    @property
    def time_s(self) -> float: ...

@final
class HumanWindow:
    """`FollowEnv(render_mode="human")`'s window, drawn at each step."""

    def __new__(cls, size: tuple[int, int], title: str) -> HumanWindow: ...
    def draw(self, env: FollowCore) -> bool: ...
    def draw_and_read_back(self, env: FollowCore) -> npt.NDArray[np.uint8] | None: ...
    @property
    def is_open(self) -> bool: ...
    @property
    def size(self) -> tuple[int, int] | None: ...
    def close(self) -> None: ...

@final
class FollowVecCore:
    """The Rust core of `proxemic.gym.FollowVecEnv`."""

    def __new__(
        cls,
        world: World,
        num_envs: int,
        lidar_sectors: int,
        nearby_people: int,
        weights: Mapping[str, float],
        action_low: Sequence[float],
        action_high: Sequence[float],
        normalize_actions: bool = False,
        velocity_response_s: float | None = None,
        action_repeat: int = 1,
    ) -> FollowVecCore: ...
    def reset(self, seed: int | None = None) -> npt.NDArray[np.float32]: ...
    def step(
        self, actions: npt.NDArray[np.float64]
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
    ]: ...
    def infos(self) -> dict[str, npt.NDArray[Any]]: ...
    @property
    def threads(self) -> int: ...
    @property
    def observation_bounds(self) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...

def load_world(path: str | PathLike[str]) -> World: ...
def shipped_world(name: str) -> World: ...
def worlds() -> list[str]: ...
def run_world(
    world: World,
    controllers: Mapping[str, _Controller] | None = None,
    out: str | None = None,
    animation: str | None = None,
    every_ticks: int = 5,
    size: tuple[int, int] = ...,
) -> tuple[str, dict[str, list[tuple[str, Any]]]]: ...
def control_tick_cost_s(world: World) -> float: ...
def replay_snapshot(
    world: World,
    traces: Sequence[npt.NDArray[np.float64]],
    path: str | PathLike[str],
    at_s: float,
    size: tuple[int, int] = ...,
    labels: bool = True,
) -> tuple[float, float, str | None]: ...
def replay_animation(
    world: World,
    traces: Sequence[npt.NDArray[np.float64]],
    path: str | PathLike[str],
    end_s: float,
    every_ticks: int = 5,
    size: tuple[int, int] = ...,
    labels: bool = True,
) -> tuple[int, float, str | None]: ...
def display_problem() -> str | None: ...
def run_suite(
    controllers: Mapping[str, _Controller | None],
    suite: str = "follow-v2",
    seeds: int = 20,
    out: str | PathLike[str] = ...,
    shard: str = "0/1",
    resume: bool = False,
    jobs: int | None = None,
) -> tuple[int, int]: ...
def _world_from_pickle(text: str, file: str, name: str | None, shipped: bool) -> World: ...
