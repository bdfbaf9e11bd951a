"""Benchmark suites from Python: ``run_suite`` runs a suite (``follow-v2`` by default) with
Python controllers, or trained policies, beside the built-in ones, as ``proxemic bench suite``
runs it: the same episodes, every controller meeting the same seeds, and the same
``episodes.jsonl``, ``episodes.csv`` and ``summary.csv`` (means with 95% intervals). The
charts and ``report.md`` are the command line's.

    import proxemic.bench
    result = proxemic.bench.run_suite(
        controllers={"mine": my_policy, "impedance_plus": None}, seeds=5, out="bench-out")
    print(result.success("open-10", "mine"))

A controller is a callable ``observation -> (v_d, w_d)`` or an object with such a ``tick``
method, as for ``proxemic.run``; ``None`` names a built-in controller of the suite. An
episode whose controller raises is recorded as ``failed`` with the error, and the suite goes
on. ``docs/benchmark.md`` in the repository describes the suite.
"""

from __future__ import annotations

import csv
import json
import pathlib
from dataclasses import dataclass, field
from typing import Any, Mapping

from ._proxemic import run_suite as _run_suite

__all__ = ["SuiteResult", "run_suite"]


@dataclass
class SuiteResult:
    """What ``run_suite`` wrote: the folder, every episode and every aggregated number."""

    out: pathlib.Path
    episodes: list[dict[str, Any]] = field(default_factory=list)
    summary: list[dict[str, str]] = field(default_factory=list)

    def failed(self) -> list[dict[str, Any]]:
        """The episodes that failed (a controller that raised, a world that did not load)."""
        return [e for e in self.episodes if e["outcome"] == "failed"]

    def mean(self, scenario: str, controller: str, metric: str) -> tuple[float, float, float]:
        """The mean of ``metric`` over the scenario's episodes with ``controller``, and its
        95% interval (bootstrap; Wilson for ``success``)."""
        for row in self.summary:
            if (row["scenario"], row["controller"], row["metric"]) == (scenario, controller, metric):
                return float(row["mean"]), float(row["ci_low"]), float(row["ci_high"])
        raise KeyError((scenario, controller, metric))

    def success(self, scenario: str, controller: str) -> tuple[float, float, float]:
        """The success rate and its Wilson interval."""
        return self.mean(scenario, controller, "success")


def run_suite(
    controllers: Mapping[str, Any],
    suite: str = "follow-v2",
    seeds: int = 20,
    out: str | pathlib.Path = "bench-out",
    shard: str = "0/1",
    resume: bool = False,
    jobs: int | None = None,
) -> SuiteResult:
    """Runs ``suite`` (a built-in suite's name or a folder with a ``suite.toml``) with
    ``controllers`` (name to a Python controller, or ``None`` for a built-in one) and
    ``seeds`` seeds per scenario into ``out``. ``shard`` ("I/N") runs every N-th episode;
    ``resume`` continues a stopped run from its journal; ``jobs`` caps the worker threads."""
    out = pathlib.Path(out)
    _run_suite(dict(controllers), suite, seeds, out, shard, resume, jobs)
    episodes = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    with open(out / "summary.csv", newline="") as f:
        summary = list(csv.DictReader(f))
    return SuiteResult(out=out, episodes=episodes, summary=summary)
