"""Monte Carlo sweeps from Python: many missions, in parallel, reproducibly.

A thin layer over :mod:`sedmag.study` (the code path of ``sedmag sweep`` and ``sedmag
reproduce``): tasks are :class:`~sedmag.study.tasks.MissionTask`, rows have the store's
schema (:data:`~sedmag.study.tasks.ROW_SCHEMA`), and they run on the study executors
(capped at the machine's cores). Same seed and sensor count give the same deployment
for every planner, so planners are compared on the same fields. For a resumable run
into a store, use :func:`sedmag.study.run_study`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from sedmag.study.aggregate import RATIO_METRICS, group_rows, point_interval
from sedmag.study.tasks import MissionTask, run_task

__all__ = ["SweepTask", "sweep_tasks", "run_task", "run_sweep", "summarize", "markdown_table"]

#: Metrics summarized by :func:`summarize`, with their table headers.
SUMMARY_METRICS: dict[str, str] = {
    "failure_ratio": "failure",
    "rmse_m": "RMSE (m)",
    "crlb_rmse_m": "CRLB (m)",
    "beacons_per_sensor": "beacons/sensor",
    "beacon_points": "beacon points",
    "path_length_m": "path (m)",
    "energy_j": "energy (J)",
    "latency_s": "latency (s)",
}

#: A sweep's task is a study's mission task.
SweepTask = MissionTask


def sweep_tasks(planners: Sequence[str], sensors: Sequence[int], seeds: Iterable[int], *,
                scenario: Mapping[str, Any] | None = None,
                options: Mapping[str, Mapping[str, Any]] | None = None) -> list[MissionTask]:
    """The tasks of a sweep, in a fixed order: sensor count, then seed, then planner.

    ``scenario`` holds scenario options in ``sedmag run``'s names (e.g. ``{"drones": 6,
    "sigma": 3.0}``); ``options`` maps a planner name to its options.
    """
    seeds = list(seeds)
    out: list[MissionTask] = []
    for n in sensors:
        for s in seeds:
            for p in planners:
                out.append(MissionTask("sweep", len(out), p, p, dict((options or {}).get(p, {})),
                                       {**(scenario or {}), "sensors": n}, s))
    return out


def run_sweep(tasks: Sequence[MissionTask], *, workers: int = 2,
              progress: bool = True, scheduler: str | None = None) -> list[dict[str, Any]]:
    """Run ``tasks`` (1 worker: in this process) and return their rows in task order.

    Raises
    ------
    SedmagError
        The first mission's user error (e.g. a single-drone planner with drones > 1).
    """
    from tqdm import tqdm

    from sedmag.core.errors import SedmagError
    from sedmag.study.executors import make_executor

    rows: dict[str, dict[str, Any]] = {}
    with tqdm(total=len(tasks), disable=not progress, unit="mission") as bar:
        for status, tid, payload in make_executor(workers, scheduler).outcomes(
                tasks, lambda: False):
            if status != "ok":
                raise SedmagError(payload) if status == "error" else RuntimeError(payload)
            rows[tid] = payload
            bar.update()
    return [rows[t.task_id] for t in tasks]


def summarize(rows: Sequence[Mapping[str, Any]],
              metrics: Sequence[str] = tuple(SUMMARY_METRICS)) -> list[dict[str, Any]]:
    """Mean (pooled ratio for failure) and 95 % interval half-width (percentile bootstrap
    for non-negative metrics, Student-t for others, Clopper-Pearson for ratios: the
    interval need not be symmetric, ``_low``/``_high`` give its ends) of ``metrics`` per
    (planner, sensors) group."""
    out = []
    for (planner, sensors), group in group_rows(rows, ["planner", "sensors"]).items():
        entry: dict[str, Any] = {"planner": planner, "sensors": sensors, "runs": len(group),
                                 "density_per_m2": group[0]["density_per_m2"]}
        for m in metrics:
            iv = point_interval(group, m)
            entry[m], entry[f"{m}_ci95"] = iv.estimate, iv.half_width
            entry[f"{m}_low"], entry[f"{m}_high"] = iv.low, iv.high
        out.append(entry)
    return sorted(out, key=lambda e: (e["sensors"], e["planner"]))


def markdown_table(summary: Sequence[Mapping[str, Any]],
                   metrics: Sequence[str] = tuple(SUMMARY_METRICS)) -> str:
    """A markdown table of :func:`summarize`'s output: ``mean [low, high]`` per cell."""
    head = ["sensors", "density", "planner", "runs"] + [SUMMARY_METRICS.get(m, m)
                                                        for m in metrics]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for e in summary:
        cells = [str(e["sensors"]), f"{e['density_per_m2']:.3f}", e["planner"], str(e["runs"])]
        for m in metrics:
            mean, low, high = e[m], e[f"{m}_low"], e[f"{m}_high"]
            digits = 4 if m in (*RATIO_METRICS, "rmse_m", "crlb_rmse_m") else 1
            if not math.isfinite(mean):
                cells.append("n/a")
            elif not math.isfinite(low):
                cells.append(f"{mean:.{digits}f}")
            else:
                cells.append(f"{mean:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
