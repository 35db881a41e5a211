"""DREAMS baseline: full localization, range limits, options, local MST topology."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, minimum_spanning_tree
from tests.conftest import ActionSpy

from sedmag import DroneConfig, Scenario, get_planner, run_mission
from sedmag.checks import check_planner
from sedmag.core.errors import SedmagError
from sedmag.planners.dreams import local_mst_links


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_dreams_localizes_everyone(small_scenario: Scenario, seed: int) -> None:
    result = run_mission(small_scenario, get_planner("dreams"), seed=seed)
    assert result.localized_ratio == 1.0
    assert result.planner_info["searches"] >= small_scenario.sensors - 5


def test_dreams_localizes_intel_lab(intel_lab: Path) -> None:
    result = run_mission(Scenario(deployment_file=str(intel_lab)), get_planner("dreams"),
                         seed=0)
    assert result.localized_ratio == 1.0


def test_dreams_localizes_clustered_field() -> None:
    scenario = Scenario(sensors=50, layout="clustered",
                        region=((0, 0), (50, 0), (50, 50), (0, 50)))
    result = run_mission(scenario, get_planner("dreams"), seed=4)
    assert result.localized_ratio == 1.0


@pytest.mark.parametrize("max_range", [None, 20.0])
def test_dreams_never_exceeds_max_range(small_scenario: Scenario,
                                        max_range: float | None) -> None:
    scenario = replace(small_scenario, drone=DroneConfig(max_range_m=max_range))
    spy = ActionSpy(get_planner("dreams"))
    result = run_mission(scenario, spy, seed=5)
    ranges = spy.beacon_ranges
    assert ranges and max(ranges) <= scenario.drone_max_range_m
    assert result.localized_ratio == 1.0


def test_random_legs_find_a_far_cluster(tmp_path: Path) -> None:
    # a 3 x 3 grid of sensors 6 m apart in one corner: the start (50, 50) hears nobody
    rows = [f"{i} {5 + 6 * (i % 3)} {5 + 6 * (i // 3)}" for i in range(9)]
    path = tmp_path / "corner.txt"
    path.write_text("\n".join(rows) + "\n")
    scenario = Scenario(deployment_file=str(path),
                        region=((0, 0), (100, 0), (100, 100), (0, 100)))
    result = run_mission(scenario, get_planner("dreams"), seed=0)
    assert result.planner_info["search_legs"] > 0
    assert result.localized_ratio == 1.0
    short = run_mission(scenario, get_planner("dreams", leg_m=5.0), seed=0)
    assert short.planner_info["search_legs"] > result.planner_info["search_legs"]


def test_node_elimination_searches_fewer_sensors(small_scenario: Scenario) -> None:
    plain = run_mission(small_scenario, get_planner("dreams"), seed=0)
    lean = run_mission(small_scenario, get_planner("dreams", node_elimination=True), seed=0)
    assert lean.planner_info["eliminated"] > 0
    assert lean.planner_info["searches"] < plain.planner_info["searches"]
    assert lean.energy_j < plain.energy_j
    assert lean.localized_ratio == 1.0


def test_local_mst_traverses_fewer_links(small_scenario: Scenario) -> None:
    plain = run_mission(small_scenario, get_planner("dreams"), seed=0)
    mst = run_mission(small_scenario, get_planner("dreams", local_mst=True), seed=0)
    assert mst.planner_info["traversal_links"] < plain.planner_info["traversal_links"]
    assert mst.localized_ratio == 1.0
    both = run_mission(small_scenario,
                       get_planner("dreams", local_mst=True, node_elimination=True), seed=0)
    assert both.localized_ratio == 1.0


def _random_graph(seed: int, n: int = 40, r: float = 0.3) -> csr_matrix:
    rng = np.random.default_rng(seed)
    p = rng.uniform(0, 1, (n, 2))
    d = np.linalg.norm(p[:, None] - p[None], axis=2)
    w = np.where((d < r) & (d > 0), d, 0.0)
    return csr_matrix(w)


@pytest.mark.parametrize("seed", range(6))
def test_local_mst_contains_global_mst_and_keeps_components(seed: int) -> None:
    g = _random_graph(seed)
    lmst = local_mst_links(g)
    assert (lmst != lmst.T).nnz == 0
    assert set(zip(*lmst.nonzero(), strict=True)) <= set(zip(*g.nonzero(), strict=True))
    mst = minimum_spanning_tree(g)
    mst = mst + mst.T
    for u, v in zip(*mst.nonzero(), strict=True):
        assert lmst[u, v] == pytest.approx(g[u, v])
    assert connected_components(lmst)[0] == connected_components(g)[0]


def test_local_mst_of_a_triangle_drops_the_longest_side() -> None:
    g = csr_matrix(np.array([[0, 1.0, 3.0], [1.0, 0, 2.0], [3.0, 2.0, 0]]))
    kept = local_mst_links(g).toarray()
    assert kept[0, 2] == 0 and kept[0, 1] == 1.0 and kept[1, 2] == 2.0


def test_dreams_conforms() -> None:
    check_planner(get_planner("dreams"), seeds=(0,))
    check_planner(get_planner("dreams", node_elimination=True, local_mst=True), seeds=(1,))


def test_bad_options() -> None:
    for bad in ({"leg_m": 0.0}, {"sweep_radius_m": -1.0}, {"max_legs": -1}):
        with pytest.raises(SedmagError):
            get_planner("dreams", **bad)
