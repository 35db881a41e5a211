"""The cover planner (issue 24): it localizes every sensor of connected fields, one drone
or six, under beacon loss and dead sensors; it passes the conformance check; its cover
rule gives every mapped sensor k = 3 points from spread bearings; its repair is what
keeps a weak cover accurate; its map recovers the layout from the Hello tables alone."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

from sedmag import Scenario, get_planner, run_mission
from sedmag.checks import check_planner
from sedmag.planners.cover import CoverPlanner
from sedmag.planners.cover.mapping import (
    apply_similarity,
    relative_map,
    similarity_fit,
)
from sedmag.planners.cover.placement import CoverState, candidate_grid, greedy_multicover

SQUARE_60 = ((0.0, 0.0), (60.0, 0.0), (60.0, 60.0), (0.0, 60.0))
SQUARE_80 = ((0.0, 0.0), (80.0, 0.0), (80.0, 80.0), (0.0, 80.0))


@pytest.mark.parametrize(("scenario", "seed"), [
    (Scenario(sensors=80, region=SQUARE_60), 1000),
    (Scenario(sensors=80, region=SQUARE_60, beacon_loss=0.3), 1001),
    (Scenario(sensors=80, region=SQUARE_60, dead_sensors=0.05), 1002),
    (Scenario(sensors=120, region=SQUARE_80, drones=6), 1003),
    (Scenario(sensors=120, region=SQUARE_80, drones=6, beacon_loss=0.3), 1004),
])
def test_localizes_every_sensor(scenario: Scenario, seed: int) -> None:
    m = run_mission(scenario, get_planner("cover"), seed=seed).metrics()
    assert m["localized_ratio"] == 1.0
    assert m["rmse_m"] < 0.5


def test_passes_the_conformance_check() -> None:
    check_planner("cover")


def test_cover_rule_gives_k_points_from_spread_bearings() -> None:
    rng = np.random.default_rng(5)
    pos = rng.uniform(0, 60, size=(150, 2))
    margins = rng.uniform(0, 3, size=150)
    radius = 12.0
    planner = CoverPlanner()
    cands = candidate_grid(pos, planner.grid_factor * radius, radius)
    chosen = greedy_multicover(pos, margins, cands, radius, k=planner.k, spread=planner.spread)
    pts = cands[chosen]
    reach = np.maximum(radius - margins, radius / 2)
    state = CoverState(pos.shape[0])
    for i, near in enumerate(cKDTree(pts).query_ball_point(pos, reach)):
        near = np.asarray(near, dtype=np.int64)
        assert near.size >= 3, f"sensor {i}: {near.size} points"
        u = pts[near] - pos[i]
        state.add(np.full(near.size, i), u / np.linalg.norm(u, axis=1)[:, None])
    assert (state.lam_min(np.arange(pos.shape[0])) >= planner.spread).all()
    # greedy keeps it small: fewer points than sensors
    assert chosen.size < pos.shape[0] / 2


def test_repair_keeps_a_weak_cover_accurate() -> None:
    weak = dict(k=1, spread=0.0, leg_spacing_m=6.0)
    scenario = Scenario(sensors=80, region=SQUARE_60, beacon_loss=0.3)
    m = run_mission(scenario, get_planner("cover", **weak), seed=0).metrics()
    bare = run_mission(scenario, get_planner("cover", **weak, repair_rounds=0),
                       seed=0).metrics()
    info = m["planner_info"]
    assert info["repair_sensors"] > 0
    # without repair 8 sensors are left to WSA and the RMSE is 0.494 m; with it 1 and
    # 0.306 m (since the precision limit of the sensors' test became r / 7.43)
    assert info["unlocalized_before_wsa"] <= 1 < bare["planner_info"]["unlocalized_before_wsa"]
    assert m["localized_ratio"] == 1.0
    assert m["rmse_m"] < 0.7 * bare["rmse_m"]


def test_map_recovers_the_layout_from_link_lengths() -> None:
    rng = np.random.default_rng(2)
    pos = rng.uniform(0, 50, size=(200, 2))
    tree = cKDTree(pos)
    pairs = np.asarray(sorted(tree.query_pairs(12.0)))
    lengths = np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1)
    lengths *= np.exp(rng.normal(0, 0.05, size=lengths.size))
    g = csr_matrix((np.r_[lengths, lengths], (np.r_[pairs[:, 0], pairs[:, 1]],
                                                np.r_[pairs[:, 1], pairs[:, 0]])),
                   shape=(200, 200))
    rel = relative_map(g)
    fitted = apply_similarity(similarity_fit(rel, pos), rel)
    err = np.linalg.norm(fitted - pos, axis=1)
    assert np.sqrt(np.mean(err**2)) < 1.5
