"""From rows to points: one interval per (series, x) of a figure, and grouped tables.

Plotting and the report only read what this module computes from the store's rows.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sedmag.study.spec import FigureSpec
from sedmag.study.stats import (
    BOOTSTRAP_SEED,
    Interval,
    bootstrap_mean_interval,
    mean_interval,
    proportion_interval,
)

__all__ = ["NONNEGATIVE_METRICS", "Point", "RATIO_METRICS", "figure_points", "group_rows",
           "point_interval"]

#: Metrics that are ratios of sensor counts: pooled counts and Clopper-Pearson intervals.
RATIO_METRICS = ("failure_ratio", "localized_ratio")
#: Metrics that cannot be negative: percentile bootstrap intervals of the mean, which
#: stay within the observed values (a t-interval goes below zero at small n).
NONNEGATIVE_METRICS = ("rmse_m", "mean_error_m", "max_error_m", "crlb_rmse_m",
                       "beacons_per_sensor", "beacon_points", "path_length_m", "energy_j",
                       "latency_s")


@dataclass(frozen=True)
class Point:
    """One point of a figure: the interval of ``metric`` over the seeds at ``x``.

    ``values`` maps seed to the mission's value (for paired comparisons).
    """

    series: str
    x: float
    interval: Interval
    values: Mapping[int, Any]


def point_interval(rows: Sequence[Mapping[str, Any]], metric: str) -> Interval:
    """The interval of ``metric`` over ``rows`` (one point's missions)."""
    if metric in RATIO_METRICS:
        failed = sum(int(r["unlocalized"]) for r in rows)
        total = sum(int(r["sensors"]) for r in rows)
        k = failed if metric == "failure_ratio" else total - failed
        return proportion_interval(k, total)
    if metric in NONNEGATIVE_METRICS:  # a fresh generator per point
        return bootstrap_mean_interval([r[metric] for r in rows],
                                       np.random.default_rng(BOOTSTRAP_SEED))
    return mean_interval([r[metric] for r in rows])


def _matches(row: Mapping[str, Any], where: Mapping[str, Any]) -> bool:
    return all(row[k] is not None and math.isclose(float(row[k]), float(v), rel_tol=1e-9,
                                                   abs_tol=1e-12) for k, v in where.items())


def figure_points(rows: Sequence[Mapping[str, Any]],
                  figure: FigureSpec) -> dict[str, list[Point]]:
    """Per series of ``figure`` (in its order), its points sorted by x."""
    out: dict[str, list[Point]] = {}
    for label in figure.series:
        groups: dict[float, list[Mapping[str, Any]]] = {}
        for r in rows:
            if r["series"] == label and _matches(r, figure.where):
                groups.setdefault(float(r[figure.x]), []).append(r)
        out[label] = [Point(label, x, point_interval(g, figure.y),
                            {int(r["seed"]): r[figure.y] for r in g})
                      for x, g in sorted(groups.items())]
    return out


def group_rows(rows: Sequence[Mapping[str, Any]],
               keys: Sequence[str]) -> dict[tuple[Any, ...], list[Mapping[str, Any]]]:
    """Rows grouped by the values of ``keys`` (insertion order of first appearance)."""
    out: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for r in rows:
        out.setdefault(tuple(r[k] for k in keys), []).append(r)
    return out
