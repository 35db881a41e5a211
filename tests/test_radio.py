"""Reference values of the paper's radio model (eq. 12, Table 1)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sedmag.core.config import DroneConfig, RadioConfig, Scenario
from sedmag.core.errors import ConfigError
from sedmag.core.pathloss import path_loss_db, power_for_range, range_for_power
from sedmag.physics.radio import (
    distance_from_rss,
    ground_to_slant,
    measure_distance,
    measure_rss_dbm,
    slant_to_ground,
)

RADIO = RadioConfig()


def test_path_loss_reference_values():
    assert path_loss_db(8.0, RADIO) == pytest.approx(58.5)
    assert path_loss_db(80.0, RADIO) == pytest.approx(58.5 + 33.0)


def test_nominal_sensor_range_is_12_59_m():
    # 65 dB of budget, 58.5 dB of it spent at 8 m: 8 * 10**(6.5 / 33) m.
    assert RADIO.sensor_range_m == pytest.approx(8 * 10 ** (6.5 / 33))
    assert RADIO.sensor_range_m == pytest.approx(12.59, abs=0.01)


def test_default_drone_range_is_the_range_at_0_dbm():
    assert Scenario().drone_max_range_m == pytest.approx(8 * 10 ** (31.5 / 33))
    assert Scenario(drone=DroneConfig(max_range_m=30.0)).drone_max_range_m == 30.0


def test_beacon_airtime_is_0_64_ms():
    assert DroneConfig().beacon_airtime_s == pytest.approx(0.00064)


@given(st.floats(0.5, 200.0))
def test_power_and_range_are_inverse(r):
    assert range_for_power(power_for_range(r, RADIO), RADIO) == pytest.approx(r, rel=1e-9)


@given(st.floats(0.1, 100.0), st.floats(-30.0, 0.0))
def test_rss_round_trip_without_noise(d, pt):
    rss = measure_rss_dbm(np.array([d]), pt, RadioConfig(sigma_db=0.0), np.random.default_rng(0))
    assert distance_from_rss(rss, pt, RADIO)[0] == pytest.approx(d, rel=1e-9)


def test_two_slope_form_is_free_space_below_8_m():
    radio = RadioConfig(two_slope=True)
    assert path_loss_db(1.0, radio) == pytest.approx(40.2)
    assert path_loss_db(16.0, radio) == pytest.approx(58.5 + 33 * math.log10(2))
    d = np.array([0.5, 3.0, 7.9, 8.1, 20.0])
    rss = measure_rss_dbm(d, -25.0, RadioConfig(two_slope=True, sigma_db=0.0), None)
    assert distance_from_rss(rss, -25.0, radio) == pytest.approx(d)


def test_shadowing_is_multiplicative_lognormal():
    rng = np.random.default_rng(1)
    d = np.full(200_000, 10.0)
    est = measure_distance(d, RADIO, rng)
    log_ratio = np.log10(est / d)
    # est = d * 10**(-X / 33), X ~ N(0, sqrt(3)): log10 ratio has sd s = sqrt(3) / 33.
    # Tolerances are 5 standard errors of each statistic (s / sqrt(n) for the mean,
    # about 1 / sqrt(2 n) relative for the sd), so any seed passes but a wrong law fails.
    s, n = math.sqrt(3) / 33, d.size
    assert np.mean(log_ratio) == pytest.approx(0.0, abs=5 * s / math.sqrt(n))
    assert np.std(log_ratio) == pytest.approx(s, rel=5 / math.sqrt(2 * n))


def test_same_rng_seed_same_draws():
    a = measure_distance(np.ones(10), RADIO, np.random.default_rng(7))
    b = measure_distance(np.ones(10), RADIO, np.random.default_rng(7))
    assert np.array_equal(a, b)


@given(st.floats(0.0, 50.0), st.floats(0.0, 20.0))
def test_slant_and_ground_are_inverse(g, h):
    assert slant_to_ground(ground_to_slant(g, h), h) == pytest.approx(g, abs=1e-6)


def test_slant_shorter_than_altitude_clamps_to_zero():
    assert slant_to_ground(0.5, 1.0) == 0.0


@pytest.mark.parametrize("kwargs", [{"sigma_db": -1.0}, {"exponent": 0.0},
                                    {"tx_power_dbm": -95.0}])
def test_bad_radio_values_are_rejected(kwargs):
    with pytest.raises(ConfigError):
        RadioConfig(**kwargs)


@pytest.mark.parametrize("extra_db, chance", [(0.0, 0.5), (math.sqrt(3), 0.158655),
                                               (-2 * math.sqrt(3), 0.977250)])
def test_measured_reception_hears_with_the_shadowing_chance(extra_db, chance):
    """A receiver whose path loss exceeds the budget by ``extra_db`` hears with chance
    Phi(-extra_db / sigma); 5 binomial standard errors of tolerance."""
    from sedmag.physics.radio import hears

    rng = np.random.default_rng(3)
    range_m = 12.0
    true = np.full(100_000, float(10 ** ((path_loss_db(range_m, RADIO) + extra_db - 58.5)
                                         / 33) * 8))
    heard = hears(measure_distance(true, RADIO, rng), true, range_m, RADIO)
    assert heard.mean() == pytest.approx(chance, abs=5 * math.sqrt(chance * (1 - chance)
                                                                   / true.size) + 1e-9)


def test_disk_reception_hears_by_true_distance():
    from sedmag.physics.radio import hears

    disk = RadioConfig(reception="disk")
    true = np.array([5.0, 12.0, 12.5])
    measured = np.array([20.0, 1.0, 12.4])
    assert hears(measured, true, 12.0, disk).tolist() == [True, True, False]
    assert hears(measured, true, 12.0, RADIO).tolist() == [False, True, False]


def test_candidate_range_covers_six_sigma_of_shadowing():
    from sedmag.physics.radio import candidate_range

    far = candidate_range(12.0, RADIO)
    assert path_loss_db(far, RADIO) - path_loss_db(12.0, RADIO) == pytest.approx(
        6 * math.sqrt(3))
    assert candidate_range(12.0, RadioConfig(reception="disk")) == 12.0
    assert candidate_range(12.0, RadioConfig(sigma_db=0.0)) == 12.0
    assert candidate_range(12.0, RadioConfig(sigma_db=20.0)) > 1e4  # reaches the whole field
