"""The paper's claims as computed verdicts.

A claim's ``check`` (in the study file) is a table with a ``kind``:

``at_most``  {series = [...], value}: every point's estimate <= value (e.g. "0 % failure").
``between``  {series = [...], low, high}: every point's estimate within [low, high].
``below`` / ``above``  {series = [...], than}: at every x, the paired difference
             (same fields and seeds) of each series minus ``than`` has its 95 % interval
             below (above) zero.
``relative_below``  {series = [...], than, low, high}: at every x, ``1 - mean_a / mean_b``
             over the paired seeds lies within [low, high] (e.g. "7.2 % to 21.7 % lower").
``increasing``  {series = [...]}: the estimate at the largest x exceeds the one at the
             smallest x and their intervals do not overlap.

Verdicts: ``holds``, ``differs`` (with where and by how much), ``inconclusive`` (the
direction agrees but the interval does not exclude the other side), or ``not checked
automatically`` for a claim without a check (e.g. "flat in density").
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from sedmag.core.errors import ConfigError
from sedmag.study.aggregate import Point
from sedmag.study.stats import paired_comparison

__all__ = ["ClaimResult", "KINDS", "check_claim_spec", "evaluate_claim"]

#: Check kinds and their required keys (besides ``kind`` and ``series``).
KINDS: dict[str, tuple[str, ...]] = {
    "at_most": ("value",), "between": ("low", "high"), "below": ("than",),
    "above": ("than",), "relative_below": ("than", "low", "high"), "increasing": (),
}

NOT_CHECKED = "not checked automatically"


@dataclass(frozen=True)
class ClaimResult:
    """A claim with what we measured and the verdict."""

    text: str
    ours: str
    verdict: str


def check_claim_spec(check: Any, labels: Sequence[str], where: str) -> None:
    """Raise :class:`~sedmag.core.errors.ConfigError` (one line, naming ``where`` and the key)
    for a malformed check table."""
    if not isinstance(check, dict):
        raise ConfigError(f"{where} check: expected a table")
    kind = check.get("kind")
    if kind not in KINDS:
        raise ConfigError(f"{where} check kind: {kind!r} is not one of " + ", ".join(KINDS))
    allowed = {"kind", "series", *KINDS[kind]}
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
    for k in ("value", "low", "high"):
        if k in check and (isinstance(check[k], bool)
                           or not isinstance(check[k], (int, float))):
            raise ConfigError(f"{where} check {k}: expected a number")


def _fmt(v: float) -> str:
    return "n/a" if not math.isfinite(v) else f"{v:.4g}"


def evaluate_claim(text: str, check: Mapping[str, Any] | None,
                   points: Mapping[str, Sequence[Point]], x_name: str) -> ClaimResult:
    """The verdict of one claim on a figure's points (:func:`figure_points`)."""
    if check is None:
        return ClaimResult(text, "see the table", NOT_CHECKED)
    kind = check["kind"]
    series: list[str] = list(check["series"])
    if any(not points.get(s) for s in series) or ("than" in check
                                                   and not points.get(check["than"])):
        return ClaimResult(text, "no data", "inconclusive: a series has no missions")
    if kind in ("at_most", "between"):
        return _bounds(text, check, series, points, x_name)
    if kind == "increasing":
        return _increasing(text, series, points)
    return _paired(text, check, series, points, x_name)


def _bounds(text: str, check: Mapping[str, Any], series: list[str],
            points: Mapping[str, Sequence[Point]], x_name: str) -> ClaimResult:
    low = float(check.get("low", -math.inf))
    high = float(check.get("value", check.get("high", math.inf)))
    parts, bad = [], []
    for s in series:
        est = [p.interval.estimate for p in points[s]]
        parts.append(f"{s}: {_fmt(min(est))} to {_fmt(max(est))}")
        for p in points[s]:
            if not low <= p.interval.estimate <= high:
                bad.append(f"{s} at {x_name} = {p.x:.4g} is {_fmt(p.interval.estimate)}")
    ours = "; ".join(parts)
    if not bad:
        return ClaimResult(text, ours, "holds")
    return ClaimResult(text, ours, "differs: " + "; ".join(bad[:3])
                       + (f" (and {len(bad) - 3} more)" if len(bad) > 3 else ""))


def _increasing(text: str, series: list[str],
                points: Mapping[str, Sequence[Point]]) -> ClaimResult:
    verdicts, parts = [], []
    for s in series:
        first, last = points[s][0].interval, points[s][-1].interval
        parts.append(f"{s}: {_fmt(first.estimate)} to {_fmt(last.estimate)}")
        if last.estimate <= first.estimate:
            verdicts.append(f"differs: {s} does not grow")
        elif not last.low > first.high:
            verdicts.append(f"inconclusive: {s}'s end-point intervals overlap")
    ours = "; ".join(parts)
    return ClaimResult(text, ours, _worst(verdicts))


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
                if not check["low"] <= -cmp.relative <= check["high"]:
                    verdicts.append(f"differs: {where} is {100 * -cmp.relative:.1f} % lower")
                continue
            sign = -1 if kind == "below" else 1
            if not math.isfinite(d.estimate) or sign * d.estimate <= 0:
                verdicts.append(f"differs: {where}, mean difference {_fmt(d.estimate)}")
            elif not (sign * d.low > 0 and sign * d.high > 0):
                verdicts.append(f"inconclusive: {where}, interval includes 0")
        if rel:
            parts.append(f"{s} relative to {than}: {-100 * max(rel):+.1f} % to "
                         f"{-100 * min(rel):+.1f} %")
    return ClaimResult(text, "; ".join(parts), _worst(verdicts))
