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


class RunResult:
    """What :func:`run` returns.

    ``summary`` is the whole ``summary.json`` as a dict and ``metrics`` its ``metrics``;
    ``trace`` is ``[robot]``'s ``trace.csv`` as a numpy structured array (one row per control
    tick; empty cells are NaN), ``traces`` every robot's by id; ``out`` the folder the files
    were written to (None when none was asked for).
    """

    def __init__(self, summary: dict, traces: dict[str, np.ndarray], out: str | None):
        self.summary = summary
        self.metrics = summary["metrics"]
        self.traces = traces
        self.trace = traces["robot"]
        self.out = out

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
    if seed is not None:
        world = copy.deepcopy(world)
        world.set("run.seed", seed)
    summary_json, columns = _run_world(
        world, dict(controllers) if controllers else None, None if out is None else str(out),
        None if animation is None else str(animation), every_ticks, (size[0], size[1]),
    )
    traces = {robot: _structured(cols) for robot, cols in columns.items()}
    return RunResult(json.loads(summary_json), traces, None if out is None else str(out))


# `gymnasium.make("proxemic/Follow-v0")` works once proxemic is imported.
if importlib.util.find_spec("gymnasium") is not None:
    from . import gym as gym  # noqa: E402
