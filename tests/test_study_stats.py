"""Intervals and paired comparisons of the study report (sedmag.study.stats)."""

import math

import pytest

from sedmag.study.stats import mean_interval, paired_comparison, proportion_interval, t_factor


def test_three_seeds_use_student_t_with_two_degrees_of_freedom():
    assert t_factor(3) == pytest.approx(4.303, abs=5e-4)
    iv = mean_interval([1.0, 2.0, 3.0])  # s = 1
    assert iv.estimate == 2.0 and iv.n == 3
    assert iv.half_width == pytest.approx(4.303 / math.sqrt(3), abs=1e-3)
    assert iv.half_width > 2.19 * 1.96 / math.sqrt(3)  # the old 1.96 was 2.2x too narrow


def test_many_seeds_approach_the_normal_quantile():
    assert t_factor(1000) == pytest.approx(1.962, abs=1e-3)


def test_missing_values_are_left_out_and_one_value_has_no_interval():
    iv = mean_interval([None, 2.0, math.nan])
    assert iv.estimate == 2.0 and iv.n == 1 and math.isnan(iv.low)
    assert mean_interval([]).n == 0


def test_zero_failures_of_240_have_an_upper_bound_near_one_and_a_half_percent():
    iv = proportion_interval(0, 240)
    assert iv.estimate == 0.0 and iv.low == 0.0
    assert 0.0150 < iv.high < 0.0155  # Clopper-Pearson: 1 - 0.025 ** (1 / 240) = 1.52 %
    assert iv.high == pytest.approx(1 - 0.025 ** (1 / 240), rel=1e-6)


def test_proportion_interval_contains_the_ratio():
    iv = proportion_interval(6, 240)
    assert iv.low < 6 / 240 < iv.high and iv.method == "clopper-pearson"


def test_paired_comparison_pairs_by_seed_and_counts_wins():
    a = {0: 1.0, 1: 2.0, 2: 3.0, 3: 5.0, 9: 100.0}  # seed 9 has no partner: left out
    b = {0: 2.0, 1: 2.0, 2: 4.0, 3: 7.0, 4: 0.0}
    c = paired_comparison(a, b)
    assert (c.a_lower, c.a_higher, c.ties) == (3, 0, 1)
    assert c.difference.n == 4
    assert c.difference.estimate == pytest.approx(-1.0)
    assert c.mean_a == pytest.approx(2.75) and c.mean_b == pytest.approx(3.75)
    assert c.relative == pytest.approx(2.75 / 3.75 - 1)
    half = t_factor(4) * 0.816496580927726 / 2  # sd of (-1, 0, -1, -2) = 0.8165
    assert c.difference.half_width == pytest.approx(half)
