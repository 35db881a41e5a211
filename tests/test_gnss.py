"""The drone's own position error (``--gnss-sigma``): a beacon leaves from the true
position, the reported one plus a GNSS draw; everything a sensor or planner is told
carries the reported position (issue 21, item 5)."""

import copy
import json
import math

import numpy as np
import pytest

from sedmag import Scenario, get_planner, run_mission
from sedmag.checks import check_planner
from sedmag.cli import main
from sedmag.core.config import DroneConfig, RadioConfig
from sedmag.core.errors import ConfigError
from sedmag.field.build import build_deployment
from sedmag.world.truth import World


def _world(gnss_sigma_m, rng):
    scenario = Scenario(sensors=80, region=((0.0, 0.0), (40.0, 0.0), (40.0, 40.0),
                                            (0.0, 40.0)),
                        radio=RadioConfig(sigma_db=0.0),
                        drone=DroneConfig(gnss_sigma_m=gnss_sigma_m))
    field = build_deployment(scenario, np.random.default_rng(0))
    return World(field, scenario, rng), field, scenario


def test_a_beacon_leaves_from_the_true_position_and_carries_the_reported_one():
    """Noise-free radio: each hearer's distance is its true distance from the reported
    point plus the GNSS draw (the next two normals of the radio's generator), and not
    from the reported point itself."""
    sigma = 2.0
    rng = np.random.default_rng(7)
    world, field, scenario = _world(sigma, rng)
    reported = (20.0, 20.0)
    offset = copy.deepcopy(rng).normal(0.0, sigma, 2)
    heard = world.beacon(reported, 12.0)
    assert heard.position == reported
    assert heard.sensors.size >= 3
    h = scenario.drone.altitude_m
    truth = field.positions[heard.sensors]
    sent_from = np.asarray(reported) + offset

    def ground(slant_from):
        slant = np.sqrt(((truth - slant_from) ** 2).sum(axis=1) + h * h)
        return np.sqrt(np.maximum(slant ** 2 - h * h, 0.0))

    assert heard.ground_distances_m == pytest.approx(ground(sent_from), abs=1e-9)
    assert np.abs(heard.ground_distances_m - ground(np.asarray(reported))).max() > 0.1


def test_no_gnss_error_draws_nothing_and_changes_nothing():
    a, _, _ = _world(0.0, np.random.default_rng(3))
    b, _, _ = _world(0.0, np.random.default_rng(3))
    ha, hb = a.beacon((20.0, 20.0), 12.0), b.beacon((20.0, 20.0), 12.0)
    assert (ha.sensors == hb.sensors).all()
    assert (ha.ground_distances_m == hb.ground_distances_m).all()


@pytest.mark.parametrize("planner", ["sedmag", "ssedmag-reduced", "zcurve"])
def test_the_error_grows_with_the_drones_position_error(planner):
    """Paired on 4 fields: every mission's RMSE is higher at 3 m than without an error,
    and the mean rise is at least 0.5 m (each sensor's fix inherits the beacons' error)."""
    rises = []
    for seed in range(1000, 1004):
        rmse = []
        for sigma in (0.0, 3.0):
            sc = Scenario(sensors=120, drone=DroneConfig(gnss_sigma_m=sigma))
            rmse.append(run_mission(sc, get_planner(planner), seed=seed).rmse_m)
        rises.append(rmse[1] - rmse[0])
    assert min(rises) > 0 and np.mean(rises) > 0.5, rises


def test_planners_still_pass_the_information_check_with_a_gnss_error():
    check_planner(get_planner("ssedmag"), scenario=Scenario(sensors=60, region=(
        (0.0, 0.0), (60.0, 0.0), (60.0, 60.0), (0.0, 60.0)),
        drone=DroneConfig(gnss_sigma_m=2.0)), seeds=(1,))


def test_the_cli_takes_and_reports_it(tmp_path, capsys):
    out = tmp_path / "m.json"
    main(["run", "--sensors", "40", "--region-size", "50", "--quiet", "--gnss-sigma", "1.5",
          "--json", str(out)])
    m = json.loads(out.read_text())
    assert m["scenario"]["gnss_sigma_m"] == 1.5 and math.isfinite(m["rmse_m"])
    with pytest.raises(SystemExit) as exc:
        main(["run", "--gnss-sigma", "-1"])
    assert exc.value.code == 1
    assert "gnss_sigma_m" in capsys.readouterr().err
    with pytest.raises(ConfigError):
        DroneConfig(gnss_sigma_m=float("nan"))
