"""Monte Carlo sweeps: many missions, in parallel, reproducibly.

A sweep is the product planners x sensor counts x seeds. Each mission is one task
``(planner, options, sensors, seed)`` run by :func:`run_task` in a worker process; it
depends on nothing but its arguments, so results are the same for any number of
workers, and rows come back in task order. Same seed and sensor count give the same
deployment for every planner, so planners are compared on the same fields.
"""

from __future__ import annotations

import math
import os
import signal
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from sedmag.config import Scenario
from sedmag.errors import ConfigError

__all__ = ["SweepTask", "sweep_tasks", "run_task", "run_sweep", "summarize", "markdown_table",
           "available_cores", "worker_count", "check_sweep_size", "MAX_SWEEP_TASKS"]

#: The most missions one sweep may hold (its task list and rows stay in memory).
MAX_SWEEP_TASKS = 100_000


def available_cores() -> int:
    """CPU cores this process may run on (its affinity mask where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def worker_count(requested: int, tasks: int | None = None) -> tuple[int, str | None]:
    """Worker processes to start for ``requested`` (>= 1): at most the available cores
    (more only compete for them; results are the same for any count) and at most one
    per task.

    Returns
    -------
    (workers, note): ``note`` says so when the request was capped at the cores, else None.

    Raises
    ------
    ConfigError
        For ``requested < 1``.
    """
    if isinstance(requested, bool) or not isinstance(requested, int) or requested < 1:
        raise ConfigError(f"workers={requested!r}: must be an integer >= 1")
    cores = available_cores()
    workers = min(requested, cores)
    note = (f"--workers {requested} capped at {cores}, the CPU cores available"
            if workers < requested else None)
    if tasks is not None:
        workers = max(1, min(workers, tasks))
    return workers, note


def check_sweep_size(count: int) -> None:
    """Refuse a sweep of more than :data:`MAX_SWEEP_TASKS` missions."""
    if count > MAX_SWEEP_TASKS:
        raise ConfigError(f"the sweep has {count} missions; at most {MAX_SWEEP_TASKS} are "
                          f"supported in one sweep: use fewer seeds, sensor counts or "
                          f"planners, or several sweeps")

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


@dataclass(frozen=True)
class SweepTask:
    """One mission of a sweep."""

    planner: str
    sensors: int
    seed: int
    scenario: Scenario
    options: dict[str, Any] = field(default_factory=dict)


def sweep_tasks(planners: Sequence[str], sensors: Sequence[int], seeds: Iterable[int], *,
                scenario: Scenario | None = None,
                options: dict[str, dict[str, Any]] | None = None) -> list[SweepTask]:
    """The tasks of a sweep, in a fixed order: sensor count, then seed, then planner."""
    base = scenario or Scenario()
    seeds = list(seeds)
    return [SweepTask(p, n, s, replace(base, sensors=n), dict((options or {}).get(p, {})))
            for n in sensors for s in seeds for p in planners]


def run_task(task: SweepTask) -> dict[str, Any]:
    """Run one task; returns its metrics row (``per_drone`` and ``scenario`` dropped,
    ``planner_info`` flattened with a ``info.`` prefix)."""
    from sedmag.planners import get_planner
    from sedmag.simulator import run_mission

    result = run_mission(task.scenario, get_planner(task.planner, **task.options),
                         seed=task.seed)
    row = result.metrics()
    row.pop("per_drone")
    row["density_per_m2"] = row.pop("scenario")["density_per_m2"]
    for key, value in row.pop("planner_info").items():
        if isinstance(value, (int, float, str, bool)) or value is None:
            row[f"info.{key}"] = value
    return row


def run_sweep(tasks: Sequence[SweepTask], *, workers: int = 2,
              progress: bool = True) -> list[dict[str, Any]]:
    """Run ``tasks`` on ``workers`` processes (1: in this process), with a progress bar.

    Returns the rows in task order.
    """
    from tqdm import tqdm

    bar = tqdm(total=len(tasks), disable=not progress, unit="mission", leave=False)
    rows: list[dict[str, Any]] = []
    try:
        if workers <= 1:
            for task in tasks:
                rows.append(run_task(task))
                bar.update()
        else:
            pool = ProcessPoolExecutor(max_workers=workers, initializer=_ignore_sigint)
            try:
                # submit + result rather than map: map's generator cancels its futures on
                # an exception, which races the executor's own cleanup once the workers
                # are terminated (InvalidStateError printed from its thread, Python 3.11)
                futures = [pool.submit(run_task, task) for task in tasks]
                for future in futures:
                    rows.append(future.result())
                    bar.update()
            except BaseException:
                _stop_pool(pool)
                raise
            pool.shutdown(wait=True)
    finally:
        bar.close()
    return rows


def _ignore_sigint() -> None:
    """Worker initializer: Ctrl-C goes to the whole process group, but only the parent
    handles it (it stops the workers), so workers print no tracebacks of their own; and
    SIGTERM (how the parent stops them) kills a worker, whatever handler it inherited."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Stop ``pool`` at once: terminate its workers (queued tasks then fail, not run).

    ``shutdown(wait=True)`` would wait for every running mission to finish (minutes);
    Python < 3.14 has no public way to terminate the workers, so this reaches for the
    executor's ``_processes`` table (documented fallback: nothing to terminate)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join(timeout=5)
    # with its workers gone the executor's manager thread sees a broken pool and ends,
    # so this returns at once (and the interpreter's exit hook has nothing left to do)
    pool.shutdown(wait=True)


def _mean_ci(values: list[float]) -> tuple[float, float]:
    """Mean and half-width of its 95 % confidence interval (normal approximation)."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return math.nan, math.nan
    half = 1.96 * v.std(ddof=1) / math.sqrt(v.size) if v.size > 1 else 0.0
    return float(v.mean()), float(half)


def summarize(rows: Sequence[dict[str, Any]],
              metrics: Sequence[str] = tuple(SUMMARY_METRICS)) -> list[dict[str, Any]]:
    """Mean and 95 % CI half-width of ``metrics`` per (planner, sensors) group."""
    groups: dict[tuple[str, int], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["planner"], row["sensors"]), []).append(row)
    out = []
    for (planner, sensors), group in groups.items():
        entry: dict[str, Any] = {"planner": planner, "sensors": sensors, "runs": len(group),
                                 "density_per_m2": group[0]["density_per_m2"]}
        for m in metrics:
            entry[m], entry[f"{m}_ci95"] = _mean_ci([r[m] for r in group])
        out.append(entry)
    return sorted(out, key=lambda e: (e["sensors"], e["planner"]))


def markdown_table(summary: Sequence[dict[str, Any]],
                   metrics: Sequence[str] = tuple(SUMMARY_METRICS)) -> str:
    """A markdown table of :func:`summarize`'s output: ``mean ± ci95`` per cell."""
    head = ["sensors", "density", "planner", "runs"] + [SUMMARY_METRICS.get(m, m)
                                                        for m in metrics]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for e in summary:
        cells = [str(e["sensors"]), f"{e['density_per_m2']:.3f}", e["planner"], str(e["runs"])]
        for m in metrics:
            mean, half = e[m], e[f"{m}_ci95"]
            digits = 4 if m in ("failure_ratio", "rmse_m", "crlb_rmse_m") else 1
            cells.append("n/a" if not math.isfinite(mean) else
                         f"{mean:.{digits}f} ± {half:.{digits}f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
