"""The information boundary: cheats are caught, and the radio itself leaks nothing that
the reported distances do not (issue 8, items 1-2)."""

import math

import numpy as np
import pytest

import sedmag.world.truth as simulator
from cheats import STOLEN, CachingPeeker, Honest, Peeker, RangeProber
from sedmag import RadioConfig, Scenario, run_mission
from sedmag.checks import PlannerCheckError, check_planner
from sedmag.physics.radio import measure_distance

SMALL = ((0.0, 0.0), (60.0, 0.0), (60.0, 60.0), (0.0, 60.0))


def test_an_honest_planner_passes():
    check_planner(Honest(), seeds=(0,))


def test_a_planner_that_digs_up_the_world_is_caught_on_replay():
    with pytest.raises(PlannerCheckError, match="replay"):
        check_planner(Peeker(), seeds=(0,))


def test_a_planner_that_caches_the_truth_in_its_module_is_caught():
    """Its cache survives the world in this process; the spawned replay has none."""
    STOLEN.clear()
    try:
        with pytest.raises(PlannerCheckError, match="replay"):
            check_planner(CachingPeeker(), seeds=(0,))
        assert "truth" in STOLEN  # the cheat did run here, with the loot cached
    finally:
        STOLEN.clear()


def test_a_planner_defined_in_a_function_is_checked_by_value():
    """cloudpickle carries a local class whole to the replay process."""
    class Local(Honest):
        pass

    check_planner(Local(), seeds=(0,))


def test_a_planner_that_cannot_be_serialized_is_refused_with_a_reason():
    import threading

    class Locked(Honest):
        def __init__(self):
            self.lock = threading.Lock()

    with pytest.raises(PlannerCheckError, match="cannot be serialized"):
        check_planner(Locked(), seeds=(0,))


def test_true_link_lengths_in_the_tables_are_caught(monkeypatch):
    monkeypatch.setattr(simulator.World, "_measure_links", lambda self: self.true_links.copy())
    with pytest.raises(PlannerCheckError, match="true link lengths|link lengths equal the true"):
        check_planner(Honest(), seeds=(0,))


def test_noise_free_beacon_distances_are_caught(monkeypatch):
    def clean_beacons(distance_m, radio, rng):
        noisy = measure_distance(distance_m, radio, rng)
        return noisy if np.ndim(distance_m) == 2 else np.asarray(distance_m)  # 2-D: Hello

    monkeypatch.setattr(simulator, "measure_distance", clean_beacons)
    # the bug is planted in the numpy path (the compiled one draws in its kernel); both
    # paths give the same bits (tests/test_truth_kernels.py)
    init = simulator.World.__init__
    monkeypatch.setattr(simulator.World, "__init__",
                        lambda self, *a, **kw: init(self, *a, **{**kw, "compiled": False}))
    with pytest.raises(PlannerCheckError, match="reported distances equal the true"):
        check_planner(Honest(), seeds=(0,))


@pytest.mark.parametrize("leak", ["x", "lengths"])
def test_arrays_derived_from_the_truth_are_caught(monkeypatch, leak):
    original = simulator.World.hello

    def leaky_hello(self):
        tables = original(self)
        value = self._truth[:, 0].copy() if leak == "x" else self.true_links.data.copy()
        object.__setattr__(tables, "ids", value)  # a simulator bug we must detect
        return tables

    monkeypatch.setattr(simulator.World, "hello", leaky_hello)
    with pytest.raises(PlannerCheckError, match="true x coordinates|true link lengths"):
        check_planner(Honest(), seeds=(0,))


def _probe_log_errors(reception: str | None, seeds: range) -> np.ndarray:
    """Log errors of the prober's slant estimates; ``None``: the default radio."""
    radio = RadioConfig() if reception is None else RadioConfig(reception=reception)
    out = []
    for seed in seeds:
        scenario = Scenario(sensors=60, region=SMALL, radio=radio)
        r = run_mission(scenario, RangeProber(), seed=seed)
        target = r.planner_info["target"]
        true = math.hypot(*(r.true_positions[target] - np.array([30.0, 30.0])), 1.0)
        out.append(math.log(r.planner_info["slant_estimate_m"] / true))
    return np.asarray(out)


def test_under_disk_reception_who_hears_reveals_the_true_distance():
    """The leak the measured model closes: 41 beacons give the true slant distance."""
    assert np.abs(_probe_log_errors("disk", range(5))).max() < 1e-9


def test_by_default_probing_learns_no_more_than_the_distances():
    """Default reception is measured: the bisection's error stays at the RSS noise
    level. A single report's log error has sd s = sigma ln(10) / (10 n) (0.121 at the
    defaults); the best any planner can do from the 41 beacons' own reports is
    s / sqrt(41) (0.019). Measured over seeds 0-39: RMS 0.098."""
    radio = RadioConfig()
    s = radio.sigma_db * math.log(10.0) / (10.0 * radio.exponent)
    rms = float(np.sqrt(np.mean(_probe_log_errors(None, range(40)) ** 2)))
    assert rms > s / math.sqrt(41)
    assert rms > 0.5 * s


def test_the_prober_obeys_the_protocol():
    """It is the radio, not the check, that must stop it: it conforms."""
    check_planner(RangeProber(), seeds=(0,))
