"""The smart variants' beacon-range policy, removed sensors and trust (issue 9).

The paper's drone beacons at one base range (the sensor range), probes at ``2 d0``, and
repeats at higher power only when the wanted sensor did not answer; removed sensors are
not targeted. These tests watch every action a planner sends and every observation it
gets back, so a policy that beacons wider without a silent beacon first goes red.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

from sedmag import RadioConfig, Scenario, get_planner, run_mission
from sedmag.physics.radio import ground_to_slant
from sedmag.protocol import Beacon, BeaconHeard, MissionBrief, MoveTo, Observation

SCENARIO = Scenario(sensors=120, region=((0.0, 0.0), (70.0, 0.0), (70.0, 70.0), (0.0, 70.0)))


@dataclass(frozen=True)
class Recording:
    """Wraps a planner and keeps each drone's (action, observation) exchange."""

    inner: Any
    log: list[list[tuple[Any, Observation]]] = field(default_factory=list)

    @property
    def name(self) -> str:
        return str(self.inner.name)

    def rewrite(self, action: Any) -> Any:
        """The action sent on to the simulator (a subclass may change it)."""
        return action

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> Generator[Any, Any, Any]:
        mine: list[tuple[Any, Observation]] = []
        self.log.append(mine)
        gen = self.inner.plan(brief, rng)
        obs = None
        while True:
            try:
                action = self.rewrite(gen.send(obs))
            except StopIteration as stop:
                return stop.value
            obs = yield action
            mine.append((action, obs))


def _wide_beacons_without_silence(log: list[tuple[Any, Observation]], base: float) -> int:
    """Beacons wider than ``base`` (m, slant) that are neither probes nor repeats of a
    beacon, sent from the same point, that the wanted sensor did not hear."""
    bad = 0
    previous: tuple[Beacon, BeaconHeard] | None = None
    for action, obs in log:
        if isinstance(action, MoveTo):
            previous = None
        if not isinstance(action, Beacon):
            continue
        assert isinstance(obs, BeaconHeard)
        wide = action.range_m > base * (1 + 1e-9) and not action.probe
        if wide and action.target is not None:
            repeat = (previous is not None and previous[0].target == action.target
                      and previous[0].range_m < action.range_m
                      and previous[1].distance_of(action.target) is None)
            bad += not repeat
        previous = (action, obs)
    return bad


def _base_range(scenario: Scenario) -> float:
    return float(ground_to_slant(scenario.radio.sensor_range_m, scenario.drone.altitude_m))


@pytest.mark.parametrize("name", ["ssedmag", "ssedmag-reduced"])
def test_beacons_wider_than_the_base_range_follow_a_silence(name: str) -> None:
    for seed in (0, 1):
        rec = Recording(get_planner(name))
        run_mission(SCENARIO, rec, seed=seed)
        beacons = sum(isinstance(a, Beacon) for a, _ in rec.log[0])
        assert beacons > 50
        assert _wide_beacons_without_silence(rec.log[0], _base_range(SCENARIO)) == 0


def test_the_ramp_policy_is_the_old_one_and_the_check_sees_it() -> None:
    rec = Recording(get_planner("ssedmag", beacon_ranges="ramp"))
    run_mission(SCENARIO, rec, seed=0)
    assert _wide_beacons_without_silence(rec.log[0], _base_range(SCENARIO)) >= 5


@pytest.mark.parametrize("name", ["sedmag", "ssedmag", "ssedmag-reduced", "dreams", "zcurve"])
def test_receptions_split_by_range_class_sum_to_the_total(name: str) -> None:
    m = run_mission(SCENARIO, get_planner(name), seed=0).metrics()
    split = m["beacons_per_sensor_by_range"]
    assert set(split) == {"base", "probe", "ramp"}
    assert sum(split.values()) == pytest.approx(m["beacons_per_sensor"], rel=1e-12)
    if name == "zcurve":
        assert split["probe"] == 0  # a static path has no WSA
    else:
        assert split["probe"] > 0  # WSA probes are tagged (DREAMS searches by WSA too)


def test_probe_receptions_are_counted_as_probes() -> None:
    """The counts follow the tag: a run whose probes are untagged moves them to base or
    ramp (guards the simulator's bookkeeping, not the planner)."""
    tagged = run_mission(SCENARIO, get_planner("ssedmag"), seed=0).beacons_per_sensor_by_range

    @dataclass(frozen=True)
    class Untag(Recording):
        def rewrite(self, action: Any) -> Any:
            return Beacon(action.range_m, action.target) if isinstance(action, Beacon) \
                else action

    untagged = run_mission(SCENARIO, Untag(get_planner("ssedmag")), seed=0)
    split = untagged.beacons_per_sensor_by_range
    assert split["probe"] == 0
    assert split["base"] + split["ramp"] == pytest.approx(sum(tagged.values()))


def test_removed_sensors_are_not_targeted_by_default_and_are_served_on_request() -> None:
    served = 0
    for seed in (0, 1, 2):
        plain = run_mission(SCENARIO, get_planner("ssedmag-reduced"), seed=seed)
        info = plain.planner_info
        assert info["removed_served"] == 0
        assert info["removed_sensors"] == SCENARIO.sensors - info["fixed_sensors"]
        assert (info["removed_localized_unvisited"] + info["removed_unlocalized_before_sweep"]
                <= info["removed_sensors"])
        assert info["removed_localized_unvisited"] > 0.8 * info["removed_sensors"]
        assert plain.localized_ratio == 1.0
        serving = run_mission(SCENARIO, get_planner("ssedmag-reduced", serve_removed=True),
                              seed=seed)
        served += serving.planner_info["removed_served"]
        assert serving.localized_ratio == 1.0
    assert served > 0


def test_a_strict_trust_setting_costs_searches_not_endless_sweeps() -> None:
    """trust_range_factor only decides which targets are skipped; a sensor the drone
    reached is never searched again because of trust, so a strict setting stays finite
    and near SEDMAG's cost (it was eight times SEDMAG's energy)."""
    scenario = Scenario(sensors=80)
    for seed in (0, 1):
        sedmag = run_mission(scenario, get_planner("sedmag"), seed=seed)
        strict = run_mission(scenario, get_planner("ssedmag", trust_range_factor=0.25),
                             seed=seed)
        loose = run_mission(scenario, get_planner("ssedmag"), seed=seed)
        assert strict.localized_ratio == 1.0
        assert strict.planner_info["targets_indirect"] < loose.planner_info["targets_indirect"]
        assert strict.energy_j < 1.5 * sedmag.energy_j
        assert strict.planner_info["final_sweep_visits"] <= 10


def test_removed_sensors_whose_estimate_contradicts_their_table_are_swept() -> None:
    """Not targeted is not ignored: a removed sensor whose estimate lies where its
    neighbour table says it cannot be is swept (removed_margin_m), which lowers the
    error; without the check the sweep leaves them."""
    scenario = Scenario(sensors=240)
    checked_rmse, unchecked_rmse = [], []
    checked_sweeps, unchecked_sweeps = 0, 0
    for seed in (0, 2, 3, 5):
        checked = run_mission(scenario, get_planner("ssedmag-reduced"), seed=seed)
        unchecked = run_mission(scenario, get_planner("ssedmag-reduced", removed_margin_m=None),
                                seed=seed)
        # the geometry beacons (removed_dop_m) fix some of them first: count over seeds
        checked_sweeps += checked.planner_info["final_sweep_visits"]
        unchecked_sweeps += unchecked.planner_info["final_sweep_visits"]
        checked_rmse.append(checked.rmse_m)
        unchecked_rmse.append(unchecked.rmse_m)
    assert checked_sweeps > unchecked_sweeps
    assert np.mean(checked_rmse) < np.mean(unchecked_rmse)


def test_log_fixes_gives_both_mirror_positions_of_beacons_on_one_line() -> None:
    from sedmag.planners.ssedmag.log import log_fixes

    truth = np.array([4.0, 3.0])
    log = [(x, 0.0, float(np.hypot(*(truth - (x, 0.0))))) for x in (0.0, 5.0, 10.0)]
    fixes = sorted((tuple(np.round(f, 6)) for f in log_fixes(log, 1.0)), key=lambda p: p[1])
    assert fixes == [(4.0, -3.0), (4.0, 3.0)]
    assert log_fixes(log[:2], 1.0) == []  # two waypoints: no fix
    off_line = [*log, (4.0, 8.0, 5.0)]  # a fourth beacon off the line: one fix
    assert [tuple(np.round(f, 6)) for f in log_fixes(off_line, 1.0)] == [(4.0, 3.0)]
    # distances no point fits (two far, one near the same spot): no fix to fly to
    assert log_fixes([(0.0, 0.0, 1.0), (0.1, 0.0, 50.0), (0.0, 0.1, 1.0)], 1.0) == []


def test_the_mirror_fixes_do_not_send_the_drone_away():
    """Seed 14, 240 sensors: unchecked least-squares fixes once sent SSEDMAG's drone on
    a 129.6 km path (SEDMAG flies 3.5 km on this field)."""
    result = run_mission(Scenario(sensors=240), get_planner("ssedmag"), seed=14)
    assert result.localized_ratio == 1.0
    assert result.path_length_m < 3000.0


def test_a_sensor_that_heard_only_beacons_on_one_line_is_reached_at_its_mirror_fixes():
    """Seed 98 of the fig5-8 study (six drones, 320 sensors): a corner leaf heard 15
    beacons from points on one side, all nearly on a line, and stayed unlocalized
    through every sweep round; beaconing at the two mirror fixes of its logged
    distances localizes it."""
    scenario = Scenario(density_per_m2=0.032, drones=6,
                        region=((0, 0), (100, 0), (100, 100), (0, 100)))
    result = run_mission(scenario, get_planner("ssedmag"), seed=98)
    assert result.localized_ratio == 1.0


def test_aimed_probes_reach_fewer_sensors() -> None:
    """aim_probe: the probe covers only the plausible arc of the circle where the target
    can be (the test of Fig. 2), so probes reach fewer sensors than WSA's ``2 d0`` at a
    random bearing, and the mission still localizes everyone."""
    aimed, plain = 0.0, 0.0
    for seed in (0, 1, 2):
        a = run_mission(SCENARIO, get_planner("ssedmag-reduced"), seed=seed)
        aimed += a.beacons_per_sensor_by_range["probe"]
        assert a.localized_ratio == 1.0
        plain += run_mission(SCENARIO, get_planner("ssedmag-reduced", aim_probe=False),
                             seed=seed).beacons_per_sensor_by_range["probe"]
    assert aimed < 0.8 * plain


def test_aimed_launches_save_repeats() -> None:
    """aim_launch: a launch beacon sent towards the plausible part of the ring about the
    parent is heard without a repeat more often, so fewer receptions come from repeats
    at higher power (the ``ramp`` class)."""
    aimed, plain, used = 0.0, 0.0, 0
    for seed in (0, 1, 2, 3):
        a = run_mission(SCENARIO, get_planner("ssedmag-reduced"), seed=seed)
        p = run_mission(SCENARIO, get_planner("ssedmag-reduced", aim_launch=False), seed=seed)
        aimed += a.beacons_per_sensor_by_range["ramp"]
        plain += p.beacons_per_sensor_by_range["ramp"]
        used += a.planner_info["targets_aimed_launch"]
        assert p.planner_info["targets_aimed_launch"] == 0
        assert a.localized_ratio == 1.0
    assert used > 0
    assert aimed < plain


def test_removed_sensors_with_poor_geometry_get_one_beacon_and_a_better_fix() -> None:
    """removed_dop_m: a removed sensor whose held beacons fix its estimate poorly gets one
    base-range beacon beside it; that lowers the error of the reduced variant (issue 9:
    under 0.3 m at sigma 0.5 dB), and without the rule no such beacon is sent."""
    scenario = Scenario(sensors=240, radio=RadioConfig(sigma_db=0.5))
    base = _base_range(scenario)
    with_rule, without = [], []
    for seed in (0, 1, 2, 3):
        rec = Recording(get_planner("ssedmag-reduced"))  # its beacons stay at base range
        ruled = run_mission(scenario, rec, seed=seed)
        info = ruled.planner_info
        assert info["targets_geometry_beacons"] > 0
        assert _wide_beacons_without_silence(rec.log[0], base) == 0
        plain = run_mission(scenario, get_planner("ssedmag-reduced", removed_dop_m=None),
                            seed=seed)
        assert plain.planner_info["targets_geometry_beacons"] == 0
        with_rule.append(ruled.rmse_m)
        without.append(plain.rmse_m)
    assert np.mean(with_rule) < 0.9 * np.mean(without)
