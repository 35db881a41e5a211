"""Verdicts from intervals (sedmag.study.claims): constructed rows for every verdict of
every claim kind, the minimum n per point, and the non-negative interval of the mean."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sedmag.core.errors import ConfigError
from sedmag.study.aggregate import figure_points, point_interval
from sedmag.study.claims import check_claim_spec, evaluate_claim, range_verdict, sign_verdict
from sedmag.study.spec import FigureSpec
from sedmag.study.stats import MIN_N, Interval, mean_interval, t_factor


def _rows(series, metric, by_x, sensors=100, unlocalized=None):
    """Rows of one series: ``by_x`` maps x to the per-seed values of ``metric``."""
    out = []
    for x, values in by_x.items():
        for seed, v in enumerate(values):
            row = {"series": series, "seed": seed, "density_per_m2": float(x),
                   "sensors": sensors, "unlocalized": 0, metric: v}
            if unlocalized is not None:
                row["unlocalized"] = unlocalized[x][seed]
                row["sensors"] = sensors[x][seed] if isinstance(sensors, dict) else sensors
            out.append(row)
    return out


def _points(rows, y, series=("A", "B")):
    fig = FigureSpec("f", "f", "density_per_m2", y, tuple(series), "f.png")
    return figure_points(rows, fig)


def _verdict(check, rows, y, series=("A", "B")):
    return evaluate_claim("claim", check, _points(rows, y, series), "density").verdict


def _spread(mean, sd, n):
    """``n`` values with exactly this mean and sample standard deviation."""
    z = np.linspace(-1.0, 1.0, n)
    z = (z - z.mean()) / z.std(ddof=1)
    return list(mean + sd * z)


# -- range claims (between) ------------------------------------------------------------

def test_a_range_claim_holds_when_the_interval_lies_inside():
    rows = _rows("A", "beacons_per_sensor", {1: _spread(8.0, 0.2, 20)})
    check = {"kind": "between", "series": ["A"], "low": 7.49, "high": 8.54}
    assert _verdict(check, rows, "beacons_per_sensor", ("A",)) == "holds"


def test_a_range_claim_differs_when_the_interval_lies_outside():
    rows = _rows("A", "beacons_per_sensor", {1: _spread(9.7, 0.2, 20)})
    check = {"kind": "between", "series": ["A"], "low": 7.49, "high": 8.54}
    v = _verdict(check, rows, "beacons_per_sensor", ("A",))
    assert v.startswith("differs: A at density = 1 is 9.7 [") and "outside [7.49, 8.54]" in v


def test_a_range_claim_is_inconclusive_when_the_interval_overlaps_an_edge():
    # the estimate (8.6) is outside, the interval is not: not "differs"
    rows = _rows("A", "beacons_per_sensor", {1: _spread(8.6, 0.3, 12)})
    check = {"kind": "between", "series": ["A"], "low": 7.49, "high": 8.54}
    v = _verdict(check, rows, "beacons_per_sensor", ("A",))
    assert v.startswith("inconclusive") and "overlaps the edge of" in v


def test_zcurve_failure_of_the_issue_is_inconclusive_not_differs():
    # 1 unlocalized of 135 sensors over 10 missions: 0.74 % [0.02, 4.06] (Clopper-Pearson)
    sensors = {1: [13] * 5 + [14] * 5}
    failed = {1: [1] + [0] * 9}
    rows = _rows("Z", "failure_ratio", {1: [0.0] * 10}, sensors=sensors, unlocalized=failed)
    iv = _points(rows, "failure_ratio", ("Z",))["Z"][0].interval
    assert iv.estimate == pytest.approx(0.0074, abs=5e-5)
    assert iv.low == pytest.approx(0.0002, abs=5e-5) and iv.high == pytest.approx(0.0406,
                                                                                abs=5e-5)
    check = {"kind": "between", "series": ["Z"], "low": 0.025, "high": 0.027,
             "tolerance": 0.0005}
    v = _verdict(check, rows, "failure_ratio", ("Z",))
    assert v.startswith("inconclusive") and "overlaps" in v


def test_a_tolerance_widens_the_range_on_both_sides():
    rows = _rows("A", "beacons_per_sensor", {1: _spread(8.55, 0.01, 20)})
    check = {"kind": "between", "series": ["A"], "low": 7.49, "high": 8.54}
    assert _verdict(check, rows, "beacons_per_sensor", ("A",)).startswith("differs")
    assert _verdict({**check, "tolerance": 0.02}, rows, "beacons_per_sensor",
                    ("A",)) == "holds"
    low = _rows("A", "beacons_per_sensor", {1: _spread(7.48, 0.01, 20)})
    assert _verdict(check, low, "beacons_per_sensor", ("A",)).startswith("differs")
    assert _verdict({**check, "tolerance": 0.02}, low, "beacons_per_sensor",
                    ("A",)) == "holds"


# -- one-sided claims (at_most) ----------------------------------------------------------

def test_a_one_sided_claim_holds_differs_and_is_inconclusive_by_its_interval():
    check = {"kind": "at_most", "series": ["A"], "value": 0.3}
    below = _rows("A", "rmse_m", {1: _spread(0.2, 0.02, 15)})
    above = _rows("A", "rmse_m", {1: _spread(0.4, 0.02, 15)})
    edge = _rows("A", "rmse_m", {1: _spread(0.29, 0.05, 15)})  # estimate below, not the CI
    assert _verdict(check, below, "rmse_m", ("A",)) == "holds"
    assert _verdict(check, above, "rmse_m", ("A",)).startswith("differs")
    assert _verdict(check, edge, "rmse_m", ("A",)).startswith("inconclusive")


def test_zero_failures_hold_at_the_claims_precision_once_the_count_is_large():
    check = {"kind": "at_most", "series": ["A"], "value": 0, "tolerance": 0.0005}
    few = _rows("A", "failure_ratio", {1: [0.0] * 10}, sensors=24)  # CI [0, 1.5 %]
    many = _rows("A", "failure_ratio", {1: [0.0] * 100}, sensors=240)  # CI [0, 0.015 %]
    assert _verdict(check, few, "failure_ratio", ("A",)).startswith("inconclusive")
    assert _verdict(check, many, "failure_ratio", ("A",)) == "holds"
    assert _verdict({**check, "tolerance": 0}, many, "failure_ratio",
                    ("A",)).startswith("inconclusive")  # exactly 0 never holds


def test_one_point_that_differs_makes_the_claim_differ_and_is_named():
    check = {"kind": "at_most", "series": ["A"], "value": 0.3}
    rows = _rows("A", "rmse_m", {1: _spread(0.2, 0.02, 15), 2: _spread(0.29, 0.05, 15),
                                 3: _spread(0.5, 0.02, 15)})
    v = _verdict(check, rows, "rmse_m", ("A",))
    assert v.startswith("differs: A at density = 3 is 0.5")


# -- paired claims (below / above) -------------------------------------------------------

def test_paired_claims_are_decided_by_the_paired_difference_interval():
    base = _spread(10.0, 3.0, 12)  # large spread between fields, small within a pair
    lower = [b - 1.0 + 0.05 * (i % 3) for i, b in enumerate(base)]
    rows = _rows("A", "energy_j", {1: lower}) + _rows("B", "energy_j", {1: base})
    below = {"kind": "below", "series": ["A"], "than": "B"}
    above = {"kind": "above", "series": ["A"], "than": "B"}
    assert _verdict(below, rows, "energy_j") == "holds"
    v = _verdict(above, rows, "energy_j")
    assert v.startswith("differs") and "not above 0" in v
    # the unpaired intervals overlap; only the pairing decides
    pts = _points(rows, "energy_j")
    assert pts["A"][0].interval.high > pts["B"][0].interval.low


def test_the_paired_difference_of_the_issue_is_inconclusive_for_either_sign():
    n = 10
    half = (1.17 + 0.68) / 2
    d = _spread((1.17 - 0.68) / 2, half * math.sqrt(n) / t_factor(n), n)
    base = _spread(20.0, 2.0, n)
    rows = (_rows("A", "latency_s", {1: [b + x for b, x in zip(base, d, strict=True)]})
            + _rows("B", "latency_s", {1: base}))
    iv = mean_interval(d)
    assert (round(iv.low, 2), round(iv.high, 2)) == (-0.68, 1.17)
    for kind in ("below", "above"):
        v = _verdict({"kind": kind, "series": ["A"], "than": "B"}, rows, "latency_s")
        assert v.startswith("inconclusive") and "includes 0" in v


def test_relative_claims_are_decided_by_the_paired_relative_interval():
    base = _spread(100.0, 20.0, 20)
    cut = [b * (0.85 + 0.01 * (i % 3)) for i, b in enumerate(base)]  # 12-15 % lower
    rows = _rows("A", "latency_s", {1: cut}) + _rows("B", "latency_s", {1: base})
    check = {"kind": "relative_below", "series": ["A"], "than": "B", "low": 0.072,
             "high": 0.217}
    assert _verdict(check, rows, "latency_s") == "holds"
    assert _verdict({**check, "low": 0.30, "high": 0.40}, rows,
                    "latency_s").startswith("differs")
    assert _verdict({**check, "low": 0.0, "high": 0.14}, rows,
                    "latency_s").startswith("inconclusive")


# -- increasing ---------------------------------------------------------------------------

def test_increasing_holds_differs_and_is_inconclusive_by_the_end_intervals():
    grows = _rows("A", "energy_j", {1: _spread(100, 5, 12), 2: _spread(200, 5, 12)})
    falls = _rows("A", "energy_j", {1: _spread(200, 5, 12), 2: _spread(100, 5, 12)})
    flat = _rows("A", "energy_j", {1: _spread(100, 10, 12), 2: _spread(105, 10, 12)})
    dips = _rows("A", "energy_j", {1: _spread(100, 10, 12), 2: _spread(97, 10, 12)})
    check = {"kind": "increasing", "series": ["A"]}
    assert _verdict(check, grows, "energy_j", ("A",)) == "holds"
    assert _verdict(check, falls, "energy_j", ("A",)).startswith("differs: A falls")
    assert _verdict(check, flat, "energy_j", ("A",)).startswith("inconclusive")
    assert _verdict(check, dips, "energy_j", ("A",)).startswith("inconclusive")


# -- the minimum n ------------------------------------------------------------------------

@pytest.mark.parametrize("check, y", [
    ({"kind": "at_most", "series": ["A"], "value": 0.3}, "rmse_m"),
    ({"kind": "below", "series": ["A"], "than": "B"}, "rmse_m"),
    ({"kind": "relative_below", "series": ["A"], "than": "B", "low": 0.4, "high": 0.8},
     "rmse_m"),
    ({"kind": "increasing", "series": ["B"]}, "rmse_m"),
])
def test_fewer_than_min_n_missions_are_inconclusive_whatever_the_interval(check, y):
    assert MIN_N == 10

    def rows(n):
        return (_rows("A", y, {1: _spread(0.1, 0.001, n), 2: _spread(0.1, 0.001, n)})
                + _rows("B", y, {1: _spread(0.2, 0.001, n), 2: _spread(0.4, 0.001, n)}))

    assert _verdict(check, rows(MIN_N), y) == "holds"
    v = _verdict(check, rows(MIN_N - 1), y)
    assert v.startswith("inconclusive") and f"n = {MIN_N - 1} < {MIN_N}" in v


def test_the_rule_functions_on_hand_made_intervals():
    iv = Interval(1.0, 0.5, 1.5, 30, "student-t")
    assert range_verdict(iv, 0.0, 2.0, 30) == "holds"
    assert range_verdict(iv, 1.6, 2.0, 30) == "differs"
    assert range_verdict(iv, 1.5, 2.0, 30) == "inconclusive"  # touches: overlaps
    assert range_verdict(iv, 0.0, 2.0, MIN_N - 1) == "inconclusive"
    assert sign_verdict(iv, +1, 30) == "holds" and sign_verdict(iv, -1, 30) == "differs"
    assert sign_verdict(Interval(0.2, -0.68, 1.17, 30, "student-t"), -1, 30) == "inconclusive"
    assert sign_verdict(Interval(0.0, 0.0, 0.0, 30, "student-t"), -1, 30) == "differs"
    assert range_verdict(Interval(1.0, math.nan, math.nan, 30, "student-t"), 0, 2,
                         30) == "inconclusive"


# -- the non-negative interval ------------------------------------------------------------

def test_a_skewed_non_negative_metric_has_a_non_negative_interval():
    values = [0.05] * 9 + [4.0]  # one field far off: the t-interval goes below zero
    rows = _rows("A", "rmse_m", {1: values})
    assert mean_interval(values).low < 0
    iv = point_interval(rows, "rmse_m")
    assert iv.method == "percentile-bootstrap"
    assert iv.estimate == pytest.approx(np.mean(values))  # the arithmetic mean, as plotted
    assert 0.05 <= iv.low < iv.estimate < iv.high <= 4.0
    assert point_interval(list(reversed(rows)), "rmse_m") == iv  # seeded, order-free


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0.0, 1e4, allow_nan=False), min_size=2, max_size=40))
def test_every_non_negative_sample_gets_an_interval_within_its_range(values):
    iv = point_interval(_rows("A", "energy_j", {1: values}), "energy_j")
    assert min(values) <= iv.low <= iv.high <= max(values)
    assert iv.low >= 0.0


@pytest.mark.parametrize("check, message", [
    ({"kind": "between", "series": ["A"], "low": 0, "high": 1, "tolerance": -0.1},
     "tolerance: expected a number >= 0"),
    ({"kind": "at_most", "series": ["A"], "value": 0, "tolerance": float("nan")},
     "tolerance: expected a number"),
    ({"kind": "below", "series": ["A"], "than": "B", "tolerance": 0.1},
     "tolerance: not a key of kind 'below'"),
])
def test_a_bad_tolerance_is_one_clear_error(check, message):
    with pytest.raises(ConfigError, match=message):
        check_claim_spec(check, ["A", "B"], "figure f claim 1")


def test_a_ratio_claim_reads_in_percent_with_the_same_verdict():
    sensors = {1: [13] * 5 + [14] * 5}
    rows = _rows("Z", "failure_ratio", {1: [0.0] * 10}, sensors=sensors,
                 unlocalized={1: [1] + [0] * 9})
    pts = _points(rows, "failure_ratio", ("Z",))
    check = {"kind": "between", "series": ["Z"], "low": 0.025, "high": 0.027,
             "tolerance": 0.0005}
    plain = evaluate_claim("c", check, pts, "density")
    pct = evaluate_claim("c", check, pts, "density", percent=True)
    assert pct.verdict.split(":")[0] == plain.verdict.split(":")[0] == "inconclusive"
    assert pct.ours == "Z: 0.7407 to 0.7407 %"
    assert "0.7407 [0.01875, 4.058] %, overlaps the edge of [2.45, 2.75] %" in pct.verdict
