"""The paper's claims as computed verdicts, read from intervals.

A claim's ``check`` (in the study file) is a table with a ``kind``:

``at_most``  {series = [...], value}: every point's value <= ``value`` (e.g. "0 % failure").
``between``  {series = [...], low, high}: every point's value within [low, high].
``below`` / ``above``  {series = [...], than}: at every x, the paired difference
             (same fields and seeds) of each series minus ``than`` is below (above) zero.
``relative_below``  {series = [...], than, low, high}: at every x, ``1 - mean_a / mean_b``
             over the paired seeds lies within [low, high] (e.g. "7.2 % to 21.7 % lower").
``increasing``  {series = [...]}: the value at the largest x exceeds the one at the
             smallest x.

``at_most``, ``between`` and ``relative_below`` take an optional ``tolerance`` (default 0):
the precision the paper states its number at, which widens the claimed range on both
sides ("2.5 % to 2.7 %", stated to 0.1 %, is read as [2.45 %, 2.75 %] with
``tolerance = 0.0005``). Without it a claim of exactly "0 %" could never hold: no finite
sample has a zero-width interval.

Verdicts, per point, from the point's 95 % interval (:mod:`sedmag.study.stats`):

- ``holds``: the interval lies within the claimed range (one-sided claims: on the claimed
  side; sign claims: the paired-difference interval excludes zero on the claimed side;
  ``increasing``: the last point's interval lies above the first's);
- ``differs``: the interval lies wholly outside the claimed range (no overlap);
- ``inconclusive``: anything else (the interval overlaps the range's edge), and every
  point with fewer than :data:`~sedmag.study.stats.MIN_N` missions (paired seeds).

A claim over several points and series holds when every point holds, differs when any
point differs (the first three are named), and is inconclusive otherwise. A claim
without a check (e.g. "flat in density") is ``not checked automatically``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sedmag.core.errors import ConfigError
from sedmag.study.aggregate import Point
from sedmag.study.stats import (
    BOOTSTRAP_SEED,
    MIN_N,
    Interval,
    paired_comparison,
    relative_interval,
)

__all__ = ["ClaimResult", "KINDS", "OPTIONAL", "PaperBand", "check_claim_spec",
           "evaluate_claim", "paper_bands", "range_verdict", "sign_verdict"]

#: Check kinds and their required keys (besides ``kind`` and ``series``).
KINDS: dict[str, tuple[str, ...]] = {
    "at_most": ("value",), "between": ("low", "high"), "below": ("than",),
    "above": ("than",), "relative_below": ("than", "low", "high"), "increasing": (),
}
#: Optional keys per kind.
OPTIONAL: dict[str, tuple[str, ...]] = {
    "at_most": ("tolerance",), "between": ("tolerance",), "relative_below": ("tolerance",),
}

NOT_CHECKED = "not checked automatically"


@dataclass(frozen=True)
class ClaimResult:
    """A claim with what we measured and the verdict."""

    text: str
    ours: str
    verdict: str


@dataclass(frozen=True)
class PaperBand:
    """The paper's claimed value or range of a claim with numbers, for a figure.

    ``low`` and ``high`` (the metric's units, per ``x``) are equal for a single value (a
    dashed line) and span a shaded band otherwise; ``series`` are the series it is about.
    """

    label: str
    series: tuple[str, ...]
    x: tuple[float, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]


def paper_bands(claims: Sequence[Any], points: Mapping[str, Sequence[Point]]
                ) -> list[PaperBand]:
    """The paper's numbers of ``claims`` (objects with ``text`` and ``check``) on the axes of
    ``points``: ``at_most`` a line at its value, ``between`` a band, ``relative_below``
    the band ``[(1 - high) b, (1 - low) b]`` around the baseline series' means ``b``.
    Claims without numbers (signs, growth, unchecked) draw nothing."""
    xs = sorted({p.x for pts in points.values() for p in pts})
    if not xs:
        return []
    span = (xs[0], xs[-1]) if len(xs) > 1 else (xs[0] - 0.5, xs[0] + 0.5)
    out = []
    for c in claims:
        check = c.check
        if not check or check["kind"] not in ("at_most", "between", "relative_below"):
            continue
        label, series = f"paper: {c.text}", tuple(check["series"])
        if check["kind"] == "at_most":
            v = float(check["value"])
            out.append(PaperBand(label, series, span, (v, v), (v, v)))
        elif check["kind"] == "between":
            lo, hi = float(check["low"]), float(check["high"])
            out.append(PaperBand(label, series, span, (lo, lo), (hi, hi)))
        else:
            base = [p for p in points.get(check["than"], ()) if math.isfinite(p.interval.estimate)]
            if base:
                b = [p.interval.estimate for p in base]
                out.append(PaperBand(label, series, tuple(p.x for p in base),
                                     tuple((1 - check["high"]) * v for v in b),
                                     tuple((1 - check["low"]) * v for v in b)))
    return out


def check_claim_spec(check: Any, labels: Sequence[str], where: str) -> None:
    """Raise :class:`~sedmag.core.errors.ConfigError` (one line, naming ``where`` and the key)
    for a malformed check table."""
    if not isinstance(check, dict):
        raise ConfigError(f"{where} check: expected a table")
    kind = check.get("kind")
    if kind not in KINDS:
        raise ConfigError(f"{where} check kind: {kind!r} is not one of " + ", ".join(KINDS))
    allowed = {"kind", "series", *KINDS[kind], *OPTIONAL.get(kind, ())}
    for k in check:
        if k not in allowed:
            raise ConfigError(f"{where} check {k}: not a key of kind {kind!r} (use "
                              + ", ".join(sorted(allowed)) + ")")
    for k in ("series", *KINDS[kind]):
        if k not in check:
            raise ConfigError(f"{where} check {k}: missing")
    series = check["series"]
    if not isinstance(series, list) or not series or any(s not in labels for s in series):
        raise ConfigError(f"{where} check series: {series!r} must list series labels")
    if "than" in check and check["than"] not in labels:
        raise ConfigError(f"{where} check than: {check['than']!r} is not a series label")
    for k in ("value", "low", "high", "tolerance"):
        if k in check and (isinstance(check[k], bool)
                           or not isinstance(check[k], (int, float))
                           or not math.isfinite(check[k])):
            raise ConfigError(f"{where} check {k}: expected a number")
    if check.get("tolerance", 0) < 0:
        raise ConfigError(f"{where} check tolerance: expected a number >= 0")


def _fmt(v: float) -> str:
    return "n/a" if not math.isfinite(v) else f"{v:.4g}"


def _iv(iv: Interval) -> str:
    return f"{_fmt(iv.estimate)} [{_fmt(iv.low)}, {_fmt(iv.high)}]"


def _usable(iv: Interval, n: int) -> str | None:
    """Why no verdict but inconclusive can be read from ``iv`` (None: it can)."""
    if n < MIN_N:
        return f"n = {n} < {MIN_N}"
    if not (math.isfinite(iv.low) and math.isfinite(iv.high)):
        return "no interval"
    return None


def range_verdict(iv: Interval, low: float, high: float, n: int) -> str:
    """``holds`` when ``[iv.low, iv.high]`` lies within the closed range ``[low, high]``
    (either end may be infinite), ``differs`` when the two do not overlap,
    ``inconclusive`` otherwise or when ``n < MIN_N``."""
    if _usable(iv, n) is not None:
        return "inconclusive"
    if low <= iv.low and iv.high <= high:
        return "holds"
    if iv.high < low or iv.low > high:
        return "differs"
    return "inconclusive"


def sign_verdict(iv: Interval, sign: int, n: int) -> str:
    """For a claimed sign (-1: below zero, +1: above): ``holds`` when the interval lies
    strictly on that side of zero, ``differs`` when it lies on the other side (zero
    included), ``inconclusive`` when it straddles zero or ``n < MIN_N``."""
    if _usable(iv, n) is not None:
        return "inconclusive"
    ends = (sign * iv.low, sign * iv.high)
    if min(ends) > 0:
        return "holds"
    if max(ends) <= 0:
        return "differs"
    return "inconclusive"


def _percent(check: Mapping[str, Any], points: Mapping[str, Sequence[Point]]
             ) -> tuple[dict[str, Any], dict[str, list[Point]]]:
    """The check's numbers and the points in percent (the verdicts do not change: every
    rule compares linear quantities)."""
    def scaled(iv: Interval) -> Interval:
        return Interval(100 * iv.estimate, 100 * iv.low, 100 * iv.high, iv.n, iv.method)

    out = {k: (100 * v if k in ("value", "low", "high", "tolerance")
               and check["kind"] != "relative_below" else v) for k, v in check.items()}
    pts = {s: [Point(p.series, p.x, scaled(p.interval),
                     {k: None if v is None else 100 * float(v) for k, v in p.values.items()})
               for p in ps] for s, ps in points.items()}
    return out, pts


def evaluate_claim(text: str, check: Mapping[str, Any] | None,
                   points: Mapping[str, Sequence[Point]], x_name: str,
                   percent: bool = False) -> ClaimResult:
    """The verdict of one claim on a figure's points (:func:`figure_points`); with
    ``percent`` (a ratio metric) the numbers in "ours" and the verdict are in percent."""
    if check is None:
        return ClaimResult(text, "see the table", NOT_CHECKED)
    unit = ""
    if percent:
        check, points = _percent(check, points)
        unit = " %"
    kind = check["kind"]
    series: list[str] = list(check["series"])
    if any(not points.get(s) for s in series) or ("than" in check
                                                   and not points.get(check["than"])):
        return ClaimResult(text, "no data", "inconclusive: a series has no missions")
    if kind in ("at_most", "between"):
        return _bounds(text, check, series, points, x_name, unit)
    if kind == "increasing":
        return _increasing(text, series, points)
    return _paired(text, check, series, points, x_name)


def _range_text(low: float, high: float, unit: str = "") -> str:
    if math.isinf(low):
        return f"<= {_fmt(high)}{unit}"
    return f"[{_fmt(low)}, {_fmt(high)}]{unit}"


def _note(verdict: str, where: str, iv: Interval, n: int, claimed: str,
          unit: str = "") -> str:
    why = _usable(iv, n)
    if why is not None:
        return f"inconclusive: {where}: {why}"
    rel = {"differs": "outside", "inconclusive": "overlaps the edge of"}[verdict]
    return f"{verdict}: {where} is {_iv(iv)}{unit}, {rel} {claimed}"


def _bounds(text: str, check: Mapping[str, Any], series: list[str],
            points: Mapping[str, Sequence[Point]], x_name: str, unit: str = ""
            ) -> ClaimResult:
    tol = float(check.get("tolerance", 0.0))
    low = float(check.get("low", -math.inf)) - tol
    high = float(check.get("value", check.get("high", math.inf))) + tol
    parts, verdicts = [], []
    for s in series:
        est = [p.interval.estimate for p in points[s]]
        parts.append(f"{s}: {_fmt(min(est))} to {_fmt(max(est))}{unit}")
        for p in points[s]:
            n = len(p.values)
            v = range_verdict(p.interval, low, high, n)
            if v != "holds":
                verdicts.append(_note(v, f"{s} at {x_name} = {p.x:.4g}", p.interval, n,
                                      _range_text(low, high, unit), unit))
    return ClaimResult(text, "; ".join(parts), _worst(verdicts))


def _increasing(text: str, series: list[str],
                points: Mapping[str, Sequence[Point]]) -> ClaimResult:
    verdicts, parts = [], []
    for s in series:
        first, last = points[s][0], points[s][-1]
        a, b = first.interval, last.interval
        parts.append(f"{s}: {_fmt(a.estimate)} to {_fmt(b.estimate)}")
        n = min(len(first.values), len(last.values))
        why = _usable(a, n) or _usable(b, n)
        if why is not None:
            verdicts.append(f"inconclusive: {s}: {why}")
        elif b.high < a.low:
            verdicts.append(f"differs: {s} falls, {_iv(a)} to {_iv(b)}")
        elif not b.low > a.high:
            verdicts.append(f"inconclusive: {s}'s end-point intervals overlap, "
                            f"{_iv(a)} and {_iv(b)}")
    return ClaimResult(text, "; ".join(parts), _worst(verdicts))


def _worst(verdicts: list[str]) -> str:
    for prefix in ("differs", "inconclusive"):
        hits = [v for v in verdicts if v.startswith(prefix)]
        if hits:
            more = f" (and {len(hits) - 3} more)" if len(hits) > 3 else ""
            return prefix + ": " + "; ".join(h.split(": ", 1)[1] for h in hits[:3]) + more
    return "holds"


def _paired(text: str, check: Mapping[str, Any], series: list[str],
            points: Mapping[str, Sequence[Point]], x_name: str) -> ClaimResult:
    kind, than = check["kind"], check["than"]
    base = {p.x: p for p in points[than]}
    verdicts, parts = [], []
    for s in series:
        rel = []
        for p in points[s]:
            b = base.get(p.x)
            if b is None:
                continue
            cmp = paired_comparison(p.values, b.values)
            d = cmp.difference
            rel.append(-cmp.relative)
            where = f"{s} vs {than} at {x_name} = {p.x:.4g}"
            if kind == "relative_below":
                r = relative_interval(p.values, b.values,
                                      np.random.default_rng(BOOTSTRAP_SEED))
                gain = Interval(-r.estimate, -r.high, -r.low, r.n, r.method)
                tol = float(check.get("tolerance", 0.0))
                low, high = check["low"] - tol, check["high"] + tol
                v = range_verdict(gain, low, high, gain.n)
                if v != "holds":
                    verdicts.append(_note(v, f"{where}, 1 - a/b", gain, gain.n,
                                          _range_text(low, high)))
                continue
            sign = -1 if kind == "below" else 1
            v = sign_verdict(d, sign, d.n)
            if v != "holds":
                side = "below" if sign < 0 else "above"
                why = _usable(d, d.n)
                verdicts.append(f"inconclusive: {where}: {why}" if why else
                                f"{v}: {where}, difference {_iv(d)} "
                                + ("not " if v == "differs" else "includes 0, not all ")
                                + f"{side} 0")
        if rel:
            parts.append(f"{s} relative to {than}: {-100 * max(rel):+.1f} % to "
                         f"{-100 * min(rel):+.1f} %")
    return ClaimResult(text, "; ".join(parts), _worst(verdicts))
