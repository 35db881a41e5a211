"""The air-to-ground beacon channel (``--channel a2g``; Al-Hourani, Kandeepan and Lardner
2014): reference values of the line-of-sight law, the measured distances' statistics per
link state, and what it does to a mission (issue 21, item 5)."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sedmag import Scenario, get_planner, run_mission
from sedmag.checks import check_planner
from sedmag.cli import main
from sedmag.core.config import DroneConfig, RadioConfig, radio_preset
from sedmag.core.errors import ConfigError
from sedmag.core.pathloss import A2G_ENVIRONMENTS, a2g_los_probability
from sedmag.physics.radio import candidate_range, hears, measure_a2g


def test_los_probability_reference_values():
    """P_LoS = 1 / (1 + a exp(-b (theta - a))), the published (a, b) of Table I."""
    assert A2G_ENVIRONMENTS["suburban"] == (4.88, 0.43, 0.1, 21.0)
    assert A2G_ENVIRONMENTS["highrise-urban"] == (27.23, 0.08, 2.3, 34.0)
    # at theta = a the probability is 1 / (1 + a)
    for env, (a, _, _, _) in A2G_ENVIRONMENTS.items():
        assert a2g_los_probability(a, env) == pytest.approx(1 / (1 + a))
    assert a2g_los_probability(45.0, "suburban") == pytest.approx(
        1 / (1 + 4.88 * math.exp(-0.43 * (45 - 4.88))))
    assert a2g_los_probability(90.0, "suburban") > 0.999
    assert a2g_los_probability(5.0, "dense-urban") < 0.1


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(sorted(A2G_ENVIRONMENTS)), st.floats(0, 89.9), st.floats(0.1, 90))
def test_los_probability_grows_with_elevation(env, low, step):
    high = min(low + step, 90.0)
    p_low, p_high = a2g_los_probability(low, env), a2g_los_probability(high, env)
    assert 0 < p_low <= p_high < 1 + 1e-12


def _radio(**kw):
    return RadioConfig(channel="a2g", **kw)


def test_line_of_sight_links_are_free_space_with_their_shadowing():
    """At 90 degrees a suburban link is in line of sight (P > 0.9999): the sensor's
    estimate is the true distance times 10**(X / 20), X ~ N(0, sigma_db)."""
    radio = _radio(sigma_db=2.0)
    rng = np.random.default_rng(0)
    d = np.full(200_000, 30.0)
    est = measure_a2g(d, np.full(d.shape, 90.0), radio, rng)
    x = 20 * np.log10(est / d)
    assert np.mean(x) == pytest.approx(0.0, abs=0.02)
    assert np.std(x) == pytest.approx(2.0, rel=0.01)


def test_links_without_line_of_sight_read_farther_by_the_excess_loss():
    """At 0.5 degrees in a dense city almost every link is blocked (P_LoS ~ 0.06): the
    estimate's dB error is a mixture: its mean is P_LoS * 0 + (1 - P_LoS) * (eta_NLoS -
    eta_LoS), and the blocked links' spread is nlos_sigma_db."""
    radio = _radio(a2g_environment="dense-urban", sigma_db=1.0, nlos_sigma_db=4.0)
    rng = np.random.default_rng(1)
    d = np.full(400_000, 50.0)
    elevation = np.full(d.shape, 0.5)
    x = 20 * np.log10(measure_a2g(d, elevation, radio, rng) / d)
    p = float(a2g_los_probability(0.5, "dense-urban"))
    _, _, eta_los, eta_nlos = A2G_ENVIRONMENTS["dense-urban"]
    assert np.mean(x) == pytest.approx((1 - p) * (eta_nlos - eta_los), abs=0.05)
    blocked = x[x > 10]
    assert blocked.size / x.size == pytest.approx(1 - p, abs=0.005)
    assert np.std(blocked) == pytest.approx(4.0, rel=0.02)


def test_no_link_beyond_the_candidate_range_is_heard():
    """The simulator draws only within candidate_range: a link just beyond it is heard
    with a chance below 1e-8 in both states."""
    for env, sigma in ((e, s) for e in A2G_ENVIRONMENTS for s in (0.5, 1.7, 4.0)):
        radio = _radio(a2g_environment=env, sigma_db=sigma, nlos_sigma_db=5.3)
        r = 20.0
        far = candidate_range(r, radio) * 1.01
        rng = np.random.default_rng(2)
        d = np.full(200_000, far)
        for elevation in (0.5, 30.0, 90.0):
            est = measure_a2g(d, np.full(d.shape, elevation), radio, rng)
            assert not hears(est, d, r, radio).any()
        assert candidate_range(r, RadioConfig(channel="a2g", reception="disk")) == r


def test_a2g_is_validated():
    with pytest.raises(ConfigError, match="channel"):
        RadioConfig(channel="satellite")
    with pytest.raises(ConfigError, match="a2g_environment"):
        RadioConfig(channel="a2g", a2g_environment="moon")
    with pytest.raises(ConfigError, match="nlos_sigma_db"):
        RadioConfig(channel="a2g", nlos_sigma_db=-1.0)


def _mission(altitude, channel, seed, planner="sedmag"):
    scenario = Scenario(sensors=120, region=((0.0, 0.0), (200.0, 0.0), (200.0, 200.0),
                                             (0.0, 200.0)),
                        radio=radio_preset("cc2420-0dbm", channel=channel),
                        drone=DroneConfig(altitude_m=altitude))
    return run_mission(scenario, get_planner(planner), seed=seed)


def test_low_flight_loses_the_line_of_sight_high_flight_keeps_it():
    """Suburban a2g at 1 m: most links are blocked and read ~11x too far, so fixes are
    poor; at 20 m they are in line of sight and every sensor localizes."""
    low = [_mission(1.0, "a2g", s) for s in (1000, 1001)]
    high = [_mission(20.0, "a2g", s) for s in (1000, 1001)]
    assert all(m.localized_ratio == 1.0 for m in high)
    assert max(m.rmse_m for m in high) < 10.0
    assert min(m.rmse_m for m in low) > 2 * max(m.rmse_m for m in high)
    paper = _mission(1.0, "paper", 1000)
    assert paper.localized_ratio == 1.0 and paper.rmse_m < low[0].rmse_m


def test_the_paper_channel_is_unchanged_by_the_option():
    a = _mission(5.0, "paper", 1002).metrics()
    b = run_mission(Scenario(sensors=120, region=((0.0, 0.0), (200.0, 0.0), (200.0, 200.0),
                                                  (0.0, 200.0)),
                             radio=radio_preset("cc2420-0dbm"),
                             drone=DroneConfig(altitude_m=5.0)),
                    get_planner("sedmag"), seed=1002).metrics()
    for m in (a, b):
        for k in [k for k in m if k.endswith("_time_s")]:
            m.pop(k)
    assert a == b and a["scenario"]["channel"] == "paper"


def test_planners_pass_the_information_check_under_a2g():
    check_planner(get_planner("ssedmag-reduced"), scenario=Scenario(
        sensors=60, region=((0.0, 0.0), (120.0, 0.0), (120.0, 120.0), (0.0, 120.0)),
        radio=radio_preset("cc2420-0dbm", channel="a2g"),
        drone=DroneConfig(altitude_m=20.0)), seeds=(1,))


def test_the_cli_takes_the_channel(tmp_path):
    out = tmp_path / "m.json"
    main(["run", "--sensors", "60", "--region-size", "150", "--radio-preset", "cc2420-0dbm",
          "--altitude", "20", "--channel", "a2g", "--a2g-environment", "urban", "--quiet",
          "--json", str(out)])
    sc = json.loads(out.read_text())["scenario"]
    assert (sc["channel"], sc["a2g_environment"]) == ("a2g", "urban")
