"""Tests of sedmag.planning.ordering: exact DFT search (paper Sec. III-A-1), the scalable
solver."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, shortest_path
from scipy.spatial import cKDTree

from sedmag.planning import ordering
from sedmag.planning.ordering import (
    VisitingOrder,
    common,
    exact,
    exact_dft_order,
    is_feasible,
    planned_length,
    scalable,
    scalable_order,
    visiting_order,
)
from sedmag.planning.ordering import oracle as oracle_module

# --------------------------------------------------------------------------- helpers


def graph_from_edges(n: int, edges: list[tuple[int, int, float]]) -> csr_matrix:
    """Symmetric CSR matrix (m) from an undirected edge list."""
    rows = [u for u, v, _ in edges] + [v for u, v, _ in edges]
    cols = [v for u, v, _ in edges] + [u for u, v, _ in edges]
    data = [w for *_, w in edges] * 2
    return csr_matrix((data, (rows, cols)), shape=(n, n))


def random_geometric(
    n: int, side_m: float, range_m: float, rng: np.random.Generator, sigma: float = 0.2
) -> csr_matrix | None:
    """Unit-disk graph of uniform points, weights = distance x lognormal; None if disconnected."""
    pts = rng.uniform(0.0, side_m, size=(n, 2))
    pairs = cKDTree(pts).query_pairs(range_m, output_type="ndarray")
    if n > 1 and len(pairs) == 0:
        return None
    dist = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1)
    w = dist * rng.lognormal(0.0, sigma, size=len(pairs))
    g = graph_from_edges(n, list(zip(pairs[:, 0], pairs[:, 1], w, strict=True)))
    if connected_components(g, directed=False)[0] != 1:
        return None
    return g


def connected_geometric(
    n: int, mean_degree: float, rng: np.random.Generator, range_m: float = 12.59
) -> csr_matrix:
    """A connected random geometric graph with about ``mean_degree`` links per node."""
    side = range_m * math.sqrt(math.pi * n / mean_degree)
    while True:
        g = random_geometric(n, side, range_m, rng)
        if g is not None:
            return g


def all_dfs_orders(g: csr_matrix, root: int) -> list[list[int]]:
    """Every DFS visiting order from ``root`` (brute force, for small graphs)."""
    n = g.shape[0]
    nbrs = [set(g.indices[g.indptr[i] : g.indptr[i + 1]].tolist()) for i in range(n)]
    out: list[list[int]] = []

    def rec(order: list[int], stack: list[int], seen: set[int]) -> None:
        if len(order) == n:
            out.append(order[:])
            return
        stack = stack[:]
        while not (nbrs[stack[-1]] - seen):
            stack.pop()
        for v in sorted(nbrs[stack[-1]] - seen):
            rec([*order, v], [*stack, v], seen | {v})

    rec([root], [root], {root})
    return out


def is_dfs_order(g: csr_matrix, order: np.ndarray) -> bool:
    """Whether ``order`` is a DFS order of ``g`` from ``order[0]``."""
    n = g.shape[0]
    nbrs = [set(g.indices[g.indptr[i] : g.indptr[i + 1]].tolist()) for i in range(n)]
    seen = {int(order[0])}
    stack = [int(order[0])]
    for v in order[1:].tolist():
        while stack and not (nbrs[stack[-1]] - seen):
            stack.pop()
        if not stack or v not in nbrs[stack[-1]] or v in seen:
            return False
        seen.add(v)
        stack.append(v)
    return len(seen) == n


def walk_length(dist: np.ndarray, order) -> float:
    """Planned length (m) from a dense all-pairs matrix."""
    order = list(order)
    return float(sum(dist[a, b] for a, b in zip(order[:-1], order[1:], strict=True)))


def check_order(g: csr_matrix, result: VisitingOrder, root: int) -> None:
    """Common invariants of any returned visiting order."""
    n = g.shape[0]
    assert result.order.dtype == np.int64
    assert result.order[0] == root
    assert np.array_equal(np.sort(result.order), np.arange(n))
    assert is_feasible(g, result.order)
    assert math.isclose(result.planned_length_m, planned_length(g, result.order),
                        rel_tol=1e-9, abs_tol=1e-9)


# --------------------------------------------------------------------------- hand-built graphs


def test_path_graph_from_end_and_middle():
    g = graph_from_edges(4, [(0, 1, 1.0), (1, 2, 2.0), (2, 3, 3.0)])
    res = exact_dft_order(g, 0)
    assert res.order.tolist() == [0, 1, 2, 3]
    assert res.planned_length_m == pytest.approx(6.0)
    assert res.proved_optimal and res.method == "exact-dft"
    mid = exact_dft_order(g, 1)  # [1, 0, 2, 3] = 1 + 3 + 3 beats [1, 2, 3, 0] = 2 + 3 + 6
    assert mid.order.tolist() == [1, 0, 2, 3]
    assert mid.planned_length_m == pytest.approx(7.0)


def test_star_visits_the_longest_leaf_last():
    g = graph_from_edges(5, [(0, 1, 1.0), (0, 2, 2.0), (0, 3, 3.0), (0, 4, 4.0)])
    res = exact_dft_order(g, 0)
    # every leaf but the last is left and re-entered: 2 * (1 + 2 + 3 + 4) - 4
    assert res.planned_length_m == pytest.approx(16.0)
    assert res.order[-1] == 4
    assert res.proved_optimal
    assert scalable_order(g, 0, rng=np.random.default_rng(0)).planned_length_m == pytest.approx(
        16.0)


def test_four_cycle_with_long_chord():
    # the chord 0-2 (10 m) is longer than the path through 1 (2 m): d(0, 2) = 2
    g = graph_from_edges(4, [(0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.0), (3, 0, 2.0), (0, 2, 10.0)])
    res = exact_dft_order(g, 0)
    assert res.order.tolist() == [0, 1, 2, 3]
    assert res.planned_length_m == pytest.approx(3.0)
    assert planned_length(g, [0, 2, 1, 3]) == pytest.approx(2.0 + 1.0 + 2.0)
    sc = scalable_order(g, 0, rng=np.random.default_rng(1))
    assert sc.planned_length_m == pytest.approx(3.0)
    check_order(g, sc, 0)


def test_single_node_and_two_nodes():
    g1 = csr_matrix((1, 1))
    for res in (exact_dft_order(g1, 0), scalable_order(g1, 0, rng=np.random.default_rng(0))):
        assert res.order.tolist() == [0]
        assert res.planned_length_m == 0.0
    assert exact_dft_order(g1, 0).proved_optimal
    g2 = graph_from_edges(2, [(0, 1, 5.0)])
    for res in (exact_dft_order(g2, 1), scalable_order(g2, 1, rng=np.random.default_rng(0))):
        assert res.order.tolist() == [1, 0]
        assert res.planned_length_m == pytest.approx(5.0)


def test_planned_length_and_feasibility_definitions():
    g = graph_from_edges(4, [(0, 1, 1.0), (1, 2, 2.0), (2, 3, 3.0)])
    assert planned_length(g, [0, 3, 1, 2]) == pytest.approx(6.0 + 5.0 + 2.0)
    assert planned_length(g, [2]) == 0.0
    assert is_feasible(g, [0, 1, 2, 3])
    assert is_feasible(g, [2, 1, 3, 0])
    assert not is_feasible(g, [0, 2, 1, 3])  # 2 has no earlier neighbour
    assert not is_feasible(g, [0, 1, 2])  # not a permutation
    assert not is_feasible(g, [0, 1, 1, 3])


def test_repair_inserts_path_nodes_without_lengthening():
    g = graph_from_edges(5, [(0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.0), (3, 4, 1.0)])
    adj = common.Adjacency.from_csr(common.as_graph(g))
    oracle = oracle_module.build_oracle(common.as_graph(g), adj, 3, 0)
    tour = [0, 3, 4, 1, 2]
    fixed = oracle_module.make_feasible(tour, oracle)
    assert fixed == [0, 1, 2, 3, 4]
    assert planned_length(g, fixed) <= planned_length(g, tour)
    assert is_feasible(g, fixed)


# --------------------------------------------------------------------------- exact search


@pytest.mark.parametrize("seed", range(12))
def test_exact_matches_brute_force_over_dfs_orders(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 9))
    g = connected_geometric(n, float(rng.uniform(2.5, 5.0)), rng)
    root = int(rng.integers(0, n))
    dist = shortest_path(g, method="FW", directed=False)
    orders = all_dfs_orders(g, root)
    best = min(walk_length(dist, o) for o in orders)
    res = exact_dft_order(g, root)
    assert res.proved_optimal
    assert res.planned_length_m == pytest.approx(best, rel=1e-9)
    assert res.order.tolist() in orders
    check_order(g, res, root)


def test_exact_out_of_budget_still_returns_a_dfs_order():
    g = connected_geometric(40, 5.0, np.random.default_rng(3))
    res = exact_dft_order(g, 0, max_expansions=30)
    assert not res.proved_optimal
    assert res.expanded <= 30
    assert is_dfs_order(g, res.order)
    check_order(g, res, 0)
    timed = exact_dft_order(g, 0, time_limit_s=0.0)
    assert not timed.proved_optimal and is_dfs_order(g, timed.order)


def test_exact_dense_fallback_above_threshold(monkeypatch):
    monkeypatch.setattr(exact, "_EXACT_DENSE_MAX_N", 10)
    g = connected_geometric(30, 5.0, np.random.default_rng(4))
    res = exact_dft_order(g, 2)
    assert not res.proved_optimal and res.expanded == 0
    assert is_dfs_order(g, res.order)
    check_order(g, res, 2)


# --------------------------------------------------------------------------- scalable solver


@st.composite
def geometric_graphs(draw, max_n: int = 45):
    n = draw(st.integers(1, max_n))
    degree = draw(st.floats(2.0, 10.0))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    side = 12.59 * math.sqrt(math.pi * n / degree)
    g = random_geometric(n, side, 12.59, rng, sigma=draw(st.floats(0.0, 0.5)))
    assume(g is not None)
    root = draw(st.integers(0, n - 1))
    return g, root


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(case=geometric_graphs(), seed=st.integers(0, 2**32 - 1), dense=st.booleans())
def test_scalable_properties(case, seed, dense):
    """Both solvers behind scalable_order (LKH-3 dense, and the sparse one)."""
    g, root = case
    kw = {"n_kicks": 40, "dense_max_n": 2000 if dense else 0}
    res = scalable_order(g, root, rng=np.random.default_rng(seed), **kw)
    check_order(g, res, root)
    assert res.method == "scalable" and not res.proved_optimal
    again = scalable_order(g, root, rng=np.random.default_rng(seed), **kw)
    assert np.array_equal(res.order, again.order)
    assert res.planned_length_m == again.planned_length_m


def test_scalable_matches_exact_on_average_where_exact_is_proved():
    exact_total, scalable_total = 0.0, 0.0
    for seed in range(30):
        rng = np.random.default_rng(1000 + seed)
        n = int(rng.integers(8, 15))
        g = connected_geometric(n, float(rng.uniform(3.0, 6.0)), rng)
        root = int(rng.integers(0, n))
        ex = exact_dft_order(g, root)
        assert ex.proved_optimal
        sc = scalable_order(g, root, rng=np.random.default_rng(seed))
        check_order(g, sc, root)
        exact_total += ex.planned_length_m
        scalable_total += sc.planned_length_m
    assert scalable_total <= exact_total + 1e-9


def test_scalable_beats_exhausted_exact():
    for seed in range(3):
        rng = np.random.default_rng(50 + seed)
        g = connected_geometric(80, 6.0, rng)
        ex = exact_dft_order(g, 0, max_expansions=20_000)
        sc = scalable_order(g, 0, rng=np.random.default_rng(seed))
        assert not ex.proved_optimal
        assert sc.planned_length_m < ex.planned_length_m


def test_scalable_sparse_tables_path():
    """Above the all-pairs threshold: tables, landmarks, A* and the repair, checked exactly."""
    rng = np.random.default_rng(9)
    g = connected_geometric(oracle_module.DENSE_MAX_N + 150, 12.0, rng)
    res = scalable_order(g, 5, rng=np.random.default_rng(2), n_kicks=60, dense_max_n=0)
    check_order(g, res, 5)
    dist = shortest_path(g, method="D", directed=False)
    assert res.planned_length_m == pytest.approx(walk_length(dist, res.order), rel=1e-9)
    # the distance oracle is exact, and honours its bound
    csr = common.as_graph(g)
    oracle = oracle_module.build_oracle(csr, common.Adjacency.from_csr(csr), 10, 5)
    n = g.shape[0]
    for a, b in rng.integers(0, n, size=(150, 2)).tolist():
        true = dist[a, b]
        assert oracle.upto(a, b, true * 0.999) in (math.inf, pytest.approx(true))
        assert oracle.upto(a, b, true * 1.001 + 1e-9) == pytest.approx(true, rel=1e-9)
        assert oracle(a, b) == pytest.approx(true, rel=1e-9)


def test_lkh_open_path_fixes_the_root_and_frees_the_end():
    """The dummy-node reduction against brute force over every open path from the root."""
    import itertools

    rng = np.random.default_rng(11)
    for trial in range(6):
        n = 7
        pts = rng.uniform(0, 50, (n, 2))
        w = np.rint(np.linalg.norm(pts[:, None] - pts[None], axis=2) * 1000).astype(np.int64)
        root = int(rng.integers(0, n))
        path = ordering.lkh_open_path(w, root, seed=1 + trial)
        assert path[0] == root and sorted(path) == list(range(n))
        best = min(sum(w[a, b] for a, b in itertools.pairwise((root, *rest)))
                   for rest in itertools.permutations([i for i in range(n) if i != root]))
        assert sum(w[a, b] for a, b in itertools.pairwise(path)) == best


def test_dense_lkh_order_is_shorter_than_the_sparse_solver():
    """On 400-sensor fields at the paper's density the LKH-3 order is shorter than the
    sparse solver's (which it replaced up to 2,000 sensors), and both are feasible."""
    lkh_total = sparse_total = 0.0
    for seed in range(2):
        g = connected_geometric(400, 24.0, np.random.default_rng(40 + seed))
        a = scalable_order(g, 0, rng=np.random.default_rng(seed))
        b = scalable_order(g, 0, rng=np.random.default_rng(seed), dense_max_n=0, n_kicks=300)
        check_order(g, a, 0)
        check_order(g, b, 0)
        lkh_total += a.planned_length_m
        sparse_total += b.planned_length_m
    assert 0 < lkh_total < sparse_total


# --------------------------------------------------------------------------- dispatcher, errors


def test_dispatcher():
    g = connected_geometric(10, 4.0, np.random.default_rng(5))
    a = visiting_order(g, 0, rng=np.random.default_rng(0))
    assert a.method == "scalable"
    b = visiting_order(g, 0, method="exact-dft", rng=np.random.default_rng(0),
                       time_limit_s=None)
    assert b.method == "exact-dft" and b.proved_optimal
    with pytest.raises(ValueError, match="exact-dft.*scalable"):
        visiting_order(g, 0, method="genetic", rng=np.random.default_rng(0))


@pytest.mark.parametrize(
    ("graph", "message"),
    [
        (csr_matrix(np.ones((2, 3))), "square"),
        (csr_matrix(np.array([[0.0, 1.0], [2.0, 0.0]])), "symmetric"),
        (csr_matrix(np.array([[0.0, -1.0], [-1.0, 0.0]])), "positive"),
        (graph_from_edges(4, [(0, 1, 1.0), (2, 3, 1.0)]), "connected"),
        (csr_matrix(np.array([[0.0, np.nan], [np.nan, 0.0]])), "finite"),
        (csr_matrix((0, 0)), "no nodes"),
    ],
)
def test_bad_graphs(graph, message):
    rng = np.random.default_rng(0)
    for call in (lambda: exact_dft_order(graph, 0), lambda: scalable_order(graph, 0, rng=rng),
                 lambda: planned_length(graph, [0])):
        with pytest.raises(ValueError, match=message):
            call()


@pytest.mark.parametrize("root", [-1, 3, 2.0, "0", True])
def test_bad_root(root):
    g = graph_from_edges(3, [(0, 1, 1.0), (1, 2, 1.0)])
    with pytest.raises(ValueError, match="root"):
        exact_dft_order(g, root)
    with pytest.raises(ValueError, match="root"):
        scalable_order(g, root, rng=np.random.default_rng(0))


def test_numpy_integer_root_and_dense_input():
    dense = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 2.0], [0.0, 2.0, 0.0]])
    res = scalable_order(dense, np.int64(2), rng=np.random.default_rng(0))
    assert res.order.tolist() == [2, 1, 0]
    assert res.planned_length_m == pytest.approx(3.0)
    with pytest.raises(ValueError, match="outside"):
        planned_length(dense, [0, 5])


# --------------------------------------------------------------------------- compiled solver


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.sampled_from([6, 40, 150, oracle_module.DENSE_MAX_N + 60]),
       st.sampled_from([6.0, 12.0, 24.0]), st.integers(0, 60))
def test_compiled_sparse_solver_makes_the_python_solvers_moves(seed, n, degree, kicks):
    """The compiled sparse solver (oracle_kernels, tour_kernels) is the pure-Python one move
    for move: on random graphs (with and without landmarks, N above and below the
    all-pairs threshold) the same order, length and move count."""
    rng = np.random.default_rng(seed)
    g = common.as_graph(connected_geometric(n, degree, rng))
    root = int(rng.integers(0, n))
    got = scalable._sparse_order(g, root, np.random.default_rng(seed), 10, kicks)
    want = scalable._sparse_order_python(g, root, np.random.default_rng(seed), 10, kicks)
    assert np.array_equal(got.order, want.order)
    assert got.planned_length_m == want.planned_length_m
    assert got.expanded == want.expanded
    check_order(g, got, root)


@pytest.mark.parametrize("n", [120, oracle_module.DENSE_MAX_N + 90])
def test_compiled_tables_equal_the_python_oracles(n):
    """The compiled per-node tables hold the same near lists, radii and cached distances
    as the chunked scipy build of the pure-Python oracle."""
    from sedmag.planning.ordering import oracle_kernels as ok

    g = common.as_graph(connected_geometric(n, 10.0, np.random.default_rng(n)))
    oracle = oracle_module.build_oracle(g, common.Adjacency.from_csr(g), 10, 0)
    limit0 = math.inf if n <= oracle_module.DENSE_MAX_N else \
        oracle_module.RADIUS_FACTOR * float(np.median(g.data))
    ip, ind = g.indptr.astype(np.int64), g.indices.astype(np.int64)
    ptr, cols, vals, passes, radius = ok.near_tables(ip, ind, g.data, 10, limit0)
    orc = ok.new_oracle(ip, ind, g.data, radius, None)
    ok.fill_tables(orc, ptr, cols, vals, np.lexsort((np.arange(n), passes)))
    near_ptr, near_idx = scalable._drop_self(ptr, cols)
    assert radius.tolist() == oracle.radius
    assert [near_idx[near_ptr[i]:near_ptr[i + 1]].tolist() for i in range(n)] == oracle.near
    assert dict(orc[3]) == oracle.cache
