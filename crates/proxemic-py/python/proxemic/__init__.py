"""proxemic: a Rapier-based 2D crowd sandbox for human-following robots that respect proxemics.

Load a world, step it, drive its robot from Python, or run it to the end as ``proxemic run``
does::

    import proxemic
    world = proxemic.load_world("worlds/straight_follow.toml")
    world.set("controller.impedance.stiffness_npm", 0.3)
    result = proxemic.run(world)
    print(result.metrics["target_zone_time"])

``docs/python.md`` in the repository documents the whole API.
"""

from __future__ import annotations

import copy
import importlib.util
import json
import os
import warnings
from typing import Any, Callable, Mapping

import numpy as np

from ._proxemic import (
    Observation,
    RobotState,
    Sim,
    Target,
    World,
    WorldError,
    control_tick_cost_s,
    load_world,
    shipped_world,
    worlds,
)
from ._proxemic import replay_animation as _replay_animation
from ._proxemic import replay_snapshot as _replay_snapshot
from ._proxemic import run_world as _run_world

__all__ = [
    "Observation",
    "RobotState",
    "RunResult",
    "Sim",
    "Target",
    "World",
    "WorldError",
    "control_tick_cost_s",
    "load_world",
    "run",
    "shipped_world",
    "worlds",
]


def _structured(columns: list[tuple[str, Any]]) -> np.ndarray:
    """A numpy structured array from ``(name, values)`` columns: float arrays stay float64,
    lists of text become str fields."""
    arrays: list[np.ndarray] = []
    for _, values in columns:
        arrays.append(values if isinstance(values, np.ndarray) else np.asarray(values, dtype=str))
    names = [name for name, _ in columns]
    dtype = np.dtype([(name, a.dtype) for name, a in zip(names, arrays)])
    return np.rec.fromarrays(arrays, dtype=dtype).view(np.ndarray)


#: The trace columns a replay reads, in the order ``_replay_snapshot`` takes them.
_REPLAY_COLUMNS = ("time_s", "robot_x_m", "robot_y_m", "v_ref", "w_ref")


class RunResult:
    """What :func:`run` returns.

    ``summary`` is the whole ``summary.json`` as a dict and ``metrics`` its ``metrics``;
    ``trace`` is ``[robot]``'s ``trace.csv`` as a numpy structured array (one row per control
    tick; empty cells are NaN), ``traces`` every robot's by id; ``out`` the folder the files
    were written to (None when none was asked for).

    :meth:`snapshot` and :meth:`animation` draw the run afterwards, as ``proxemic render``
    does: the world is run again from its seed, each external robot driven by the commands its
    trace recorded, so they need no files (``out=None`` works too).
    """

    def __init__(self, summary: dict, traces: dict[str, np.ndarray], out: str | None,
                 world: World | None = None):
        self.summary = summary
        self.metrics = summary["metrics"]
        self.traces = traces
        self.trace = traces["robot"]
        self.out = out
        # The world as it ran (its seed set), kept apart from later edits of the caller's.
        self._world = world

    def _replay_inputs(self) -> tuple[World, list[np.ndarray]]:
        """The world that ran and every robot's recorded ticks, ``[robot]`` first, as the
        replay takes them."""
        if self._world is None:
            raise RuntimeError("this RunResult has no world to replay (make it with proxemic.run)")
        ids = ["robot", *(r["id"] for r in self.summary.get("robots", []))]
        ticks = [np.column_stack([np.asarray(self.traces[i][c], dtype=np.float64)
                                  for c in _REPLAY_COLUMNS]).reshape(-1, len(_REPLAY_COLUMNS))
                 for i in ids]
        return self._world, ticks

    @property
    def duration_s(self) -> float:
        """How long the run ran, s (its world's duration, or less when it diverged or was
        interrupted)."""
        return float(self.summary["duration_s"])

    def snapshot(self, path: str | os.PathLike[str], at_s: float | None = None,
                 size: tuple[int, int] = (800, 600), labels: bool = True) -> float:
        """Writes a PNG of the run at ``at_s`` (default: its end) to ``path``, ``size`` =
        ``(width, height)`` pixels, as ``proxemic snapshot --at`` draws a world: the arena
        fitted, the last 10 s of paths, labels and legend unless ``labels=False``. Returns
        the time drawn, s (the first physics step at or after ``at_s``)."""
        end_s = self.duration_s
        at = end_s if at_s is None else float(at_s)
        if not 0.0 <= at <= end_s:
            raise ValueError(f"at_s={at_s!r}: the run lasted {end_s} s, so 0 <= at_s <= {end_s}")
        world, ticks = self._replay_inputs()
        time_s, _, warning = _replay_snapshot(world, ticks, os.fspath(path), at,
                                              (size[0], size[1]), labels)
        if warning:
            warnings.warn(warning, RuntimeWarning, stacklevel=2)
        return time_s

    def animation(self, path: str | os.PathLike[str], fps: float | None = None,
                  size: tuple[int, int] = (800, 600), labels: bool = True) -> int:
        """Writes an animation of the whole run to ``path`` (``.gif``, or ``.mp4`` where
        ``ffmpeg`` is on PATH), ``size`` pixels, as ``proxemic render`` draws it. A frame is
        drawn every ``round(control_hz / fps)`` control ticks and the file plays at real time
        (so at ``control_hz`` divided by that, which is ``fps`` when it divides
        ``control_hz``); the default, ``control_hz / 5``, is ``proxemic render``'s every 5
        ticks. Returns the number of frames."""
        world, ticks = self._replay_inputs()
        control_hz = float(world.spec["run"]["control_hz"])
        if fps is None:
            every_ticks = 5
        elif not fps > 0 or fps > control_hz:
            raise ValueError(
                f"fps={fps!r}: at most one frame per control tick, so 0 < fps <= {control_hz}"
            )
        else:
            every_ticks = max(1, round(control_hz / fps))
        frames, _, warning = _replay_animation(world, ticks, os.fspath(path), self.duration_s,
                                               every_ticks, (size[0], size[1]), labels)
        if warning:
            warnings.warn(warning, RuntimeWarning, stacklevel=2)
        return frames

    @property
    def outcome(self) -> str:
        """``completed``, ``interrupted``, ``diverged`` or ``write_failed``."""
        return self.summary["outcome"]

    def to_pandas(self, robot: str = "robot"):
        """The trace of ``robot`` as a pandas DataFrame (needs pandas)."""
        import pandas as pd  # type: ignore[import-untyped]  # optional, and untyped without pandas-stubs

        return pd.DataFrame.from_records(self.traces[robot])

    def __repr__(self) -> str:
        return (
            f"RunResult(world={self.summary['world']['name']!r}, outcome={self.outcome!r}, "
            f"rows={len(self.trace)})"
        )


Controller = Callable[[Observation], "tuple[float, float]"]


def run(
    world: World,
    controllers: Mapping[str, Any] | None = None,
    out: str | None = None,
    seed: int | None = None,
    animation: str | None = None,
    every_ticks: int = 5,
    size: tuple[int, int] = (800, 600),
) -> RunResult:
    """Runs ``world`` to its end as ``proxemic run`` does.

    ``seed`` runs it with that ``run.seed`` (the world itself is left as it is).
    ``animation`` (a ``.gif``, or ``.mp4`` where ``ffmpeg`` is on PATH) draws the run as it
    goes, as ``proxemic run --animation`` does: a frame of ``size`` pixels every
    ``every_ticks`` control ticks, so a Python controller's run can be watched.

    ``controllers`` maps the id of each ``kind = "external"`` robot (``"robot"`` for
    ``[robot]``) to a Python controller: a callable ``f(observation) -> (v_d, w_d)`` or an
    object with such a ``tick`` method. With ``out`` the run writes ``trace.csv``,
    ``summary.json`` (and ``crowd.csv``) there, the same files as ``proxemic run``.
    An exception raised by a controller stops the run and is raised here.
    """
    # A copy, so that the result replays the world that ran whatever is edited later.
    world = copy.deepcopy(world)
    if seed is not None:
        world.set("run.seed", seed)
    summary_json, columns = _run_world(
        world, dict(controllers) if controllers else None, None if out is None else str(out),
        None if animation is None else str(animation), every_ticks, (size[0], size[1]),
    )
    traces = {robot: _structured(cols) for robot, cols in columns.items()}
    return RunResult(json.loads(summary_json), traces, None if out is None else str(out), world)


# `gymnasium.make("proxemic/Follow-v0")` works once proxemic is imported.
if importlib.util.find_spec("gymnasium") is not None:
    from . import gym as gym  # noqa: E402
