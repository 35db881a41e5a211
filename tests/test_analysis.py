"""Expected path model (paper eqs. 4-11) and the corrected estimator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sedmag.planning.analysis import expected_path_per_target, gray_area, paper_expected_path

R = 8 * 10 ** (6.5 / 33)


def test_paper_eq9_is_not_a_count() -> None:
    model = paper_expected_path(0.048, R, 480, 100)
    assert model.n1 > 1e6  # eq. 9 as written: ~1.4e7 "sensors" in a 10^4 m^2 region
    assert model.y == 1.0 and model.z == 1.0  # clipped
    assert model.probabilities.sum() == pytest.approx(1.0)


def test_paper_model_limits() -> None:
    d0 = 5.0
    first = paper_expected_path(0.048, R, 480, 0, d0_m=d0)  # nothing heard: plain WSA
    assert first.expected_m == pytest.approx(d0 * (1 + 8 / math.pi))
    late = paper_expected_path(0.048, R, 480, 479, d0_m=d0)  # >= 3 beacons almost surely
    assert late.expected_m == pytest.approx(d0, rel=1e-6)


def test_gray_area() -> None:
    assert gray_area(0.0, R) == pytest.approx(0.0, abs=1e-9)
    assert gray_area(2 * R, R) == pytest.approx(math.pi * R * R)
    g = np.linspace(0, 2 * R, 20)
    assert np.all(np.diff(gray_area(g, R)) > 0)


def test_corrected_estimator_decreases_with_density() -> None:
    values = [expected_path_per_target(n / 1e4, R, n, area_m2=1e4) for n in (80, 240, 480)]
    assert values[0] > values[1] > values[2] > 0
    with pytest.raises(ValueError):
        expected_path_per_target(0.0, R, 10)
