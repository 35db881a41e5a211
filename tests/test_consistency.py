"""The sensor's own consistency test of its fix (issue 25 item 5): the statistic's
reference values and properties (sedmag.physics.consistency), and the mission that the
test keeps from counting sensors far off (sedmag.world.truth)."""

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sedmag import Scenario, get_planner, run_mission
from sedmag.core.config import LocalizationConfig, RadioConfig
from sedmag.physics.consistency import (
    FALSE_ALARM,
    MAX_SIGMA_FRACTION,
    beacon_variances,
    chi2_threshold,
    fix_statistics,
    link_excess,
    log_range_sigma,
    mirror_fit,
)
from sedmag.physics.localization import ragged_offsets, trilaterate_ragged

RADIO = RadioConfig()


def test_log_range_sigma_reference_values():
    # sqrt(3) dB, n = 3.3: sqrt(3) ln 10 / 33
    assert log_range_sigma(RADIO) == pytest.approx(0.120854375, rel=1e-8)
    # the air-to-ground line-of-sight law has exponent 2 (beacons only)
    a2g = RadioConfig(channel="a2g")
    assert log_range_sigma(a2g) == pytest.approx(math.sqrt(3) * math.log(10) / 20)
    assert log_range_sigma(a2g, beacon=False) == pytest.approx(log_range_sigma(RADIO))
    assert log_range_sigma(RadioConfig(sigma_db=0.0)) == 1e-6  # the floor


def test_beacon_variances_add_the_gnss_error_along_the_beacon():
    s = np.array([1.0, 10.0])
    base = log_range_sigma(RADIO) ** 2
    assert beacon_variances(s, RADIO, 0.0) == pytest.approx([base, base])
    assert beacon_variances(s, RADIO, 2.0) == pytest.approx([base + 4.0, base + 0.04])


def test_chi2_threshold_reference_values():
    # tabulated chi-square quantiles at 1 - 1e-3 (and 1 - 0.05) for 1, 2, 10 dof
    assert chi2_threshold(np.array([1, 2, 10])) == pytest.approx([10.828, 13.816, 29.588],
                                                                abs=1e-3)
    assert chi2_threshold(np.array([1]), 0.05) == pytest.approx([3.841], abs=1e-3)
    assert chi2_threshold(np.array([0]))[0] == math.inf
    assert FALSE_ALARM == 1e-3


def test_the_precision_limit_keeps_errors_beyond_half_the_range_at_the_false_alarm_rate():
    """r / 7.43 (FALSE_ALARM 1e-3): a circular Gaussian error of that sigma per axis is
    beyond half the range once in a thousand draws (the Rayleigh tail; an ellipse whose
    major semi-axis is that sigma is inside it), where three sigmas (r / 6) let 1.1 %."""
    assert MAX_SIGMA_FRACTION == pytest.approx(1 / 7.4338, rel=1e-4)
    e = np.random.default_rng(7).normal(0.0, MAX_SIGMA_FRACTION, (2_000_000, 2))
    beyond = float(np.mean(np.hypot(*e.T) > 0.5))
    assert beyond == pytest.approx(FALSE_ALARM, abs=1e-4)  # sd of the estimate: 2.2e-5
    wide = np.random.default_rng(8).normal(0.0, 1 / 6, (200_000, 2))
    assert float(np.mean(np.hypot(*wide.T) > 0.5)) == pytest.approx(math.exp(-4.5), abs=1e-3)


def test_fix_statistics_reference_values():
    """Four waypoints at ground distance a around the sensor, h above it: the Fisher
    information is 2 a^2 / (d^4 var) times the identity, so the major variance is
    var d^4 / (2 a^2); at the true position with exact ranges the statistic is 0, and
    one range off by a factor e^x adds x^2 / var."""
    a, h = 5.0, 1.0
    w = np.array([[a, 0.0], [0.0, a], [-a, 0.0], [0.0, -a]])
    d = math.hypot(a, h)
    var = np.full(4, 0.01)
    offsets = ragged_offsets(np.array([4, 4]))
    slant = np.concatenate([np.full(4, d), [d * math.exp(0.2), d, d, d]])
    stat, major = fix_statistics(offsets, np.vstack([w, w]), slant, np.tile(var, 2),
                                 np.zeros((2, 2)), h)
    assert stat[0] == pytest.approx(0.0, abs=1e-20)
    assert stat[1] == pytest.approx(0.2**2 / 0.01)
    assert major == pytest.approx(np.full(2, 0.01 * d**4 / (2 * a * a)))


def test_collinear_waypoints_give_an_infinite_predicted_error():
    w = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    _, major = fix_statistics(ragged_offsets(np.array([3])), w, np.full(3, 2.0),
                              np.full(3, 0.01), np.array([[1.0, 0.0]]), 1.0)
    assert major[0] == math.inf


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(4, 12))
def test_the_fix_fits_at_least_as_well_as_the_truth(seed, m):
    """The solver minimizes the sum of squared log-range residuals, so (equal variances)
    the statistic at its fix is at most the statistic at the true position."""
    rng = np.random.default_rng(seed)
    truth = rng.uniform(-5, 5, 2)
    w = rng.uniform(-10, 10, (m, 2))
    h = 1.0
    true_slant = np.sqrt(((w - truth) ** 2).sum(axis=1) + h * h)
    slant = true_slant * np.exp(-rng.normal(0, log_range_sigma(RADIO), m))
    offsets = ragged_offsets(np.array([m]))
    fix = trilaterate_ragged(offsets, w, slant, h)
    var = np.full(m, log_range_sigma(RADIO) ** 2)
    at_fix, _ = fix_statistics(offsets, w, slant, var, fix, h)
    at_truth, _ = fix_statistics(offsets, w, slant, var, truth[None], h)
    assert at_fix[0] <= at_truth[0] * (1 + 1e-9) + 1e-9


def test_right_fixes_fail_at_about_the_false_alarm_rate():
    """Under the noise model, the statistic at the fix of well-placed beacons is
    chi-square with m - 2 dof: 20,000 sensors, 6 beacons each, reject about 1e-3 of
    them (binomial: 20 expected; well under 60), and a 10x wider residual rejects most."""
    rng = np.random.default_rng(25)
    n, m, h = 20_000, 6, 1.0
    sigma = log_range_sigma(RADIO)
    truth = rng.uniform(-3, 3, (n, 2))
    angles = rng.uniform(0, 2 * np.pi, (n, m))
    radius = rng.uniform(3, 10, (n, m))
    w = truth[:, None, :] + np.stack([radius * np.cos(angles), radius * np.sin(angles)], -1)
    true_slant = np.sqrt(((w - truth[:, None, :]) ** 2).sum(axis=2) + h * h)
    offsets = ragged_offsets(np.full(n, m))
    var = np.full(n * m, sigma**2)
    limit = chi2_threshold(np.full(n, m - 2))
    for scale, low, high in ((1.0, 0, 60), (10.0, n // 2, n)):
        slant = true_slant * np.exp(-rng.normal(0, scale * sigma, (n, m)))
        fix = trilaterate_ragged(offsets, w.reshape(-1, 2), slant.ravel(), h)
        stat, _ = fix_statistics(offsets, w.reshape(-1, 2), slant.ravel(), var, fix, h)
        assert low <= int((stat > limit).sum()) <= high


# a Zcurve sensor of seed 4000 at 20 % dead sensors: four of its five waypoints on the
# line x = 93.8, the sensor at (99.4, 41.0), its fix at the mirror image (87.3, 38.5)
NEAR_LINE = np.array([[93.8, 18.8], [56.2, 31.2], [93.8, 31.2], [93.8, 43.8], [93.8, 68.8]])
NEAR_LINE_GROUND = np.array([20.5, 37.3, 10.2, 8.4, 34.7])


def test_the_mirror_fit_finds_the_other_side_of_a_line_of_waypoints():
    s = np.sqrt(NEAR_LINE_GROUND**2 + 1.0)
    var = beacon_variances(s, RADIO, 0.0)
    offsets = ragged_offsets(np.array([5]))
    fix = np.array([[87.3, 38.5]])
    stat, major = fix_statistics(offsets, NEAR_LINE, s, var, fix, 1.0)
    assert math.sqrt(major[0]) < 1.2  # locally precise ...
    alt, alt_stat = mirror_fit(offsets, NEAR_LINE, s, var, fix, 1.0, 5 * np.sqrt(major))
    assert alt[0] == pytest.approx([100.26, 38.38], abs=0.05)  # ... but ambiguous
    assert stat[0] < alt_stat[0] < stat[0] + chi2_threshold(np.array([1]))[0]


# an SSEDMAG sensor of seed 4000 at beacon loss 0.5, its fix 0.69 m off: two beacons
# within 3.3 m make the predicted error 0.33 m, but its basin is wider than that
CLOSE = np.array([[40.05, 73.88], [40.05, 73.88], [34.33, 68.07], [31.36, 76.24],
                  [35.35, 82.23], [32.36, 83.93], [42.47, 84.43], [44.17, 83.13],
                  [45.28, 82.16], [44.66, 84.94], [40.34, 88.03], [25.39, 94.93],
                  [44.41, 94.43]])
CLOSE_SLANT = np.array([9.309, 9.793, 14.9, 7.16, 1.821, 3.263, 8.893, 12.056, 11.255,
                        10.25, 8.122, 15.33, 15.948])


def test_a_point_up_the_slope_of_the_fixs_own_basin_is_no_second_basin():
    """Five predicted sigmas from this fix the cost rises by less than the 1-dof
    quantile along the way to a constrained refit (the basin is wider than the close
    beacons' information says), with no ridge between: the same basin, not counted."""
    offsets = ragged_offsets(np.array([13]))
    var = beacon_variances(CLOSE_SLANT, RADIO, 0.0)
    fix = trilaterate_ragged(offsets, CLOSE, CLOSE_SLANT, 1.0, iterations=20)
    assert fix[0] == pytest.approx([34.084, 81.683], abs=0.01)
    stat, major = fix_statistics(offsets, CLOSE, CLOSE_SLANT, var, fix, 1.0)
    assert math.sqrt(major[0]) == pytest.approx(0.33, abs=0.01)
    _, alt_stat = mirror_fit(offsets, CLOSE, CLOSE_SLANT, var, fix, 1.0, 5 * np.sqrt(major))
    assert alt_stat[0] > stat[0] + chi2_threshold(np.array([1]))[0]


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_waypoints_all_around_leave_no_other_basin(seed):
    """Eight exact ranges from waypoints around the sensor: no fit five predicted
    sigmas away is within the 1-dof quantile of the fix's statistic (0)."""
    rng = np.random.default_rng(seed)
    angles = np.arange(8) * 2 * np.pi / 8 + rng.uniform(-0.3, 0.3, 8)
    radius = rng.uniform(4, 10, 8)
    w = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    s = np.sqrt(radius**2 + 1.0)
    var = beacon_variances(s, RADIO, 0.0)
    offsets = ragged_offsets(np.array([8]))
    _, major = fix_statistics(offsets, w, s, var, np.zeros((1, 2)), 1.0)
    _, alt_stat = mirror_fit(offsets, w, s, var, np.zeros((1, 2)), 1.0, 5 * np.sqrt(major))
    assert alt_stat[0] > chi2_threshold(np.array([1]))[0]


@settings(max_examples=100, deadline=None)
@given(st.floats(0.0, 40.0), st.floats(0.0, 40.0), st.floats(1e-3, 9.0), st.floats(1e-3, 9.0))
def test_link_excess_is_symmetric_and_grows_with_the_separation(x, y, var_a, var_b):
    a, b = np.array([[0.0, 0.0]]), np.array([[x, y]])
    va, vb = np.array([var_a]), np.array([var_b])
    excess = link_excess(a, b, va, vb, 10.0)[0]
    assert excess == pytest.approx(link_excess(b, a, vb, va, 10.0)[0])
    assert link_excess(a, 2 * b, va, vb, 10.0)[0] >= excess
    # within the range it is never positive; beyond it, smaller with larger errors
    assert (excess <= 0) == (math.hypot(x, y) <= 10.0)
    if excess > 0:
        assert link_excess(a, b, 4 * va, 4 * vb, 10.0)[0] <= excess


def test_link_excess_reference_value():
    # fixes 16 m apart, range 10 m, variances 3 + 1 m^2: (16 - 10) / 2
    assert link_excess(np.zeros((1, 2)), np.array([[0.0, 16.0]]), np.array([3.0]),
                       np.array([1.0]), 10.0)[0] == pytest.approx(3.0)


# ------------------------------------------------------------------ missions (world/)

LOSSY = Scenario(sensors=240, beacon_loss=0.8)


def _far_off(result):
    r = result.scenario["sensor_range_m"]
    return int((result.errors_m[result.localized] > r / 2).sum())


def test_no_localized_sensor_is_far_off_at_high_beacon_loss():
    """Issue 25's case: sedmag, 240 sensors, 80 % beacon loss, seed 5002. Without the
    test 239 sensors counted as localized, 97 of them more than half the radio range
    off (117.7 m at worst); with it none is, at most 2 sensors are left unlocalized
    (1 on this commit), and the rejected fixes are in the metrics."""
    result = run_mission(LOSSY, get_planner("sedmag"), seed=5002)
    assert _far_off(result) == 0
    assert result.localized_ratio >= 238 / 240
    m = result.metrics()
    assert isinstance(m["fixes_rejected"], int) and m["fixes_rejected"] > 0
    paper_rule = replace(LOSSY, localization=LocalizationConfig(fix_test="none"))
    unchecked = run_mission(paper_rule, get_planner("sedmag"), seed=5002)
    assert _far_off(unchecked) > 50
    assert unchecked.metrics()["fixes_rejected"] == 0


def test_rejected_fixes_are_counted_and_leave_the_sensor_unlocalized(monkeypatch):
    """Every fix rejected: nobody localizes, and the metrics count each rejection (a
    sensor is tried again at each beacon it hears)."""
    monkeypatch.setattr("sedmag.world.truth.MAX_SIGMA_FRACTION", 0.0)
    result = run_mission(Scenario(sensors=30), get_planner("zcurve"), seed=0)
    assert not result.localized.any()
    assert result.metrics()["fixes_rejected"] >= int((result.beacons_received >= 3).sum())


def test_a_fix_on_an_arc_around_one_close_waypoint_is_not_counted():
    """SSEDMAG-reduced, 240 sensors, half of them dead, seed 5005: one sensor heard one
    waypoint 5 m away three times and two others 15 and 24 m away, and its fix lay 10 m
    from the truth along the circle around the close waypoint, with a predicted error
    of 2 m. The search on that circle (mirror_fit's ring) finds the other, as good fit:
    no counted sensor is more than half the range off."""
    result = run_mission(Scenario(sensors=240, dead_sensors=0.5), get_planner("ssedmag-reduced"),
                         seed=5005)
    assert _far_off(result) == 0



def test_the_paper_rule_is_a_scenario_option_and_shows_in_the_metrics(tmp_path):
    """``--fix-test none`` (LocalizationConfig.fix_test) counts every fix, as the paper
    does; the metrics say so, and the default's metrics keep their keys."""
    import json

    from sedmag.cli import main

    out = tmp_path / "m.json"
    main(["run", "--sensors", "240", "--beacon-loss", "0.8", "--seed", "5002",
          "--fix-test", "none", "--json", str(out)])
    m = json.loads(out.read_text())
    assert m["scenario"]["fix_test"] == "none" and m["fixes_rejected"] == 0
    default = run_mission(LOSSY, get_planner("sedmag"), seed=5002).metrics()
    assert "fix_test" not in default["scenario"] and default["fixes_rejected"] > 0
    with pytest.raises(Exception, match="fix_test"):
        LocalizationConfig(fix_test="strict")
