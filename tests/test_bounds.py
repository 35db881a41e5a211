"""Reference values of the Cramer-Rao bound (Patwari et al. 2003) and its metric."""

import math

import numpy as np
import pytest

from sedmag import RadioConfig, Scenario, get_planner, run_mission
from sedmag.physics.bounds import position_crlb

RADIO = RadioConfig()


def test_four_beacons_on_a_cross_give_d_over_sqrt_b():
    # Sensor at the origin, beacons at (+-d, 0), (0, +-d), h = 0: F = (2 b / d^2) I, so
    # trace(F^-1) = d^2 / b.
    d = 5.0
    w = np.array([[[d, 0.0], [-d, 0.0], [0.0, d], [0.0, -d]]])
    bound = position_crlb(np.zeros((1, 2)), w, np.ones((1, 4), bool), 0.0, RADIO)[0]
    b = (10 * 3.3 / (math.sqrt(3) * math.log(10))) ** 2
    assert bound == pytest.approx(d / math.sqrt(b))


def test_no_noise_means_no_bound_and_collinear_beacons_fix_nothing():
    w = np.array([[[1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]])
    mask = np.ones((1, 3), bool)
    assert position_crlb(np.array([[0.0, 0.0]]), w, mask, 0.0, RadioConfig(sigma_db=0.0))[0] == 0
    assert np.isnan(position_crlb(np.array([[0.0, 0.0]]), w, mask, 0.0, RADIO)[0])


def test_padding_is_ignored():
    w = np.array([[[3.0, 0.0], [0.0, 4.0], [-2.0, -2.0], [99.0, 99.0]]])
    full = position_crlb(np.zeros((1, 2)), w[:, :3], np.ones((1, 3), bool), 1.0, RADIO)
    padded = position_crlb(np.zeros((1, 2)), w, np.array([[True, True, True, False]]), 1.0,
                           RADIO)
    assert padded[0] == pytest.approx(full[0])


def test_the_maximum_likelihood_fit_attains_the_bound_on_a_good_geometry():
    """Monte Carlo reference: 4,000 noisy draws of 8 beacons on a 6 m circle about a
    sensor, solved by the package's trilateration (ML on log ranges). Its empirical RMSE
    matches the bound within 5 %, about 4 standard errors of an RMSE from 4,000 draws
    (1 / sqrt(2 * 4000) = 1.1 %); an estimator off by a factor, or a bound with the
    wrong Fisher information, fails."""
    from sedmag.physics.localization import trilaterate
    from sedmag.physics.radio import measure_distance

    angles = np.linspace(0.0, 2 * math.pi, 8, endpoint=False)
    truth = np.array([2.0, -1.0])
    w = truth + 6.0 * np.column_stack([np.cos(angles), np.sin(angles)])
    h, draws = 1.0, 4000
    slant_true = np.sqrt(((w - truth) ** 2).sum(axis=1) + h * h)
    slant = measure_distance(np.tile(slant_true, (draws, 1)), RADIO, np.random.default_rng(4))
    ways = np.tile(w, (draws, 1, 1))
    mask = np.ones((draws, 8), bool)
    est = trilaterate(ways, slant, mask, h)
    rmse = float(np.sqrt(np.mean(((est - truth) ** 2).sum(axis=1))))
    bound = position_crlb(truth[None], w[None], mask[:1], h, RADIO)[0]
    assert rmse == pytest.approx(bound, rel=0.05)


def test_missions_report_the_bound():
    """The mission-level ratio RMSE / CRLB is banded in test_behaviour.py."""
    r = run_mission(Scenario(sensors=80), get_planner("sedmag"), seed=3)
    assert 0 < r.crlb_rmse_m < r.max_error_m
    assert r.metrics()["crlb_rmse_m"] == r.crlb_rmse_m


def test_ragged_bound_equals_the_padded_one():
    from sedmag.physics.bounds import position_crlb_ragged
    from sedmag.physics.localization import pad_ragged, ragged_offsets

    rng = np.random.default_rng(2)
    counts = np.array([3, 1, 6, 2])
    w = rng.uniform(0, 20, (counts.sum(), 2))
    p = rng.uniform(0, 20, (4, 2))
    mask, wp = pad_ragged(counts, w)
    padded = position_crlb(p, wp, mask, 1.0, RADIO)
    ragged = position_crlb_ragged(p, ragged_offsets(counts), w, 1.0, RADIO)
    assert np.allclose(ragged, padded, rtol=1e-12, equal_nan=True)
    assert np.isnan(ragged[1]) and np.isfinite(ragged[[0, 2]]).all()
