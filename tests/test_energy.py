"""Energy models: the paper's eq. 13 (default) and the rotary-wing model of Zeng, Xu and
Zhang (IEEE TWC 2019), checked against that paper's published values."""

import json
import math

import numpy as np
import pytest

from sedmag import DroneConfig, Scenario, get_planner, run_mission
from sedmag.cli import main
from sedmag.core.config import RotaryWing
from sedmag.core.errors import ConfigError
from sedmag.physics.energy import paper_energy_j, rotary_wing_energy_j

ZENG = RotaryWing()


def test_parameters_follow_from_the_papers_table_1():
    """P0, Pi and v0 from the physical parameters of Zeng et al.'s Table I."""
    delta, rho, s, a, omega, r, k, w = 0.012, 1.225, 0.05, 0.503, 300.0, 0.4, 0.1, 20.0
    assert delta / 8 * rho * s * a * omega**3 * r**3 == pytest.approx(ZENG.blade_profile_w,
                                                                     abs=0.005)
    assert (1 + k) * w**1.5 / math.sqrt(2 * rho * a) == pytest.approx(ZENG.induced_w, abs=0.005)
    assert math.sqrt(w / (2 * rho * a)) == pytest.approx(ZENG.induced_velocity_mps, abs=0.005)
    assert ZENG.tip_speed_mps == omega * r


def test_published_power_values():
    """Hover power P0 + Pi = 168.49 W; maximum-endurance speed (least power) about
    10.2 m/s and maximum-range speed (least energy per metre) about 18.3 m/s."""
    assert ZENG.hover_power_w == pytest.approx(168.49, abs=0.005)
    v = np.linspace(0.01, 40, 40_000)
    p = ZENG.power_w(v)
    assert v[np.argmin(p)] == pytest.approx(10.2, abs=0.1)
    assert v[np.argmin(p / v)] == pytest.approx(18.3, abs=0.1)
    assert p.min() == pytest.approx(126.0, abs=0.5)


def test_power_terms():
    # at high speed the parasite term dominates: P grows like V^3
    assert ZENG.power_w(40.0) > ZENG.power_w(30.0) > ZENG.hover_power_w
    # the induced term falls with speed, like Pi v0 / V at V >> v0
    induced = ZENG.power_w(30.0) - ZENG.blade_profile_w * (1 + 3 * 900 / 120**2) \
        - 0.5 * 0.6 * 1.225 * 0.05 * 0.503 * 30**3
    assert induced == pytest.approx(ZENG.induced_w * 4.03 / 30, rel=0.01)


def test_mission_energy_is_legs_plus_hover():
    e = rotary_wing_energy_j([10.0, 0.0, 30.0], 5, speed_mps=2.0, hover_s=1.5, model=ZENG)
    assert e == pytest.approx(40 / 2 * float(ZENG.power_w(2.0)) + 5 * 1.5 * 168.49, rel=1e-4)
    assert paper_energy_j(40.0, 5, move_energy_j_per_m=0.1,
                          beacon_energy_j=0.001) == pytest.approx(4.005)


def test_acceleration_costs_more_and_converges_on_long_legs():
    fast = RotaryWing(accel_mps2=1.0)
    legs = np.array([1.0, 5.0, 100.0])
    plain = ZENG.leg_energy_j(legs, 2.0)
    ramped = fast.leg_energy_j(legs, 2.0)
    assert ramped > plain  # slower start and stop plus kinetic energy
    # one very long leg: the ramps are a vanishing share
    assert fast.leg_energy_j(np.array([1e5]), 2.0) == pytest.approx(
        ZENG.leg_energy_j(np.array([1e5]), 2.0), rel=1e-3)
    # a short leg never reaches cruise: triangular profile, time 2 sqrt(L / a)
    short = fast.leg_energy_j(np.array([1.0]), 2.0)
    t = 2 * math.sqrt(1.0 / 1.0)
    assert 126 * t < short - 0.5 * fast.mass_kg * 1.0 < 168.49 * t


def test_default_energy_is_the_papers_and_both_are_reported(small_scenario):
    result = run_mission(small_scenario, get_planner("sedmag"), seed=2)
    m = result.metrics()
    assert m["energy_model"] == "paper"
    expected = result.path_length_m * 0.1 + result.beacon_points * 0.001
    assert m["energy_j"] == pytest.approx(expected, rel=1e-12)
    assert m["energy_paper_j"] == m["energy_j"]
    hover = result.beacon_points * (20 * 8 / 250_000) * 168.49
    cruise = result.path_length_m / 2.0 * float(ZENG.power_w(2.0))
    assert m["energy_rotary_wing_j"] == pytest.approx(cruise + hover, rel=1e-6)
    assert m["energy_rotary_wing_j"] > 500 * m["energy_paper_j"]


def test_rotary_wing_model_changes_energy_j_only(small_scenario, tmp_path):
    from dataclasses import replace

    base = run_mission(small_scenario, get_planner("ssedmag"), seed=1).metrics()
    rotary = replace(small_scenario, drone=DroneConfig(energy_model="rotary-wing"))
    m = run_mission(rotary, get_planner("ssedmag"), seed=1).metrics()
    assert m["energy_j"] == m["energy_rotary_wing_j"] == base["energy_rotary_wing_j"]
    assert m["energy_paper_j"] == base["energy_j"]
    for key in ("path_length_m", "beacon_points", "latency_s", "rmse_m"):
        assert m[key] == base[key]
    assert [d["energy_j"] for d in m["per_drone"]] == [m["energy_j"]]
    out = tmp_path / "m.json"
    main(["run", "--sensors", "60", "--region-size", "60", "--planner", "ssedmag", "--seed",
          "1", "--energy-model", "rotary-wing", "--beacon-hover", "2", "--quiet", "--json",
          str(out)])
    cli = json.loads(out.read_text())
    assert cli["scenario"]["beacon_hover_s"] == 2.0
    main(["run", "--sensors", "60", "--region-size", "60", "--planner", "ssedmag", "--seed",
          "1", "--beacon-hover", "2", "--acceleration", "1.5", "--quiet", "--json", str(out)])
    ramped = json.loads(out.read_text())
    assert ramped["energy_j"] == cli["energy_paper_j"]  # the default model is unchanged
    assert ramped["energy_rotary_wing_j"] > cli["energy_rotary_wing_j"]
    assert cli["energy_j"] == pytest.approx(
        base["energy_rotary_wing_j"]
        + cli["beacon_points"] * (2.0 - 20 * 8 / 250_000) * 168.49, rel=1e-9)


def test_bad_energy_settings():
    with pytest.raises(ConfigError, match="energy_model='jet'"):
        DroneConfig(energy_model="jet")
    with pytest.raises(ConfigError, match="accel_mps2"):
        RotaryWing(accel_mps2=0.0)
    with pytest.raises(ConfigError, match="tip_speed_mps"):
        RotaryWing(tip_speed_mps=0.0)
    assert Scenario().drone.hover_s == pytest.approx(0.00064)
