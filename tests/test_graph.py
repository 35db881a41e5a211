"""Hinge detection and graph reduction (paper Sec. III-B-2) on hand-built and random graphs."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from sedmag.planning.graph import (
    articulation_points,
    graph_reduction,
    hinge_sensors,
    local_algebraic_connectivity,
    reduce_graph,
)


def graph(n: int, edges: list[tuple[int, int]]) -> csr_matrix:
    i, j = zip(*edges, strict=True)
    return csr_matrix((np.ones(2 * len(edges)), (list(i) + list(j), list(j) + list(i))),
                      shape=(n, n))


def geometric(n: int, side: float, r: float, seed: int) -> csr_matrix:
    pts = np.random.default_rng(seed).uniform(0, side, (n, 2))
    pairs = cKDTree(pts).query_pairs(r, output_type="ndarray")
    if pairs.size == 0:
        return csr_matrix((n, n))
    return graph(n, [tuple(p) for p in pairs.tolist()])


def connected(links: csr_matrix, keep: np.ndarray) -> bool:
    idx = np.flatnonzero(keep)
    return connected_components(links[idx][:, idx], directed=False)[0] == 1


# --- hinge detection -------------------------------------------------------------------

def test_path_star_cycle_and_complete() -> None:
    path = graph(4, [(0, 1), (1, 2), (2, 3)])
    assert hinge_sensors(path).tolist() == [False, True, True, False]
    star = graph(4, [(0, 1), (0, 2), (0, 3)])
    assert hinge_sensors(star).tolist() == [True, False, False, False]
    cycle = graph(5, [(0, 1), (1, 2), (2, 3), (3, 4), (4, 0)])
    assert hinge_sensors(cycle).all()  # locally hinge, globally not a cut vertex
    k4 = graph(4, [(a, b) for a in range(4) for b in range(a + 1, 4)])
    assert not hinge_sensors(k4).any()


def test_lambda2_reference_values() -> None:
    # K4: each neighbourhood is a triangle K3, lambda2 = 3; a path's middle: two isolated
    k4 = graph(4, [(a, b) for a in range(4) for b in range(a + 1, 4)])
    assert np.allclose(local_algebraic_connectivity(k4), 3.0)
    path = graph(3, [(0, 1), (1, 2)])
    lam = local_algebraic_connectivity(path)
    assert np.isinf(lam[0]) and lam[1] == pytest.approx(0.0) and np.isinf(lam[2])


def test_methods_agree_on_geometric_graphs() -> None:
    for seed in range(5):
        g = geometric(400, 90.0, 12.59, seed)
        assert (hinge_sensors(g) == hinge_sensors(g, method="eigvalsh")).all()


def test_bad_input() -> None:
    with pytest.raises(ValueError, match="symmetric"):
        hinge_sensors(csr_matrix(([1.0], ([0], [1])), shape=(2, 2)))
    with pytest.raises(ValueError, match="method"):
        hinge_sensors(graph(2, [(0, 1)]), method="lanczos")


@settings(max_examples=60, deadline=None)
@given(n=st.integers(2, 120), density=st.floats(0.004, 0.06), seed=st.integers(0, 10**6))
def test_local_non_hinge_is_never_a_cut_vertex(n: int, density: float, seed: int) -> None:
    g = geometric(n, float(np.sqrt(n / density)), 12.59, seed)
    hinge = hinge_sensors(g)
    cut = articulation_points(g)
    assert not (cut & ~hinge).any()
    nxg = nx.from_scipy_sparse_array(g)
    assert set(np.flatnonzero(cut).tolist()) == set(nx.articulation_points(nxg))


def test_how_many_non_cut_vertices_the_local_rule_misses() -> None:
    """Measured (reported in docs/ssedmag.md): share of global non-cut vertices judged hinge."""
    missed = total = 0
    for seed in range(10):
        g = geometric(480, 100.0, 12.59, seed)
        hinge, cut = hinge_sensors(g), articulation_points(g)
        missed += int((hinge & ~cut).sum())
        total += int((~cut).sum())
    assert missed / total < 0.05


# --- removal rules ---------------------------------------------------------------------

def test_rule_fixes_three_highest_degree_neighbours() -> None:
    # hub 0 adjacent to everyone; 1..4 a path 1-2-3-4 plus 5 attached to 2 and 3
    g = graph(6, [(0, 1), (0, 2), (0, 3), (0, 4), (0, 5), (1, 2), (2, 3), (3, 4), (2, 5),
                  (3, 5)])
    red = graph_reduction(g)
    assert not red.hinge.any()
    # by increasing degree: 1 (deg 2) is examined first and removed; it has no fixed
    # neighbour and only two, so both (0 and 2) become fixed
    assert red.removal_order[0] == 1
    assert red.fixed[0] and red.fixed[2]
    # then 4 (deg 2): neighbours 0 (fixed) and 3 -> 3 becomes fixed
    assert 4 in red.removal_order.tolist() and red.fixed[3]
    assert red.fixed.tolist() == [True, False, True, True, False, False]
    assert connected(g, red.fixed)


def test_hinge_sensors_start_fixed_and_leaves_stay() -> None:
    path = graph(4, [(0, 1), (1, 2), (2, 3)])
    red = graph_reduction(path)
    assert red.fixed.all()  # 1, 2 are hinge; 0, 3 have a single neighbour
    assert red.removal_order.size == 0


def test_paper_rule_alone_can_disconnect_and_the_repair_reconnects() -> None:
    # 2 and 4 are non-hinge, each the other's detour between 3 and {5, 6}
    g = graph(7, [(0, 5), (0, 6), (1, 3), (2, 3), (2, 4), (2, 5), (2, 6), (3, 4), (4, 5),
                  (4, 6)])
    paper = graph_reduction(g, repair=False)
    assert paper.hinge.tolist() == [True, False, False, True, False, True, True]
    assert paper.removal_order.tolist() == [2, 4]
    assert paper.paper_components == 2 and not connected(g, paper.fixed)
    fixed = graph_reduction(g)
    assert fixed.restored.tolist() == [4]
    assert fixed.fixed.tolist() == [True, True, False, True, True, True, True]
    assert connected(g, fixed.fixed)
    assert (reduce_graph(g) == fixed.fixed).all()


@settings(max_examples=40, deadline=None)
@given(n=st.integers(3, 150), seed=st.integers(0, 10**6))
def test_reduction_connected_and_every_removed_sensor_keeps_two_fixed_neighbours(
        n: int, seed: int) -> None:
    g = geometric(n, float(np.sqrt(n / 0.03)), 12.59, seed)
    if connected_components(g, directed=False)[0] != 1:
        return
    red = graph_reduction(g)
    assert connected(g, red.fixed)
    assert red.fixed[red.hinge].all()
    for v in np.flatnonzero(~red.fixed):
        nbrs = g.indices[g.indptr[v]:g.indptr[v + 1]]
        assert red.fixed[nbrs].sum() >= 2


def _clique_with_a_low_degree_sensor() -> csr_matrix:
    """Sensor 0 (degree 5) linked to 1..5; 1..9 a clique less (1,6), (1,7), (2,6). Degrees:
    0: 5, 1: 7, 2: 8, 3-5: 9, so by degree 0's neighbours rank 3, 4, 5, 2, 1."""
    edges = [(0, k) for k in range(1, 6)]
    edges += [(a, b) for a in range(1, 10) for b in range(a + 1, 10)
              if (a, b) not in {(1, 6), (1, 7), (2, 6)}]
    return graph(10, edges)


@pytest.mark.parametrize("already_fixed", [(), (5,), (4, 5), (3, 4, 5)],
                         ids=["0-fixed", "1-fixed", "2-fixed", "3-fixed"])
def test_a_removed_sensor_leaves_three_fixed_neighbours(already_fixed) -> None:
    """Paper Sec. III-B-2-c, case by case: removing sensor 0 with 0, 1, 2 or 3 fixed
    neighbours fixes its 3, 2, 1 or 0 highest-degree non-fixed neighbours, so 3, 4 and 5
    end fixed in every case. Sensors 6-9 are marked fixed (as hinges) to keep the test
    to 0's neighbourhood; 1 and 2 are then removable, and nothing else is."""
    g = _clique_with_a_low_degree_sensor()
    hinge = np.zeros(10, dtype=bool)
    hinge[[6, 7, 8, 9, *already_fixed]] = True
    red = graph_reduction(g, hinge=hinge, repair=False)
    assert red.removal_order.tolist() == [0, 1, 2]
    assert np.flatnonzero(red.fixed).tolist() == [3, 4, 5, 6, 7, 8, 9]


@settings(max_examples=60, deadline=None)
@given(st.integers(5, 300), st.floats(2.0, 40.0), st.integers(0, 10_000))
def test_compiled_local_connectivity_equals_the_triangle_listing(n, side, seed):
    """The union-find kernel behind hinge_sensors and graph_reduction (O(max degree)
    memory) gives every sensor the verdict of the vectorized triangle listing it
    replaced (kept as the reference), on sparse to dense random graphs."""
    from sedmag.planning.graph import _connected_by_components, _connected_kernel, _structure

    structure = _structure(geometric(n, side, 5.0, seed))
    want = _connected_by_components(*structure)
    assert np.array_equal(_connected_kernel(structure[1], structure[2]), want)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(2, 120), side=st.floats(10.0, 80.0), seed=st.integers(0, 10_000),
       hinge_share=st.floats(0.0, 0.6))
def test_compiled_removal_rule_makes_the_reference_loops_moves(n, side, seed,
                                                              hinge_share) -> None:
    """The paper's sequential rule, compiled (issue 13), removes the same sensors in the
    same order and fixes the same neighbours as the Python loop it replaced, from any
    hinge verdicts (random ones too, so every branch of the rule is taken)."""
    from sedmag.planning.graph import _paper_rule, _paper_rule_reference, _structure

    links = geometric(n, side, 12.59, seed)
    _, indptr, indices, _ = _structure(links)
    hinge = np.random.default_rng(seed).random(n) < hinge_share
    removed, removal = _paper_rule(n, indptr, indices, hinge)
    want_removed, want_removal = _paper_rule_reference(n, indptr, indices, hinge)
    assert removed.tolist() == want_removed.tolist()
    assert removal.tolist() == want_removal


def test_removal_rule_keeps_a_sensor_left_with_one_live_neighbour() -> None:
    """Sensors 3, 4 and 5 each see three hinge sensors (0-2), so removing them fixes
    nobody; sensor 9 is then left with one live neighbour (10) and must stay, and removing
    10 fixes 9 (the highest degree) and 6, 7. Both forms of the rule agree."""
    from sedmag.planning.graph import _paper_rule, _paper_rule_reference, _structure

    edges = [(h, x) for h in (0, 1, 2) for x in (3, 4, 5)] + [(x, 9) for x in (3, 4, 5)]
    edges += [(9, 10), (10, 6), (10, 7), (10, 8)]
    _, indptr, indices, _ = _structure(graph(11, edges))
    hinge = np.isin(np.arange(11), (0, 1, 2))
    for rule in (_paper_rule, _paper_rule_reference):
        removed, removal = rule(11, indptr, indices, hinge)
        assert np.flatnonzero(removed).tolist() == [3, 4, 5, 10]
        assert list(removal) == [3, 4, 5, 10]
