"""Statistics of a study: intervals for means and ratios, paired comparisons.

Methods (also written into every report):

- **Means of non-negative metrics** (errors, energy, path, beacons, latency: every
  plotted metric but the ratios): the arithmetic mean with the 95 % **percentile
  bootstrap** interval (:data:`BOOTSTRAP_RESAMPLES` resamples of the missions from a
  ``numpy.random.Generator`` seeded with :data:`BOOTSTRAP_SEED`, so a report is the same
  on every run). Every resampled mean is a mean of observed values, so the interval stays
  within [min, max] of the data: never below zero, unlike ``mean ± t s / sqrt(n)`` at
  small n and large spread; and the estimate stays the arithmetic mean the paper plots
  (a t-interval on the log would move it to the geometric mean, and fails on zeros).
- **Other means** (and paired differences, which may be negative): the Student-t 95 %
  interval ``mean ± t(0.975, n - 1) * s / sqrt(n)`` (``scipy.stats.t``); ``s`` is the
  sample standard deviation (ddof 1). At n = 3 the factor is 4.303, not 1.96.
- **Ratios** (e.g. the failure ratio): the Clopper-Pearson ("exact") 95 % interval of
  the pooled count, unlocalized sensors out of all sensors of the point's missions
  (``scipy.stats.binomtest(k, n).proportion_ci()``). 0 of 240 gives [0, 1.52 %].
  Sensors of one mission are not independent trials; the interval treats them as if
  they were, so it is a lower bound on the honest width when failures cluster.
- **Paired comparisons** (two series on the same fields: same grid point, same seeds):
  the per-seed difference ``a - b`` with its Student-t interval, and the win count (how
  many seeds ``a < b``, ``a > b``, ties); the relative difference ``mean_a / mean_b - 1``
  with a paired percentile bootstrap interval (seeds resampled jointly).

Below :data:`MIN_N` missions (or paired seeds) per point, a claim's verdict is
inconclusive whatever the interval says (:mod:`sedmag.study.claims`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

__all__ = ["BOOTSTRAP_RESAMPLES", "BOOTSTRAP_SEED", "Interval", "MIN_N", "Paired",
           "bootstrap_mean_interval", "mean_interval", "paired_comparison",
           "proportion_interval", "relative_interval", "t_factor", "METHODS_TEXT"]

#: Fewest missions (paired seeds for a comparison) per point for a verdict other than
#: inconclusive: below it the interval's own width is too uncertain to decide on.
MIN_N = 10
#: Resamples of the percentile bootstrap (its ends move by about 0.1 % of the width
#: between generator seeds at this count).
BOOTSTRAP_RESAMPLES = 4000
#: Seed of the bootstrap's generator: the same rows give the same interval.
BOOTSTRAP_SEED = 20261222

#: The methods paragraph of the report.
METHODS_TEXT = (
    "Means of non-negative metrics (errors, beacons, path, energy, latency) are shown with "
    "95 % percentile bootstrap intervals of the mean (4000 resamples of the point's "
    "missions, numpy Generator seeded with 20261222), which stay within the observed "
    "range and so never go below zero; other means, and paired differences, with "
    "Student-t 95 % confidence intervals, mean ± t(0.975, n-1) s/√n "
    "(scipy.stats.t), n the number of missions (seeds) of the point. Ratios (the failure "
    "ratio) are shown with Clopper-Pearson exact 95 % intervals of the pooled count, "
    "unlocalized sensors out of all sensors of the point's missions "
    "(scipy.stats.binomtest); sensors of one field are not independent, so read that "
    "interval as optimistic when failures cluster. Paired comparisons use the same "
    "fields (same grid point and seed) for both series: the mean of the per-seed "
    "differences a - b with its Student-t 95 % interval, and the count of seeds where a "
    "is below, above or equal to b; a relative difference mean_a / mean_b - 1 has a "
    "paired bootstrap interval (seeds resampled together). Verdicts are read from the "
    "intervals: a claim holds when the interval lies within the claimed range (or on "
    "the claimed side), differs when it lies wholly outside, and is inconclusive when "
    "it overlaps the range's edge or the point has fewer than 10 missions (paired "
    "seeds).")


@dataclass(frozen=True)
class Interval:
    """An estimate with its confidence interval.

    Attributes
    ----------
    estimate : the mean (or the pooled ratio).
    low, high : the interval's ends (NaN when it cannot be computed, e.g. n = 1).
    n : the number of observations (missions, or trials for a ratio).
    method : ``"student-t"``, ``"percentile-bootstrap"`` or ``"clopper-pearson"``.
    """

    estimate: float
    low: float
    high: float
    n: int
    method: str

    @property
    def half_width(self) -> float:
        """Half the interval's width (NaN if undefined)."""
        return (self.high - self.low) / 2


def t_factor(n: int, confidence: float = 0.95) -> float:
    """The Student-t quantile ``t((1 + confidence) / 2, n - 1)`` (4.303 at n = 3)."""
    return float(stats.t.ppf((1 + confidence) / 2, n - 1))


def mean_interval(values: Sequence[float | None], confidence: float = 0.95) -> Interval:
    """Mean with its Student-t interval; missing values (None, NaN) are left out."""
    v = _finite_array(values)
    if v.size == 0:
        return Interval(math.nan, math.nan, math.nan, 0, "student-t")
    mean = float(v.mean())
    if v.size == 1:
        return Interval(mean, math.nan, math.nan, 1, "student-t")
    half = t_factor(v.size, confidence) * float(v.std(ddof=1)) / math.sqrt(v.size)
    return Interval(mean, mean - half, mean + half, int(v.size), "student-t")


def _finite_array(values: Sequence[float | None]) -> np.ndarray:
    return np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)


def bootstrap_mean_interval(values: Sequence[float | None], rng: np.random.Generator,
                            confidence: float = 0.95,
                            resamples: int = BOOTSTRAP_RESAMPLES) -> Interval:
    """The mean with its percentile bootstrap interval; missing values are left out.

    The ends are the ``(1 - confidence) / 2`` and ``(1 + confidence) / 2`` quantiles of
    the means of ``resamples`` resamples (with replacement, same size) drawn with
    ``rng``. They lie within [min, max] of the values: non-negative data give a
    non-negative interval.
    """
    v = np.sort(_finite_array(values))  # sorted: the same values in any order, same ends
    if v.size == 0:
        return Interval(math.nan, math.nan, math.nan, 0, "percentile-bootstrap")
    mean = float(v.mean())
    if v.size == 1:
        return Interval(mean, math.nan, math.nan, 1, "percentile-bootstrap")
    lo_v, hi_v = float(v.min()), float(v.max())
    if lo_v == hi_v:
        return Interval(lo_v, lo_v, lo_v, int(v.size), "percentile-bootstrap")
    means = v[rng.integers(0, v.size, size=(resamples, v.size))].mean(axis=1)
    low, high = np.quantile(means, [(1 - confidence) / 2, (1 + confidence) / 2])
    return Interval(mean, min(max(float(low), lo_v), hi_v), min(max(float(high), lo_v), hi_v),
                    int(v.size), "percentile-bootstrap")


def relative_interval(a: Mapping[int, float | None], b: Mapping[int, float | None],
                      rng: np.random.Generator, confidence: float = 0.95,
                      resamples: int = BOOTSTRAP_RESAMPLES) -> Interval:
    """``mean_a / mean_b - 1`` over the seeds where both have a value, with a paired
    percentile bootstrap interval (the seeds are resampled, each keeping its pair)."""
    seeds = sorted(s for s in a if s in b and _finite(a[s]) and _finite(b[s]))
    va = np.array([a[s] for s in seeds], dtype=float)
    vb = np.array([b[s] for s in seeds], dtype=float)
    if not seeds or vb.mean() == 0:
        return Interval(math.nan, math.nan, math.nan, len(seeds), "percentile-bootstrap")
    est = float(va.mean() / vb.mean() - 1)
    if len(seeds) == 1:
        return Interval(est, math.nan, math.nan, 1, "percentile-bootstrap")
    idx = rng.integers(0, len(seeds), size=(resamples, len(seeds)))
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = va[idx].mean(axis=1) / vb[idx].mean(axis=1) - 1
    rel = rel[np.isfinite(rel)]
    if rel.size == 0:
        return Interval(est, math.nan, math.nan, len(seeds), "percentile-bootstrap")
    low, high = np.quantile(rel, [(1 - confidence) / 2, (1 + confidence) / 2])
    return Interval(est, float(low), float(high), len(seeds), "percentile-bootstrap")


def proportion_interval(successes: int, trials: int, confidence: float = 0.95) -> Interval:
    """The pooled ratio ``successes / trials`` with its Clopper-Pearson interval."""
    if trials <= 0:
        return Interval(math.nan, math.nan, math.nan, 0, "clopper-pearson")
    ci = stats.binomtest(int(successes), int(trials)).proportion_ci(
        confidence_level=confidence, method="exact")
    return Interval(successes / trials, float(ci.low), float(ci.high), int(trials),
                    "clopper-pearson")


@dataclass(frozen=True)
class Paired:
    """A paired comparison of series ``a`` with ``b`` on the same fields.

    Attributes
    ----------
    difference : mean of ``a - b`` over the paired seeds, with its Student-t interval.
    a_lower, a_higher, ties : seeds where ``a < b``, ``a > b``, ``a == b``.
    mean_a, mean_b : the two means over the paired seeds.
    """

    difference: Interval
    a_lower: int
    a_higher: int
    ties: int
    mean_a: float
    mean_b: float

    @property
    def relative(self) -> float:
        """``mean_a / mean_b - 1`` (negative: a is lower)."""
        return self.mean_a / self.mean_b - 1 if self.mean_b else math.nan


def paired_comparison(a: Mapping[int, float | None], b: Mapping[int, float | None],
                      confidence: float = 0.95) -> Paired:
    """Compare ``a`` and ``b`` (seed -> value) on the seeds where both have a value."""
    seeds = sorted(s for s in a if s in b and _finite(a[s]) and _finite(b[s]))
    va = np.array([a[s] for s in seeds], dtype=float)
    vb = np.array([b[s] for s in seeds], dtype=float)
    d = va - vb
    return Paired(mean_interval(d.tolist(), confidence), int((d < 0).sum()),
                  int((d > 0).sum()), int((d == 0).sum()),
                  float(va.mean()) if seeds else math.nan,
                  float(vb.mean()) if seeds else math.nan)


def _finite(x: float | None) -> bool:
    return x is not None and math.isfinite(x)
