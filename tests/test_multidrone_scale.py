"""Multi-drone correctness at scale (issue 25, item 4): every SEDMAG variant localizes
every sensor of a connected field, whatever the number of drones. Slow: large fields."""

import math

import pytest

from sedmag import Scenario, get_planner, run_mission

VARIANTS = ("sedmag", "ssedmag", "ssedmag-reduced", "ssedmag-reduced-balanced")


@pytest.mark.slow
def test_ten_drones_on_9998_sensors_localize_every_sensor():
    """The reviewed case: 98.9 % localized and RMSE 0.74 m before. A drone whose cell's
    sensors had localized from other drones' beacons knew no position to start its
    final searches from, and gave up 110 sensors (visits.SensorVisits._learn_neighbours)."""
    scenario = Scenario(sensors=9998, drones=10, layout="grown",
                        region=((0, 0), (456.4, 0), (456.4, 456.4), (0, 456.4)))
    result = run_mission(scenario, get_planner("sedmag"), seed=5000)
    assert result.localized_ratio == 1.0
    assert result.rmse_m < 0.3


@pytest.mark.slow
@pytest.mark.parametrize("sensors", [480, 2000])
@pytest.mark.parametrize("drones", [2, 6, 10, 20])
@pytest.mark.parametrize("planner", VARIANTS)
def test_every_sedmag_variant_localizes_every_sensor_with_many_drones(planner, drones,
                                                                      sensors):
    side = math.sqrt(sensors / 0.048)  # the paper's highest density
    scenario = Scenario(sensors=sensors, drones=drones,
                        region=((0, 0), (side, 0), (side, side), (0, side)))
    result = run_mission(scenario, get_planner(planner), seed=5000)
    assert result.localized_ratio == 1.0
