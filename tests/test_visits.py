"""The shared final sweep, driven step by step with scripted observations."""

import numpy as np
from scipy.sparse import csr_matrix

from sedmag.core.config import DroneConfig, LocalizationConfig, RadioConfig
from sedmag.planners.sedmag import SedmagPlanner
from sedmag.planners.visits import SensorVisits
from sedmag.protocol import (
    Arrived,
    Beacon,
    BeaconHeard,
    Estimates,
    MissionBrief,
    MoveTo,
    NeighbourTables,
    RequestEstimates,
)

BRIEF = MissionBrief(drone=0, drone_count=1, start=(0.0, 0.0),
                     region=((0, 0), (60, 0), (60, 60), (0, 60)),
                     sector=((0, 0), (60, 0), (60, 60), (0, 60)), sensor_range_m=12.59,
                     max_range_m=72.0, radio=RadioConfig(), drone_config=DroneConfig(),
                     localization=LocalizationConfig())


def _answer(action, localized):
    if isinstance(action, MoveTo):
        return Arrived((action.x, action.y))
    if isinstance(action, Beacon):
        return BeaconHeard((0.0, 0.0), np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64))
    assert isinstance(action, RequestEstimates)
    idx = np.asarray(action.indices)
    return Estimates(idx, localized[idx], np.full((idx.size, 2), np.nan))


def test_a_failed_triangle_drops_the_belief_and_searches_afresh():
    visits = SensorVisits(SedmagPlanner(), BRIEF, np.random.default_rng(0))
    links = csr_matrix(np.array([[0.0, 8.0], [8.0, 0.0]]))
    visits.tables = NeighbourTables(np.array([10, 11]), links)
    visits.belief = np.array([[50.0, 50.0], [5.0, 5.0]])  # sensor 0's belief is wrong
    visits.mine = np.arange(2)
    localized = np.array([False, True])
    gen = visits.final_sweep()
    actions = [next(gen)]
    for _ in range(40):
        actions.append(gen.send(_answer(actions[-1], localized)))
        if isinstance(actions[-1], MoveTo) and (actions[-1].x, actions[-1].y) == (5.0, 5.0):
            break
    moves = [a for a in actions if isinstance(a, MoveTo)]
    triangle = moves[:3]
    assert all(abs(np.hypot(m.x - 50, m.y - 50) - 2.0) < 1e-9 for m in triangle)
    # after the triangle failed, the next move is to the reached neighbour: a new search
    assert (moves[3].x, moves[3].y) == (5.0, 5.0) and moves[3].target == 0
    assert np.isnan(visits.belief[0, 0])
