"""The generated tables of the docs (:mod:`sedmag.study.docs_results`), each a pure
function of the committed rows of the docs studies.

Every cell with an interval is a point of 30 fields (seeds): means of non-negative
metrics with their percentile bootstrap interval, the failure ratio pooled over sensors
with its Clopper-Pearson interval, paired ratios (six drones against one on the same
field, balanced against unbalanced) with the bootstrap interval of the mean per-field
ratio or the paired bootstrap of the ratio of means (:mod:`sedmag.study.stats`). The
paper-vs-ours rows take their verdicts from :mod:`sedmag.study.claims`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from sedmag.core.config import DroneConfig
from sedmag.study.aggregate import Point, figure_points, point_interval
from sedmag.study.claims import evaluate_claim, range_verdict
from sedmag.study.spec import FigureSpec
from sedmag.study.stats import (
    BOOTSTRAP_SEED,
    Interval,
    bootstrap_mean_interval,
    paired_comparison,
    relative_interval,
)

__all__ = ["docs_tables"]

Rows = Sequence[Mapping[str, Any]]
Data = Mapping[str, Rows]

_METRICS = (("failure_ratio", "failure (%)"), ("rmse_m", "RMSE (m)"),
            ("crlb_rmse_m", "CRLB (m)"), ("beacons_per_sensor", "beacons/sensor"),
            ("beacon_points", "beacon points"), ("path_length_m", "path (m)"),
            ("energy_j", "energy (J)"), ("latency_s", "latency (s)"))
_DYNAMIC = ("SEDMAG", "SSEDMAG", "SSEDMAG-reduced", "SSEDMAG-reduced-balanced")
_FIG12 = (0.072, 0.217, 0.0005)  # the paper's gain range and the precision it states it to
_FIG12_LEVEL_S = 70.0  # Fig. 12's latency axis ends at 70 s; every bar is below it
_SOURCE = ("From `sedmag reproduce --docs` (study {study}, `src/sedmag/study/studies/`; "
           "rows in `docs/results-data/{study}.csv`), held-out seeds {seeds}, {n} fields "
           "per point. ")
_METHODS = ("Mean with its 95 % percentile bootstrap interval; the failure ratio pooled "
            "over sensors with its Clopper-Pearson 95 % interval.")


def _num(v: float) -> str:
    if not math.isfinite(v):
        return "n/a"
    a = abs(v)
    digits = 3 if a < 1 else 2 if a < 10 else 1 if a < 1000 else 0
    return f"{v:.{digits}f}"


def _iv(iv: Interval, scale: float = 1.0) -> str:
    if not math.isfinite(iv.estimate):
        return "n/a"
    e, lo, hi = iv.estimate * scale, iv.low * scale, iv.high * scale
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return f"{_num(e)} (n = {iv.n})"
    ref = max(abs(e), abs(lo), abs(hi))
    digits = 3 if ref < 1 else 2 if ref < 10 else 1 if ref < 1000 else 0
    return f"{e:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _cell(rows: Rows, metric: str) -> str:
    iv = point_interval(rows, metric)
    return _iv(iv, 100.0 if metric == "failure_ratio" else 1.0)


def _select(rows: Rows, **where: Any) -> list[Mapping[str, Any]]:
    return [r for r in rows if all(
        math.isclose(r[k], v) if isinstance(v, float) else r[k] == v
        for k, v in where.items())]


def _densities(rows: Rows) -> list[float]:
    return sorted({float(r["density_per_m2"]) for r in rows})


def _series(rows: Rows) -> list[str]:
    return list(dict.fromkeys(r["series"] for r in rows))


def _seeds(rows: Rows) -> str:
    seeds = sorted({int(r["seed"]) for r in rows})
    return f"{seeds[0]}-{seeds[-1]}" if seeds else "none"


def _source(study: str, rows: Rows) -> str:
    n = min((len(g) for g in _by(rows, ("series", "density_per_m2", "layout",
                                         "drones")).values()), default=0)
    return _SOURCE.format(study=study, seeds=_seeds(rows), n=n)


def _by(rows: Rows, keys: Sequence[str]) -> dict[tuple[Any, ...], list[Mapping[str, Any]]]:
    out: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for r in rows:
        out.setdefault(tuple(r[k] for k in keys), []).append(r)
    return out


def _seed_values(rows: Rows, metric: str) -> dict[int, float]:
    return {int(r["seed"]): r[metric] for r in rows}


def _md(head: Sequence[str], body: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(row) + " |" for row in body]
    return "\n".join(lines)


def _metrics_table(study: str, rows: Rows) -> str:
    body = []
    for d in _densities(rows):
        for s in _series(rows):
            g = _select(rows, series=s, density_per_m2=d)
            if g:
                body.append([str(g[0]["sensors"]), s] + [_cell(g, m) for m, _ in _METRICS])
    return (_source(study, rows) + _METHODS + "\n\n"
            + _md(["sensors", "planner"] + [h for _, h in _METRICS], body))


def _rng() -> np.random.Generator:
    return np.random.default_rng(BOOTSTRAP_SEED)


def _ratio_row(label: str, key: str, many: Rows, one: Rows) -> list[str] | None:
    """One row of a scaling table: ``many`` (M drones) paired with ``one`` (one drone) by
    density and seed."""
    pb = {(r["seed"], r["density_per_m2"]): r for r in one}
    pairs = [(r, pb[(r["seed"], r["density_per_m2"])]) for r in many
             if (r["seed"], r["density_per_m2"]) in pb]
    if not pairs:
        return None
    path = [x["path_length_m"] / y["path_length_m"] for x, y in pairs]
    lat = [x["drones"] * x["latency_s"] / y["latency_s"] for x, y in pairs]
    loc = sum(x["sensors"] - x["unlocalized"] for x, _ in pairs) / \
        sum(x["sensors"] for x, _ in pairs)
    return [label, key, str(len(pairs)), _iv(bootstrap_mean_interval(path, _rng())),
            _iv(bootstrap_mean_interval(lat, _rng())), f"{max(lat):.2f}", f"{loc:.4f}"]


def _base(series: str) -> str:
    """The one-drone series a series is paired with (balancing needs two drones)."""
    return "SSEDMAG-reduced" if series == "SSEDMAG-reduced-balanced" else series


_PAIRING = ("the same field flown by one drone (docs-one; for the balanced variant, by "
            "SSEDMAG-reduced, which has nothing to balance with one drone). Per field: "
            "path M / path 1 and latency M / (latency 1 / M); mean of the per-field ratios "
            "with its 95 % percentile bootstrap interval")
_RATIO_HEAD = ("path M / path 1", "latency M / (latency 1 / M)", "largest latency ratio")


def _ratio_table(data: Data) -> str:
    one, six = data["docs-one"], data["docs-six"]
    body = []
    for s in _DYNAMIC:
        for d in [*_densities(six), None]:
            a = _select(six, series=s) if d is None else _select(six, series=s,
                                                                 density_per_m2=d)
            b = _select(one, series=_base(s)) if d is None else _select(
                one, series=_base(s), density_per_m2=d)
            key = "all" if d is None else str(a[0]["sensors"]) if a else ""
            row = _ratio_row(s, key, a, b)
            if row is not None:
                body.append(row)
    return (_source("docs-six", six) + "Each six-drone field (docs-six, M = 6) is paired "
            "with " + _PAIRING + "; `all` pools the densities.\n\n"
            + _md(["planner", "sensors", "fields", *_RATIO_HEAD, "localized (6 drones)"],
                  body))


def _scaling_table(data: Data) -> str:
    one, six, multi = data["docs-one"], data["docs-six"], data["docs-multi"]
    d = _densities(multi)[0]
    body = []
    for s in _DYNAMIC:
        b = _select(one, series=_base(s), density_per_m2=d)
        for m in sorted({int(r["drones"]) for r in multi} | {6}):
            rows = six if m == 6 else multi
            row = _ratio_row(s, str(m), _select(rows, series=s, density_per_m2=d,
                                                drones=m), b)
            if row is not None:
                body.append(row)
    sensors = _select(multi, density_per_m2=d)[0]["sensors"]
    return (_source("docs-multi", multi) + f"{sensors} sensors; M = 2, 4 and 9 from "
            "docs-multi, M = 6 from docs-six; each field is paired with " + _PAIRING
            + ".\n\n" + _md(["planner", "M", "fields", *_RATIO_HEAD, "localized (M drones)"],
                             body))


def _gain(unbal: Rows, bal: Rows) -> tuple[Interval, int, int]:
    """1 - mean balanced / mean unbalanced latency, paired by seed, and the wins."""
    a, b = _seed_values(bal, "latency_s"), _seed_values(unbal, "latency_s")
    r = relative_interval(a, b, _rng())
    cmp = paired_comparison(a, b)
    return (Interval(-r.estimate, -r.high, -r.low, r.n, r.method), cmp.a_lower,
            cmp.a_lower + cmp.a_higher + cmp.ties)


def _layout_rows(data: Data, layout: str) -> list[Mapping[str, Any]]:
    """The rows of docs-balancing on ``layout``, their series labels without the layout."""
    return [{**r, "series": r["series"].removesuffix(f" ({layout})")}
            for r in data["docs-balancing"] if r["layout"] == layout]


def _fig12_points(data: Data) -> list[tuple[str, Rows, Rows]]:
    out: list[tuple[str, Rows, Rows]] = []
    sources = [("grown", data["docs-six"])] + [
        (lay, _layout_rows(data, lay)) for lay in ("clustered", "hotspot")]
    for layout, rows in sources:
        for d in _densities(rows):
            u = _select(rows, series="SSEDMAG-reduced", density_per_m2=d)
            b = _select(rows, series="SSEDMAG-reduced-balanced", density_per_m2=d)
            if u and b:
                out.append((layout, u, b))
    return out


def _fig12_table(data: Data) -> str:
    lo, hi, tol = _FIG12
    body = []
    for layout, u, b in _fig12_points(data):
        g, wins, n = _gain(u, b)
        v = range_verdict(g, lo - tol, hi + tol, g.n)
        body.append([layout, str(u[0]["sensors"]), str(n), _cell(u, "latency_s"),
                     _cell(b, "latency_s"), _iv(g, 100.0), f"{wins}/{n}", v])
    return ("From `sedmag reproduce --docs` (studies docs-six for grown fields, "
            "docs-balancing for clustered and hotspot ones; rows in `docs/results-data/`), "
            f"held-out seeds {_seeds(data['docs-balancing'])}, six drones. Gain = 1 - mean "
            "balanced / mean unbalanced latency over the same fields, in %, with its paired "
            "95 % bootstrap interval (fields resampled with their pair); wins = fields where "
            "the balanced latency is lower; verdict against the paper's 7.2-21.7 % "
            "(sedmag.study.claims: holds inside, differs outside, inconclusive across an "
            "edge).\n\n"
            + _md(["layout", "sensors", "fields", "unbalanced (s)", "balanced (s)",
                   "gain (%)", "wins", "verdict"], body))


#: The Zcurve series of docs-one and docs-six: reception model x which fixes count.
_ZCURVES = ("Zcurve", "Zcurve (disk)", "Zcurve (every fix)", "Zcurve (disk, every fix)")


def _zcurve_table(data: Data) -> str:
    body = []
    for study in ("docs-one", "docs-six"):
        for s in _ZCURVES:
            for d in _densities(data[study]):
                g = _select(data[study], series=s, density_per_m2=d)
                if g:
                    body.append([str(g[0]["drones"]), "disk" if "disk" in s else "measured",
                                 "every" if "every fix" in s else "tested",
                                 str(g[0]["sensors"]), str(len(g)),
                                 _cell(g, "failure_ratio"), _cell(g, "beacon_points"),
                                 _cell(g, "beacons_per_sensor")])
    return ("From `sedmag reproduce --docs` (studies docs-one and docs-six, rows in "
            f"`docs/results-data/`), held-out seeds {_seeds(data['docs-one'])}. "
            "`disk` reception: a sensor hears a beacon iff its true distance is within "
            "range (the paper's implicit model); `measured`: iff its shadowed RSS meets the "
            "sensitivity (our default). `every` fix counts (the paper's rule, `fix_test = "
            "\"none\"`) or only a `tested` one, which passed the sensor's consistency test "
            "(our default; docs/faults.md). " + _METHODS + "\n\n"
            + _md(["drones", "reception", "fixes", "sensors", "fields", "failure (%)",
                   "beacon points", "beacons/sensor"], body))


# -- paper vs ours ---------------------------------------------------------------------

def _points(rows: Rows, series: Sequence[str], metric: str) -> dict[str, list[Point]]:
    fig = FigureSpec(id="docs", title="", x="density_per_m2", y=metric,
                     series=tuple(series), file="")
    return figure_points(rows, fig)


def _span(rows: Rows, series: str, metric: str, scale: float = 1.0) -> str:
    vals = [point_interval(_select(rows, series=series, density_per_m2=d), metric).estimate
            * scale for d in _densities(rows)]
    vals = [v for v in vals if math.isfinite(v)]
    if not vals:
        return "n/a"
    lo, hi = _num(min(vals)), _num(max(vals))
    return lo if lo == hi else f"{lo}-{hi}"


def _wins(rows: Rows, a: str, b: str, metric: str) -> tuple[int, int]:
    lower = total = 0
    for d in _densities(rows):
        cmp = paired_comparison(_seed_values(_select(rows, series=a, density_per_m2=d), metric),
                                _seed_values(_select(rows, series=b, density_per_m2=d), metric))
        lower += cmp.a_lower
        total += cmp.a_lower + cmp.a_higher + cmp.ties
    return lower, total


def _claim(text: str, paper: str, setting: str, rows: Rows, series: Sequence[str],
           metric: str, check: Mapping[str, Any], cause: Callable[[], str],
           extra: str = "") -> list[str]:
    names = list(series) + ([check["than"]] if "than" in check else [])
    r = evaluate_claim(text, {"series": list(series), **check}, _points(rows, names, metric),
                       "density", percent=metric == "failure_ratio")
    ours = r.ours + (f"; {extra}" if extra else "")
    why = cause() if r.verdict.startswith("differs") else "-"
    return [text, paper, ours, setting, r.verdict, why]


def _claims_table(data: Data) -> str:
    one, six = data["docs-one"], data["docs-six"]
    cfg = DroneConfig()
    speed = cfg.speed_mps

    def zc_cause(rows: Rows) -> str:
        every = _span(rows, "Zcurve (every fix)", "failure_ratio", 100)
        paper = _span(rows, "Zcurve (disk, every fix)", "failure_ratio", 100)
        return (f"the fixes that fail the sensors' consistency test count as failures here "
                f"(docs/faults.md): when every fix of three beacons counts, as in the paper, "
                f"the same curve leaves {every} %, and {paper} % with disk reception too "
                f"(the paper's model; table in baselines.md)")

    def zc_six() -> str:
        return (zc_cause(six) + f"; the per-sector curves have "
                f"{_span(six, 'Zcurve', 'beacon_points')} beacon points against "
                f"{_span(one, 'Zcurve', 'beacon_points')} with one drone")

    def crlb() -> str:
        return ("the Cramer-Rao bound of each variant's own beacons is "
                + ", ".join(f"{s} {_span(six, s, 'crlb_rmse_m')} m" for s in _DYNAMIC)
                + ": the beacons' geometry at sigma sqrt(3) dB, not the solver")

    def bps() -> str:
        return ("repeats after silence under shadowing and probes at 2 d0 add receptions "
                "the paper's disk would not (breakdown per kind: fidelity.md)")

    def zc_energy() -> str:
        return (f"Zcurve's route is fixed ({_span(six, 'Zcurve', 'energy_j')} J at every "
                f"density) while the reduced variant's grows with its targets "
                f"({_span(six, 'SSEDMAG-reduced', 'energy_j')} J)")

    def versus(rows: Rows, a: str, b: str, energy: bool = True) -> Callable[[], str]:
        def rel(metric: str) -> str:
            out = []
            for d in _densities(rows):
                x = point_interval(_select(rows, series=a, density_per_m2=d), metric)
                y = point_interval(_select(rows, series=b, density_per_m2=d), metric)
                out.append(f"{100 * (x.estimate / y.estimate - 1):+.0f} %")
            return ", ".join(out)

        sizes = ", ".join(str(_select(rows, density_per_m2=d)[0]["sensors"])
                          for d in _densities(rows))
        note = (f"; energy is {cfg.move_energy_j_per_m:g} J per metre plus "
                f"{cfg.beacon_energy_j:g} J per beacon (eq. 13), so the path decides"
                if energy else "")
        return lambda: (f"against {b} on the same fields, {a}'s path is {rel('path_length_m')} "
                        f"and its beacons {rel('beacon_points')} at {sizes} sensors{note}")

    def imbalance() -> str:
        def ratio(s: str) -> str:
            v = [r["latency_s"] / r["drone_busy_mean_s"] for r in _select(six, series=s)]
            return _iv(bootstrap_mean_interval(v, _rng()))

        return (versus(six, "SSEDMAG-reduced", "SSEDMAG", energy=False)() + "; the latency is the "
                "slowest drone's: " + ratio("SSEDMAG-reduced") + " times the mean drone's "
                "busy time (latency less waits) for the reduced variant against "
                + ratio("SSEDMAG") + " for SSEDMAG (per field, all densities)")

    def level() -> str:
        per = [point_interval(_select(six, series="SSEDMAG-reduced-balanced",
                                      density_per_m2=d), "path_length_m").estimate / 6 / speed
               for d in _densities(six)]
        ratio = [r["latency_s"] / r["drone_busy_mean_s"]
                 for r in _select(six, series="SSEDMAG-reduced-balanced")]
        return (f"flight alone takes an average drone {_num(min(per))}-{_num(max(per))} s "
                f"(total path / 6 at our default {speed:g} m/s), and the slowest drone, "
                "whose time is the latency, is busy "
                f"{_iv(bootstrap_mean_interval(ratio, _rng()))} times as long as the mean "
                "drone (balanced variant, per field)")

    def dreams() -> str:
        return (f"our DREAMS searches every sensor with WSA, as SEDMAG: "
                f"{_span(one, 'DREAMS', 'beacons_per_sensor')} beacons per sensor against "
                f"the reduced variant's {_span(one, 'SSEDMAG-reduced', 'beacons_per_sensor')}")

    def gain(rows: Rows) -> Callable[[], str]:
        def cause() -> str:
            spread = []
            for d in _densities(rows):
                u = _seed_values(_select(rows, series="SSEDMAG-reduced", density_per_m2=d),
                                 "latency_s")
                b = _seed_values(_select(rows, series="SSEDMAG-reduced-balanced",
                                         density_per_m2=d), "latency_s")
                g = [100 * (1 - b[s] / u[s]) for s in u if s in b]
                spread.append(f"{min(g):+.0f} to {max(g):+.0f} %")
            return ("not found; the per-field gains spread widely (" + ", ".join(spread)
                    + " per density), so balancing gains little on some fields and much "
                    "on others (per-layout table below)")
        return cause

    tol0 = {"value": 0, "tolerance": 0.0005}
    red_energy = _wins(six, "SSEDMAG-reduced", "SSEDMAG", "energy_j")
    red_lat = _wins(six, "SSEDMAG-reduced", "SSEDMAG", "latency_s")
    red_zc = [_wins(_select(six, density_per_m2=d), "SSEDMAG-reduced", "Zcurve", "energy_j")
              for d in _densities(six)]
    rows = [
        _claim("SEDMAG variants localize every sensor (Fig. 5)", "0 %", "6 drones", six,
               _DYNAMIC, "failure_ratio", {"kind": "at_most", **tol0}, lambda: "-"),
        _claim("The same with one drone", "0 %", "1 drone", one,
               ("SEDMAG", "SSEDMAG", "SSEDMAG-reduced"), "failure_ratio",
               {"kind": "at_most", **tol0}, lambda: "-"),
        _claim("Zcurve's failure (Fig. 5)", "2.5-2.7 %", "6 drones", six, ("Zcurve",),
               "failure_ratio", {"kind": "between", "low": 0.025, "high": 0.027,
                                 "tolerance": 0.0005}, zc_six),
        _claim("Zcurve's failure, one drone", "2.5-2.7 % (multi-drone)", "1 drone", one,
               ("Zcurve",), "failure_ratio", {"kind": "between", "low": 0.025,
                                               "high": 0.027, "tolerance": 0.0005},
               lambda: zc_cause(one)),
        _claim("SEDMAG variants' RMSE under 0.3 m (Fig. 6)", "< 0.3 m", "6 drones", six,
               _DYNAMIC, "rmse_m", {"kind": "at_most", "value": 0.3}, crlb),
        _claim("Reduced receives 7.49-8.54 beacons per sensor (Fig. 7)", "7.49-8.54",
               "6 drones", six, ("SSEDMAG-reduced",), "beacons_per_sensor",
               {"kind": "between", "low": 7.49, "high": 8.54, "tolerance": 0.005}, bps),
        _claim("The same with one drone", "7.49-8.54", "1 drone", one, ("SSEDMAG-reduced",),
               "beacons_per_sensor", {"kind": "between", "low": 7.49, "high": 8.54,
                                      "tolerance": 0.005}, bps),
        _claim("Reduced below SSEDMAG in energy (Fig. 8)", "lowest", "6 drones", six,
               ("SSEDMAG-reduced",), "energy_j", {"kind": "below", "than": "SSEDMAG"},
               versus(six, "SSEDMAG-reduced", "SSEDMAG"),
               "lower on {} of {} paired fields".format(*red_energy)),
        _claim("The same with one drone", "lowest", "1 drone", one, ("SSEDMAG-reduced",),
               "energy_j", {"kind": "below", "than": "SSEDMAG"},
               versus(one, "SSEDMAG-reduced", "SSEDMAG"),
               "lower on {} of {} paired fields".format(
                   *_wins(one, "SSEDMAG-reduced", "SSEDMAG", "energy_j"))),
        _claim("Reduced below Zcurve in energy (Fig. 8: lowest of all)", "lowest",
               "6 drones", six, ("SSEDMAG-reduced",), "energy_j",
               {"kind": "below", "than": "Zcurve"}, zc_energy,
               "lower on " + ", ".join(f"{w} of {n}" for w, n in red_zc)
               + " paired fields at " + ", ".join(f"{d:g}" for d in _densities(six))
               + " /m^2"),
        _claim("Reduced below SSEDMAG in latency (Sec. IV-B-2)", "lower", "6 drones", six,
               ("SSEDMAG-reduced",), "latency_s", {"kind": "below", "than": "SSEDMAG"},
               imbalance,
               f"lower on {red_lat[0]} of {red_lat[1]} paired fields"),
        _claim("Latency level with six drones (Fig. 12)", f"< {_FIG12_LEVEL_S:g} s (axis)",
               "6 drones", six, ("SSEDMAG-reduced", "SSEDMAG-reduced-balanced"),
               "latency_s", {"kind": "at_most", "value": _FIG12_LEVEL_S}, level),
        _claim("Reduced more accurate than DREAMS (Fig. 9)", "lower error", "1 drone", one,
               ("SSEDMAG-reduced",), "rmse_m", {"kind": "below", "than": "DREAMS"}, dreams),
        _claim("Reduced cheaper than DREAMS (Fig. 10)", "less energy", "1 drone", one,
               ("SSEDMAG-reduced",), "energy_j", {"kind": "below", "than": "DREAMS"}, dreams),
        _claim("Balancing lowers latency (Fig. 12), grown fields", "7.2-21.7 %", "6 drones",
               six, ("SSEDMAG-reduced-balanced",), "latency_s",
               {"kind": "relative_below", "than": "SSEDMAG-reduced", "low": _FIG12[0],
                "high": _FIG12[1], "tolerance": _FIG12[2]}, gain(six)),
    ]
    for layout in ("clustered", "hotspot"):
        lay = _layout_rows(data, layout)
        rows.append(_claim(f"The same, {layout} fields", "7.2-21.7 %", "6 drones", lay,
                           ("SSEDMAG-reduced-balanced",), "latency_s",
                           {"kind": "relative_below", "than": "SSEDMAG-reduced",
                            "low": _FIG12[0], "high": _FIG12[1], "tolerance": _FIG12[2]},
                           gain(lay)))
    return ("From `sedmag reproduce --docs` (studies docs-one, docs-six, docs-balancing; "
            f"rows in `docs/results-data/`), held-out seeds {_seeds(six)}, 30 fields per "
            "point, sigma sqrt(3) dB. Verdicts from the intervals (sedmag.study.claims): "
            "holds when every point's 95 % interval lies within the claim (or on its "
            "side), differs when one lies wholly outside, inconclusive otherwise; the "
            "measured cause of each difference in the last column.\n\n"
            + _md(["claim (figure)", "paper", "ours", "setting", "verdict",
                   "measured cause"], rows))


def docs_tables(data: Data) -> dict[str, Callable[[], str]]:
    """Every generated table by marker name, rendered on demand from ``data`` (rows by
    docs study)."""
    return {
        "paper-claims": lambda: _claims_table(data),
        "one-drone": lambda: _metrics_table("docs-one", data["docs-one"]),
        "six-drones": lambda: _metrics_table("docs-six", data["docs-six"]),
        "six-over-one": lambda: _ratio_table(data),
        "drones-scaling": lambda: _scaling_table(data),
        "fig12-layouts": lambda: _fig12_table(data),
        "zcurve-failure": lambda: _zcurve_table(data),
    }
