"""Statistics of a study: intervals for means and ratios, paired comparisons.

Methods (also written into every report):

- **Means**: sample mean with the Student-t 95 % interval
  ``mean ± t(0.975, n - 1) * s / sqrt(n)`` (``scipy.stats.t``); ``s`` is the sample
  standard deviation (ddof 1). At n = 3 the factor is 4.303, not 1.96.
- **Ratios** (e.g. the failure ratio): the Clopper-Pearson ("exact") 95 % interval of
  the pooled count, unlocalized sensors out of all sensors of the point's missions
  (``scipy.stats.binomtest(k, n).proportion_ci()``). 0 of 240 gives [0, 1.52 %].
  Sensors of one mission are not independent trials; the interval treats them as if
  they were, so it is a lower bound on the honest width when failures cluster.
- **Paired comparisons** (two series on the same fields: same grid point, same seeds):
  the per-seed difference ``a - b`` with its Student-t interval, and the win count (how
  many seeds ``a < b``, ``a > b``, ties).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

__all__ = ["Interval", "Paired", "mean_interval", "paired_comparison", "proportion_interval",
           "t_factor", "METHODS_TEXT"]

#: The methods paragraph of the report.
METHODS_TEXT = (
    "Means are shown with Student-t 95 % confidence intervals, mean ± t(0.975, n-1) s/√n "
    "(scipy.stats.t), n the number of missions (seeds) of the point. Ratios (the failure "
    "ratio) are shown with Clopper-Pearson exact 95 % intervals of the pooled count, "
    "unlocalized sensors out of all sensors of the point's missions "
    "(scipy.stats.binomtest); sensors of one field are not independent, so read that "
    "interval as optimistic when failures cluster. Paired comparisons use the same "
    "fields (same grid point and seed) for both series: the mean of the per-seed "
    "differences a - b with its Student-t 95 % interval, and the count of seeds where a "
    "is below, above or equal to b.")


@dataclass(frozen=True)
class Interval:
    """An estimate with its confidence interval.

    Attributes
    ----------
    estimate : the mean (or the pooled ratio).
    low, high : the interval's ends (NaN when it cannot be computed, e.g. n = 1).
    n : the number of observations (missions, or trials for a ratio).
    method : ``"student-t"`` or ``"clopper-pearson"``.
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
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return Interval(math.nan, math.nan, math.nan, 0, "student-t")
    mean = float(v.mean())
    if v.size == 1:
        return Interval(mean, math.nan, math.nan, 1, "student-t")
    half = t_factor(v.size, confidence) * float(v.std(ddof=1)) / math.sqrt(v.size)
    return Interval(mean, mean - half, mean + half, int(v.size), "student-t")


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
