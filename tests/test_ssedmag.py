"""SSEDMAG and SSEDMAG-reduced (paper Sec. III-B): small missions, fast."""

from __future__ import annotations

import numpy as np
import pytest

from sedmag import Scenario, build_deployment, get_planner, run_mission
from sedmag.planners.ssedmag import circle_candidates


def test_circle_candidates() -> None:
    a, b = circle_candidates((0.0, 0.0), 5.0, (6.0, 0.0), 5.0)
    assert sorted([tuple(np.round(a, 9)), tuple(np.round(b, 9))]) == [(3.0, -4.0), (3.0, 4.0)]
    a, b = circle_candidates((0.0, 0.0), 1.0, (10.0, 0.0), 1.0)  # circles miss: midpoint
    assert np.allclose(a, b) and np.allclose(a, (5.0, 0.0))


@pytest.mark.parametrize("name", ["ssedmag", "ssedmag-reduced"])
@pytest.mark.parametrize("n", [80, 240])
def test_full_localization_and_less_path_than_sedmag(name: str, n: int) -> None:
    scenario = Scenario(sensors=n)
    for seed in (0, 1):
        base = run_mission(scenario, get_planner("sedmag"), seed=seed)
        result = run_mission(scenario, get_planner(name), seed=seed)
        assert result.localized_ratio == 1.0
        assert result.path_length_m <= base.path_length_m
        # accuracy is banded against the Cramer-Rao bound in test_behaviour.py


def test_reduced_visits_only_fixed_sensors_in_order() -> None:
    result = run_mission(Scenario(sensors=240), get_planner("ssedmag-reduced"), seed=2)
    info = result.planner_info
    assert info["visited_in_order"] == info["fixed_sensors"] < 240
    assert result.localized_ratio == 1.0


def test_same_seed_same_metrics() -> None:
    scenario = Scenario(sensors=80)
    for name in ("ssedmag", "ssedmag-reduced"):
        a = run_mission(scenario, get_planner(name), seed=5).metrics()
        b = run_mission(scenario, get_planner(name), seed=5).metrics()
        for m in (a, b):
            m.pop("wall_time_s")
            m.pop("planning_time_s")
        assert a == b


def test_tiny_deployment_localizes() -> None:
    scenario = Scenario(sensors=15, region=((0.0, 0.0), (30.0, 0.0), (30.0, 30.0), (0.0, 30.0)))
    for seed in range(4):
        d = build_deployment(scenario, np.random.default_rng(seed))
        for name in ("ssedmag", "ssedmag-reduced"):
            r = run_mission(scenario, get_planner(name), seed=seed, deployment=d)
            assert r.localized_ratio == 1.0


@pytest.mark.slow
def test_paper_defaults_twenty_seeds() -> None:
    for n in (80, 160, 240, 320, 400, 480):
        for seed in range(20):
            base = run_mission(Scenario(sensors=n), get_planner("sedmag"), seed=seed)
            smart = run_mission(Scenario(sensors=n), get_planner("ssedmag"), seed=seed)
            reduced = run_mission(Scenario(sensors=n), get_planner("ssedmag-reduced"), seed=seed)
            assert smart.localized_ratio == 1.0 and reduced.localized_ratio == 1.0
            assert smart.path_length_m <= base.path_length_m


def test_a_two_beacon_fix_that_proved_wrong_is_not_tried_again() -> None:
    """Found by the balancing benchmark (clustered field, seed 1042): a sensor heard two
    beacons 2 m apart whose circles missed each other (noise), so the fix lay on their
    line, 18 m from the sensor. The drone flew there, beaconed, believed the fix, and
    the sweep repeated that 20 times: every beacon from that line, so the sensor never
    localized (479 of 480). A fix heard from farther than the sensor range is now
    dropped and its pair of waypoints never used again for that sensor."""
    r = run_mission(Scenario(sensors=480, drones=6, layout="clustered"),
                    get_planner("ssedmag-reduced"), seed=1042)
    assert r.localized_ratio == 1.0
    # the bug's drone made 20 sweep visits to that one sensor; now 4-7 per drone
    assert max(d.get("final_sweep_visits", 0) for d in r.planner_info["drones"]) < 15


@pytest.mark.parametrize(("seed", "margin"), [(4, 2.0), (3, 0.0), (7, 0.0), (1, 20.0)])
def test_sweeps_grid_plausibility_test_answers_as_the_full_scan(monkeypatch, seed,
                                                                margin) -> None:
    """During the final sweep SSEDMAG-reduced tests removed sensors against a grid of
    the beliefs (issue 13: the full scan over every known sensor was quadratic in N):
    every answer equals the full scan's on the same state, and both answers occur."""
    from sedmag.planners.ssedmag.run import SsedmagDrone

    fast = SsedmagDrone._plausible_near
    seen = []

    def both(self, target, point, r, m):
        got = fast(self, target, point, r, m)
        grid, self._belief_grid = self._belief_grid, None
        want = self._plausible(target, point, m)
        self._belief_grid = grid
        seen.append(got)
        assert got == want, (target, m)
        return got

    monkeypatch.setattr(SsedmagDrone, "_plausible_near", both)
    run_mission(Scenario(sensors=240),
                get_planner("ssedmag-reduced", removed_margin_m=margin), seed=seed)
    assert len(seen) > 50 and True in seen
    assert margin > 10 or False in seen  # margin 20: r - m < 0, only neighbours can fail


def test_a_failed_fix_is_followed_by_a_search_from_where_the_target_answered() -> None:
    """Found by docs/fidelity.md's run (k = 4, 400 sensors, seed 1017): dropping a wrong
    fix without searching the target left it unreached, so the next targets had no
    parent and 230 removed sensors were still unlocalized before the sweep (1,182 J,
    285 sweep visits). The drone now searches the target with WSA from the fix, where
    it answered."""
    from sedmag import LocalizationConfig

    r = run_mission(Scenario(sensors=400, localization=LocalizationConfig(min_beacons=4)),
                    get_planner("ssedmag-reduced"), seed=1017)
    assert r.localized_ratio == 1.0
    assert r.planner_info["removed_unlocalized_before_sweep"] < 30
    assert r.energy_j < 400


_DEFERRED_CASES = [
    ("ssedmag", {}, {}, 0),
    ("ssedmag", {}, {"drones": 3}, 1),
    ("ssedmag", {"beacon_ranges": "ramp"}, {}, 2),
    ("ssedmag-reduced", {}, {}, 3),
    ("ssedmag-reduced", {}, {"drones": 4, "layout": "clustered"}, 4),
    ("ssedmag-reduced", {"serve_removed": True}, {}, 5),
    ("ssedmag-reduced", {"removed_dop_m": None}, {"beacon_loss": 0.1}, 6),
    ("ssedmag-reduced", {}, {"min_beacons": 4}, 7),
]


@pytest.mark.parametrize(("name", "options", "setup", "seed"), _DEFERRED_CASES)
def test_deferred_estimate_fetches_fly_the_same_mission(monkeypatch, name, options, setup,
                                                       seed) -> None:
    """While the order is flown the drone fetches only the estimates it reads (anchors
    and the target; issue 13). Fetching every stale estimate at every fetch, as before,
    must give the same mission: the same trace, metrics and planner facts."""
    from sedmag import LocalizationConfig
    from sedmag.planners.ssedmag.run import SsedmagDrone

    setup = dict(setup)  # the parameter list is shared by reruns
    k = setup.pop("min_beacons", 3)
    scenario = Scenario(sensors=240, localization=LocalizationConfig(min_beacons=k), **setup)
    calls = {"deferred": 0, "smaller": 0}
    scope = SsedmagDrone._refresh_scope

    def counted(self, serving):
        got = scope(self, serving)
        calls["deferred"] += self.deferring
        calls["smaller"] += got.size < np.count_nonzero(self.stale)
        return got

    monkeypatch.setattr(SsedmagDrone, "_refresh_scope", counted)
    fast = run_mission(scenario, get_planner(name, **options), seed=seed)
    monkeypatch.setattr(SsedmagDrone, "_refresh_scope",
                        lambda self, serving: np.flatnonzero(self.stale))
    full = run_mission(scenario, get_planner(name, **options), seed=seed)
    assert calls["deferred"] > 100 and calls["smaller"] > 20  # the deferral did happen
    assert fast.trace_csv() == full.trace_csv()
    a, b = fast.metrics(), full.metrics()
    for m in (a, b):
        m.pop("wall_time_s")
        m.pop("planning_time_s")
    assert a == b


def test_with_several_drones_removed_sensors_are_not_deferred(monkeypatch) -> None:
    """Another drone's beacons change a sensor's estimate without making it stale for
    this drone, and _reached reads a removed neighbour's estimate as last fetched: with
    several drones those stay eager, so their estimates are fetched when the eager rule
    fetched them. (Single-drone reduced missions defer them: their beacons all come from
    the one drone.)"""
    from sedmag.planners.ssedmag.run import SsedmagDrone

    scope = SsedmagDrone._refresh_scope
    seen = {"checked": 0, "single": 0}

    def checked(self, serving):
        got = scope(self, serving)
        if self.deferring:
            left = [i for i in self._stale_deferred if self.stale[i] and not self.kept[i]]
            if self.drone.brief.drone_count > 1:
                assert not left
                seen["checked"] += 1
            elif left:
                seen["single"] += 1
        return got

    monkeypatch.setattr(SsedmagDrone, "_refresh_scope", checked)
    for drones in (4, 1):
        run_mission(Scenario(sensors=240, drones=drones), get_planner("ssedmag-reduced"),
                    seed=2)
    assert seen["checked"] > 100 and seen["single"] > 10
