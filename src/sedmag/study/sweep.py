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

__all__ = ["SweepTask", "as_row", "sweep", "sweep_tasks", "run_task", "run_sweep",
           "summarize", "markdown_table"]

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


def sweep_tasks(planners: Sequence[Any], sensors: Sequence[int], seeds: Iterable[int], *,
                scenario: Mapping[str, Any] | None = None,
                options: Mapping[str, Mapping[str, Any]] | None = None) -> list[MissionTask]:
    """The tasks of a sweep, in a fixed order: sensor count, then seed, then planner.

    ``planners`` are planner specs: names, import references (``module:Class``),
    planner instances or factories (:mod:`sedmag.planners.registry`); a planner that
    exists only in this process travels to the workers by value. ``scenario`` holds
    scenario options in ``sedmag run``'s names (e.g. ``{"drones": 6, "sigma": 3.0}``);
    ``options`` maps a planner name to its options.

    Raises
    ------
    PlannerError
        For a spec that is not a planner, or an unknown option.
    """
    from sedmag.planners.registry import build, from_portable, portable, resolve

    resolved = []
    for p in planners:
        name = p if isinstance(p, str) else resolve(p)[0]
        blob = portable(p)
        build(name, from_portable(name, blob), dict((options or {}).get(name, {})))
        resolved.append((name, blob))
    seeds = list(seeds)
    out: list[MissionTask] = []
    for n in sensors:
        for s in seeds:
            for name, blob in resolved:
                out.append(MissionTask("sweep", len(out), name, name,
                                       dict((options or {}).get(name, {})),
                                       {**(scenario or {}), "sensors": n}, s, factory=blob))
    return out


def sweep(planners: Sequence[Any], sensors: Sequence[int] = (80, 160, 240, 320, 400, 480),
          seeds: Iterable[int] | int = 20, *, scenario: Mapping[str, Any] | None = None,
          options: Mapping[str, Mapping[str, Any]] | None = None, workers: int = 2,
          progress: bool = False, scheduler: str | None = None) -> list[dict[str, Any]]:
    """Fly every planner on every sensor count and seed; the rows, in task order.

    :func:`sweep_tasks` then :func:`run_sweep`. ``planners`` may mix names, import
    references, planner instances and factories; ``seeds`` is a count (seeds 0 .. n-1)
    or the seeds themselves. Each (sensor count, seed) is one field shared by every
    planner, so the planners can be compared seed by seed
    (:func:`sedmag.study.stats.paired_comparison`).
    """
    seed_list = range(seeds) if isinstance(seeds, int) else seeds
    tasks = sweep_tasks(planners, sensors, seed_list, scenario=scenario, options=options)
    return run_sweep(tasks, workers=workers, progress=progress, scheduler=scheduler)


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


def as_row(row: Mapping[str, Any]) -> Mapping[str, Any]:
    """A study row, or a mission's :meth:`~sedmag.world.results.MissionResult.metrics`
    (or :meth:`~sedmag.world.results.MissionResult.flat_metrics`) given the row columns
    that :func:`summarize` reads (``density_per_m2``, ``unlocalized``)."""
    if "density_per_m2" in row and "unlocalized" in row:
        return row
    out = dict(row)
    if "density_per_m2" not in out:
        scenario = out.get("scenario")
        out["density_per_m2"] = (scenario.get("density_per_m2")
                                 if isinstance(scenario, Mapping)
                                 else out.get("scenario.density_per_m2"))
    if "unlocalized" not in out:
        faults = out.get("faults")
        left = (faults.get("sensors_remaining") if isinstance(faults, Mapping)
                else out.get("faults.sensors_remaining"))
        out["unlocalized"] = (left if left is not None
                              else int(round(out["failure_ratio"] * out["sensors"])))
    return out


def summarize(rows: Sequence[Mapping[str, Any]] | Any,
              metrics: Sequence[str] = tuple(SUMMARY_METRICS)) -> list[dict[str, Any]]:
    """Mean (pooled ratio for failure) and 95 % interval half-width (percentile bootstrap
    for non-negative metrics, Student-t for others, Clopper-Pearson for ratios: the
    interval need not be symmetric, ``_low``/``_high`` give its ends) of ``metrics`` per
    (planner, sensors) group.

    ``rows`` are study rows (:func:`run_sweep`, :func:`sedmag.study.load`), missions'
    ``metrics()`` or ``flat_metrics()``, or a ``pandas.DataFrame`` of any of these."""
    if hasattr(rows, "to_dict") and hasattr(rows, "columns"):  # a DataFrame
        rows = rows.to_dict("records")
    rows = [as_row(r) for r in rows]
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
