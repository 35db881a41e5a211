"""Behavioural bands: what each dynamic planner spends and how close it gets to the
Cramer-Rao bound, on 240-sensor paper fields.

The bands come from ``tests/calibration/bands.json``, measured on the *tuning* seeds
100-119 by ``tests/calibration/calibrate.py`` (see its docstring: mean +- 4 sd / sqrt(3)
for spend, a range widened on the log scale for the heavy-tailed, positive accuracy
ratio); the tests check the mean (or
the median, where the band says so) over the held-out seeds 0-2. Two-sided: a planner that
flies 39 % more (WSA's decision rule inverted) fails, and so does one that suddenly
flies much less or beats its bound by luck of a bug. Regenerate the bands only for a
documented change of algorithm.
"""

from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from sedmag import Scenario, get_planner, run_mission

CALIBRATION = json.loads((pathlib.Path(__file__).parent / "calibration" / "bands.json")
                         .read_text())
TEST_SEEDS = (0, 1, 2)


def _values(result) -> dict[str, float]:
    return {"path_per_sensor_m": result.path_length_m / result.sensors,
            "energy_per_sensor_j": result.energy_j / result.sensors,
            "beacons_per_sensor": result.beacons_per_sensor,
            "rmse_over_crlb": result.rmse_m / result.crlb_rmse_m}


@pytest.mark.parametrize("name", sorted(CALIBRATION["bands"]))
def test_spend_and_accuracy_stay_in_their_calibrated_bands(name):
    assert len(TEST_SEEDS) == CALIBRATION["test_missions"]
    assert not set(TEST_SEEDS) & set(range(CALIBRATION["tuning_seeds"][0],
                                           CALIBRATION["tuning_seeds"][1] + 1))
    results = [run_mission(Scenario(sensors=CALIBRATION["sensors"]), get_planner(name), seed=s)
               for s in TEST_SEEDS]
    assert all(r.localized_ratio == 1.0 for r in results)
    for metric, band in CALIBRATION["bands"][name].items():
        statistic = np.median if band["statistic"] == "median" else np.mean
        value = float(statistic([_values(r)[metric] for r in results]))
        assert band["low"] <= value <= band["high"], (
            f"{name} {metric}: {band['statistic']} {value:.4f} over seeds {TEST_SEEDS} is outside "
            f"[{band['low']}, {band['high']}] (tuning mean {band['mean']}, sd {band['sd']})")


@pytest.mark.parametrize("name", sorted(CALIBRATION["bands"]))
def test_every_band_can_fail_on_both_sides(name):
    """Each band's lower end is one a broken planner can cross: positive, above half the
    tuning mean (a band reaching down to 0, as the linear-scale ratio band of SSEDMAG once
    did at -0.044, accepts anything), and the accuracy ratio's lower end close to 1 (a
    CRLB computed 1.3x too large takes the median of seeds 0-2 below it for SEDMAG,
    SSEDMAG-reduced and DREAMS, 1.6x for SSEDMAG: measured by that edit in world/score.py)."""
    for metric, band in CALIBRATION["bands"][name].items():
        # the heavy-tailed ratio's band (its median is tested) may reach 2.5x its mean:
        # with the sensors' consistency test SSEDMAG's band reaches 2.81 (tuning mean 1.28)
        top = 2.5 if band["statistic"] == "median" else 2.0
        mean = band["mean"]
        assert 0.5 * mean < band["low"] < mean < band["high"] < top * mean, (name, metric, band)
    # SSEDMAG's lower end is 0.796 since the sensors' consistency test; a CRLB 1.6x too
    # large still takes its median over seeds 0-2 (1.146) below it, to 0.716
    assert CALIBRATION["bands"][name]["rmse_over_crlb"]["low"] > 0.75
