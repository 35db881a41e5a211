"""Tests written for mutants that survived the sampled mutation run (docs/mutation.md).

Each names the mutant it kills; verified after ``make mutate`` with
``MUTANT_UNDER_TEST=<name> PYTHONPATH=mutants/src .venv/bin/python -m pytest
tests/test_mutation_gaps.py`` (red) and ``MUTANT_UNDER_TEST=none`` (green)."""

from __future__ import annotations

import time

import numpy as np
import pytest
from tests.conftest import SMALL_REGION, ActionSpy

from sedmag import Scenario, get_planner, run_mission
from sedmag.core.config import RadioConfig
from sedmag.core.errors import PlannerError
from sedmag.field.build import build_deployment
from sedmag.physics.radio import hears


def test_a_receiver_exactly_at_the_range_hears_under_measured_reception():
    """Spec: heard iff measured RSS >= sensitivity, i.e. measured distance <= range
    (kills ``radio.x_hears__mutmut_7``, ``<=`` -> ``<``)."""
    measured = np.array([12.0, np.nextafter(12.0, 13.0)])
    assert hears(measured, measured, 12.0, RadioConfig()).tolist() == [True, False]


def test_the_action_limit_counts_every_action_and_allows_exactly_max_actions(
        small_scenario):
    """A mission of n actions passes with max_actions=n and fails with n - 1
    (kills ``simulator.x_run_mission__mutmut_91``, ``actions += 2``, and ``_92``,
    ``>`` -> ``>=``)."""
    spy = ActionSpy(get_planner("scan"))
    run_mission(small_scenario, spy, seed=0)
    n = len(spy.actions)
    assert n > 1
    run_mission(small_scenario, get_planner("scan"), seed=0, max_actions=n)
    with pytest.raises(PlannerError, match="did not finish"):
        run_mission(small_scenario, get_planner("scan"), seed=0, max_actions=n - 1)


def test_planning_time_is_a_nonnegative_part_of_the_wall_time(small_scenario):
    """(kills ``simulator.x__result__mutmut_60``, ``wall_time_s=None``)."""
    r = run_mission(small_scenario, get_planner("sedmag"), seed=1)
    assert isinstance(r.wall_time_s, float) and isinstance(r.planning_time_s, float)
    assert 0.0 < r.planning_time_s <= r.wall_time_s


def test_a_density_gives_round_density_times_area_sensors():
    """60 m x 60 m at 0.01 sensors/m^2 is 36 sensors (kills
    ``simulator.x_build_deployment__mutmut_21``, the count replaced by ``None``)."""
    scenario = Scenario(density_per_m2=0.01, region=SMALL_REGION)
    deployment = build_deployment(scenario, np.random.default_rng(0))
    assert len(deployment.positions) == 36


class _FinishesSlowly:
    """A planner that yields no action and spends 20 ms in the step that finishes it."""

    name = "finishes-slowly"

    def plan(self, brief, rng):
        time.sleep(0.02)
        return {}
        yield  # makes plan a generator


def test_the_finishing_step_counts_as_planning_time(small_scenario):
    """(kills ``simulator.x_run_mission__mutmut_80``: ``planning_s -=`` in the
    StopIteration branch)."""
    r = run_mission(small_scenario, _FinishesSlowly(), seed=0)
    assert r.planning_time_s >= 0.02


def test_the_sweep_triangle_is_equilateral_and_beacons_for_its_target():
    """The triangle about a belief has vertices 120 degrees apart on the sweep radius,
    and beacons at each with the range covering its diameter, for the target (kills
    ``visits.xǁSensorVisitsǁ_triangle__mutmut_20``, 90-degree spacing, ``_35``, the
    range replaced by the target id, and ``_36``, the target dropped)."""
    from scipy.sparse import csr_matrix
    from tests.test_visits import BRIEF, _answer

    from sedmag.planners.sedmag import SedmagPlanner
    from sedmag.planners.visits import SensorVisits
    from sedmag.protocol import Beacon, MoveTo, NeighbourTables

    visits = SensorVisits(SedmagPlanner(), BRIEF, np.random.default_rng(0))
    visits.tables = NeighbourTables(np.array([10, 11]),
                                    csr_matrix(np.array([[0.0, 8.0], [8.0, 0.0]])))
    visits.belief = np.array([[50.0, 50.0], [5.0, 5.0]])
    visits.mine = np.arange(2)
    localized = np.array([False, True])
    gen = visits._triangle(0)
    actions = [next(gen)]
    while True:
        try:
            actions.append(gen.send(_answer(actions[-1], localized)))
        except StopIteration:
            break
    r = visits.options.sweep_radius_m
    moves = np.array([(a.x, a.y) for a in actions if isinstance(a, MoveTo)])
    beacons = [a for a in actions if isinstance(a, Beacon)]
    assert moves.shape == (3, 2) and len(beacons) == 3
    sides = np.linalg.norm(moves - np.roll(moves, 1, axis=0), axis=1)
    assert sides == pytest.approx([r * np.sqrt(3.0)] * 3, rel=1e-9)
    expected = min(visits.drone.range_covering(2.0 * r), BRIEF.max_range_m)
    assert [b.range_m for b in beacons] == pytest.approx([expected] * 3, rel=1e-12)
    assert [b.target for b in beacons] == [0, 0, 0]


def test_a_target_under_the_drone_that_stays_unlocalized_is_believed_at_the_launch():
    """d0 below min_radius_m: no probe, and the belief is the launch point (kills
    ``wsa.x_wsa_search__mutmut_6``, the launch replaced by ``None``)."""
    from tests.test_visits import BRIEF

    from sedmag.planners.base import DroneControl
    from sedmag.planners.wsa import wsa_search
    from sedmag.protocol import Estimates

    gen = wsa_search(DroneControl(BRIEF), 0, (3.0, 4.0), 0.1, np.random.default_rng(0))
    action = next(gen)
    with pytest.raises(StopIteration) as stop:
        gen.send(Estimates(np.array([0]), np.array([False]), np.full((1, 2), np.nan)))
    assert type(action).__name__ == "RequestEstimates"
    assert stop.value.value.found and stop.value.value.position == (3.0, 4.0)


def _visits_with_two_sensors():
    from scipy.sparse import csr_matrix
    from tests.test_visits import BRIEF

    from sedmag.planners.sedmag import SedmagPlanner
    from sedmag.planners.visits import SensorVisits
    from sedmag.protocol import NeighbourTables

    visits = SensorVisits(SedmagPlanner(), BRIEF, np.random.default_rng(0))
    visits.tables = NeighbourTables(np.array([10, 11]),
                                    csr_matrix(np.array([[0.0, 8.0], [8.0, 0.0]])))
    visits.mine = np.arange(2)
    return visits


def test_a_beacon_sent_elsewhere_is_not_reused_as_the_launch():
    """The drone moved 0.5 m since its last beacon: no reuse, whatever reuse_tol_m says
    (kills ``visits.xǁSensorVisitsǁ_reusable_launch__mutmut_14``, 1e-9 m -> 1 m)."""
    from sedmag.protocol import BeaconHeard

    visits = _visits_with_two_sensors()
    visits.drone.last_beacon = BeaconHeard((0.0, 0.0), np.array([0]), np.array([3.0]),
                                           np.zeros(0, np.int64))
    visits.drone.position = (0.5, 0.0)
    assert visits._reusable_launch(0, np.array([0.0, 0.0])) == ((0.5, 0.0), None)
    visits.drone.position = (0.0, 0.0)
    assert visits._reusable_launch(0, np.array([0.0, 0.0])) == ((0.0, 0.0), 3.0)


def test_the_final_sweep_stops_after_a_round_without_progress():
    """Two unlocalized sensors that nobody can reach: one round of two visits, then the
    same state again ends the sweep (kills ``visits.xǁSensorVisitsǁfinal_sweep__mutmut_28``,
    the state never remembered, so all 20 rounds run)."""
    from tests.test_visits import _answer

    visits = _visits_with_two_sensors()
    visits.belief = np.full((2, 2), np.nan)
    localized = np.array([False, False])
    gen = visits.final_sweep()
    action = next(gen)
    with pytest.raises(StopIteration) as stop:
        for _ in range(100):
            action = gen.send(_answer(action, localized))
    assert stop.value.value == 2


def test_chunked_planned_length_equals_the_one_chunk_length(monkeypatch):
    """The Dijkstra sources split into chunks of one give the same planned length
    (kills ``ordering.x__planned_length_csr__mutmut_61``, ``&`` -> ``|`` in the chunk
    selection, which only matters with several chunks)."""
    from scipy.sparse import csr_matrix

    import sedmag.planning.ordering as ordering
    from sedmag.planning.ordering import common

    dense = np.array([[0, 1, 0, 0], [1, 0, 2, 0], [0, 2, 0, 3], [0, 0, 3, 0]], float)
    g = csr_matrix(dense)
    order = np.array([0, 3, 1, 2, 0])
    whole = ordering.planned_length(g, order)
    assert whole == pytest.approx(6 + 5 + 2 + 3)
    monkeypatch.setattr(common, "CHUNK_CELLS", 1)
    assert ordering.planned_length(g, order) == pytest.approx(whole)


def test_the_mst_lower_bound_is_the_minimum_spanning_tree_weight():
    """(kills ``ordering.x__mst_weight__mutmut_11``: vertex 0 not put in the tree first,
    which drops one edge and silently weakens the exact search's bound)."""
    from sedmag.planning.ordering.exact import _mst_weight

    pts = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [3.0, 4.0]])
    sub = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    assert _mst_weight(sub) == pytest.approx(1.0 + 2.0 + 4.0)


def test_reduction_indices_are_int64_even_when_empty():
    """A path has only hinge sensors: nothing removed, nothing restored, and both index
    arrays stay int64 so they can index, with and without the repair (kills
    ``graph.x_graph_reduction__mutmut_35`` and ``_65``, the dtypes dropped, which makes
    empty arrays float64)."""
    from scipy.sparse import csr_matrix

    from sedmag.planning.graph import graph_reduction

    path = csr_matrix(np.array([[0, 1, 0], [1, 0, 1], [0, 1, 0]], float))
    for repair in (True, False):
        red = graph_reduction(path, repair=repair)
        assert red.removal_order.size == 0 and red.restored.size == 0
        assert red.removal_order.dtype == np.int64 and red.restored.dtype == np.int64


def test_the_two_slope_loss_at_exactly_8_m_is_the_free_space_value():
    """The near (free-space) branch includes d = 8 m (kills
    ``radio.x_path_loss_db__mutmut_30``, ``<=`` -> ``<``: the slopes differ by 0.24 dB
    there)."""
    from sedmag.core.pathloss import FREE_SPACE_1M_DB, path_loss_db

    two = RadioConfig(two_slope=True)
    assert float(path_loss_db(8.0, two)) == pytest.approx(FREE_SPACE_1M_DB + 20 * np.log10(8))


def test_wsa_gives_up_at_the_launch_when_both_candidates_are_silent():
    """The probe hears the target, then neither candidate does: the search fails with the
    launch as position, not localized (kills ``wsa.x_wsa_search__mutmut_119``, an
    argument dropped, and ``_121``, ``localized=True``)."""
    from tests.test_visits import BRIEF

    from sedmag.planners.base import DroneControl
    from sedmag.planners.wsa import WsaOutcome, wsa_search
    from sedmag.protocol import Arrived, Beacon, BeaconHeard, MoveTo

    launch, d0 = (30.0, 30.0), 5.0
    drone = DroneControl(BRIEF)
    drone.position = launch
    gen = wsa_search(drone, 0, launch, d0, np.random.default_rng(0))
    moves, action = 0, next(gen)
    with pytest.raises(StopIteration) as stop:
        for _ in range(100):
            if isinstance(action, MoveTo):
                moves += 1
                action = gen.send(Arrived((action.x, action.y)))
            else:
                assert isinstance(action, Beacon)
                heard = moves == 1  # only the probe's beacon reaches the target
                action = gen.send(BeaconHeard(
                    drone.position, np.array([0] if heard else [], np.int64),
                    np.array([6.0] if heard else []), np.zeros(0, np.int64)))
    assert moves == 3  # probe, first candidate, second candidate
    assert stop.value.value == WsaOutcome(False, launch, False)


def test_wsa_gives_up_at_the_launch_when_both_probes_are_silent():
    """Neither probe (nor the far-side retry) hears the target: failure at the launch
    (kills ``wsa.x_wsa_search__mutmut_47``, ``found=None``, ``_49``, ``localized=None``,
    and ``_54``, ``localized=True``)."""
    from tests.test_visits import BRIEF

    from sedmag.planners.base import DroneControl
    from sedmag.planners.wsa import WsaOutcome, wsa_search
    from sedmag.protocol import Arrived, BeaconHeard, MoveTo

    launch = (30.0, 30.0)
    drone = DroneControl(BRIEF)
    drone.position = launch
    gen = wsa_search(drone, 0, launch, 5.0, np.random.default_rng(0))
    moves, action = 0, next(gen)
    silent = BeaconHeard(launch, np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64))
    with pytest.raises(StopIteration) as stop:
        for _ in range(100):
            if isinstance(action, MoveTo):
                moves += 1
                action = gen.send(Arrived((action.x, action.y)))
            else:
                action = gen.send(silent)
    assert moves == 2
    assert stop.value.value == WsaOutcome(False, launch, False)


def test_the_two_slope_inverse_at_the_reference_loss_is_8_m():
    """The inverse's near branch includes the loss at 8 m (kills
    ``radio.x__inverse_path_loss__mutmut_32``, ``<=`` -> ``<``)."""
    from sedmag.core.pathloss import FREE_SPACE_1M_DB, inverse_path_loss

    two = RadioConfig(two_slope=True)
    loss_at_8 = FREE_SPACE_1M_DB + 20 * np.log10(8.0)
    assert float(inverse_path_loss(loss_at_8, two)) == pytest.approx(8.0)


class _ShortBeacon:
    """A planner that beacons once with a 0.5 m range, then finishes."""

    name = "short-beacon"

    def plan(self, brief, rng):
        from sedmag.protocol import Beacon

        yield Beacon(0.5, None)
        return {}


def test_a_beacon_shorter_than_a_metre_is_a_valid_action(small_scenario):
    """Ranges in (0, max] are valid (kills ``simulator.x__execute__mutmut_46``, which
    refuses (0, 1] m)."""
    r = run_mission(small_scenario, _ShortBeacon(), seed=0)
    assert r.beacon_points == 1
