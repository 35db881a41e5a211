"""The scalable visiting order: an open travelling-salesman path from the root over the
graph's shortest-path metric (LKH-3 up to ``dense_max_n`` nodes, else the sparse solver,
compiled), repaired so that every sensor follows a visited neighbour.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix

from sedmag.core.errors import PlannerError
from sedmag.planning.ordering.common import INF, Adjacency, VisitingOrder, as_graph, check_root
from sedmag.planning.ordering.lkh import lkh_order
from sedmag.planning.ordering.oracle import (
    DENSE_MAX_N,
    N_LANDMARKS,
    RADIUS_FACTOR,
    build_oracle,
    landmark_rows,
    make_feasible,
    nn_tour,
)
from sedmag.planning.ordering.tour import PathTour, draw_kicks, iterated_local_search

__all__ = ["scalable_order"]

_LKH_DENSE_MAX_N = 2000  # up to this many nodes scalable_order runs LKH-3 on a dense matrix


def _default_kicks(n: int) -> int:
    """Iterated-local-search kicks for a graph of ``n`` nodes: ``min(2000, max(300, n))``."""
    return min(2000, max(300, n))


def scalable_order(
    graph: Any,
    root: int,
    *,
    rng: np.random.Generator,
    n_candidates: int = 10,
    n_kicks: int | None = None,
    dense_max_n: int = _LKH_DENSE_MAX_N,
) -> VisitingOrder:
    """Short feasible visiting order for large graphs (scalable stand-in for Sec. III-A-1).

    The paper's exhaustive DFT search is exponential; this solver treats the visiting order as
    an open travelling-salesman path from ``root`` over the graph's shortest-path metric.

    Up to ``dense_max_n`` nodes: LKH-3 (:func:`lkh_open_path`, one run of 50 trials, seeded
    from ``rng``) on the all-pairs graph distances rounded to millimetres, then the
    feasibility repair. Measured against LKH-3 at its defaults on the same problem: within
    0.3 % at 480 and 2,000 sensors (``benchmarks/bench_ordering.py``). Memory is ``O(N^2)``
    (about 100 MB at 2,000 nodes), hence the cut-off.

    Above it, the sparse solver:

    1. distance tables: each node's nearest nodes in the graph metric (a bounded Dijkstra
       per node; all pairs when ``N <= 300``). Other exact distances are computed on demand
       and cached, only up to what a move would need to improve: a landmark (ALT) lower
       bound rejects most queries outright, the rest run an A* search bounded by it;
    2. initial path: greedy nearest unvisited node in the graph metric;
    3. 2-opt and Or-opt (segments of 1-3 nodes, both orientations) with candidate lists of the
       ``n_candidates`` nearest nodes and don't-look bits;
    4. iterated local search: ``n_kicks`` random local double-bridge kicks, each followed by
       local search, kept only if the path got shorter;
    5. feasibility repair (:func:`make_feasible`), which never lengthens the order.

    Parameters
    ----------
    graph : scipy.sparse.csr_matrix
        Symmetric ``(N, N)`` link lengths, m (RSS estimates; absent = no link); connected.
    root : int
        Index of the first sensor (closest to the drone).
    rng : numpy.random.Generator
        Only source of randomness (the kicks); the same seed gives the same order.
    n_candidates : int, optional
        Candidate-list size ``K`` (default 10).
    n_kicks : int, optional
        Kicks of the iterated local search; default ``min(2000, max(300, N))``.
    dense_max_n : int, optional
        Largest graph solved by LKH-3 on a dense matrix (default 2,000); 0 always uses the
        sparse solver (``n_candidates`` and ``n_kicks`` apply to it only).

    Returns
    -------
    VisitingOrder
        A feasible order (not necessarily a DFS order), its exact planned length (m),
        ``method="scalable"``, ``proved_optimal=False``, ``expanded`` = improving moves
        (sparse solver) or LKH-3's trial budget (dense).

    Raises
    ------
    ValueError
        For a bad graph (not square, symmetric, connected) or root out of range.
    """
    g = as_graph(graph)
    n = g.shape[0]
    root = check_root(root, n)
    if n == 1:
        return VisitingOrder(np.array([root], dtype=np.int64), 0.0, "scalable", False, 0)
    if n_candidates < 1:
        raise PlannerError(f"n_candidates must be >= 1, got {n_candidates}")
    if n <= dense_max_n:
        return lkh_order(g, root, rng)
    return _sparse_order(g, root, rng, n_candidates, n_kicks)


def _sparse_order(g: csr_matrix, root: int, rng: np.random.Generator, n_candidates: int,
                  n_kicks: int | None) -> VisitingOrder:
    """The sparse solver, compiled (``oracle_kernels``, ``tour_kernels``): the same moves as
    :func:`_sparse_order_python`, the pure-Python reference kept for tests. The kernels
    are imported here, on first use, so that small fields never load them."""
    from sedmag.planning.ordering import oracle_kernels as ok
    from sedmag.planning.ordering.tour_kernels import improve

    n = g.shape[0]
    k = min(n_candidates, n - 1)
    limit0 = INF if n <= DENSE_MAX_N else RADIUS_FACTOR * float(np.median(g.data))
    ip, ind = g.indptr.astype(np.int64), g.indices.astype(np.int64)
    ptr, cols, vals, passes, radius = ok.near_tables(ip, ind, g.data, min(k, n - 1), limit0)
    landmarks = None if n <= DENSE_MAX_N else np.array(landmark_rows(g, root, N_LANDMARKS)).T
    orc = ok.new_oracle(ip, ind, g.data, radius, landmarks)
    ok.fill_tables(orc, ptr, cols, vals, np.lexsort((np.arange(n), passes)))
    del vals
    near_ptr, near_idx = _drop_self(ptr, cols)
    cand_ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.minimum(np.diff(near_ptr), k), out=cand_ptr[1:])
    starts = np.repeat(near_ptr[:-1], np.diff(cand_ptr))
    cand_idx = near_idx[starts + np.arange(cand_ptr[-1]) - np.repeat(cand_ptr[:-1],
                                                                     np.diff(cand_ptr))]
    eps = 1e-9 * float(np.median(g.data))
    tour = ok.nn_tour(orc, near_ptr, near_idx, root)
    length = math.fsum(ok.pair_distances(orc, tour[:-1], tour[1:]).tolist())
    kicks = _default_kicks(n) if n_kicks is None else int(n_kicks)
    cuts = draw_kicks(rng, n, kicks) if n >= 5 and kicks > 0 else np.zeros((0, 3), np.int64)
    tour, _, moves = improve(orc, tour, cand_ptr, cand_idx, eps, length, cuts)
    order = ok.make_feasible(orc, tour)
    length = math.fsum(ok.pair_distances(orc, order[:-1], order[1:]).tolist())
    return VisitingOrder(order.astype(np.int64), length, "scalable", False, int(moves))


def _drop_self(ptr: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The near lists without each node itself (its first occurrence in its row)."""
    n = ptr.shape[0] - 1
    owner = np.repeat(np.arange(n), np.diff(ptr))
    is_self = cols == owner
    first = np.zeros_like(is_self)
    hit = np.flatnonzero(is_self)
    _, at = np.unique(owner[hit], return_index=True)
    first[hit[at]] = True
    keep = ~first
    near_ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(owner[keep], minlength=n), out=near_ptr[1:])
    return near_ptr, cols[keep]


def _sparse_order_python(g: csr_matrix, root: int, rng: np.random.Generator,
                         n_candidates: int, n_kicks: int | None) -> VisitingOrder:
    """The sparse solver in pure Python: the reference of :func:`_sparse_order` (tests)."""
    n = g.shape[0]
    adj = Adjacency.from_csr(g)
    k = min(n_candidates, n - 1)
    oracle = build_oracle(g, adj, k, root)
    cand = [lst[:k] for lst in oracle.near]
    eps = 1e-9 * float(np.median(g.data))
    path = PathTour(nn_tour(oracle, root), oracle, cand, eps)
    path.optimize(deque(path.tour))
    kicks = _default_kicks(n) if n_kicks is None else int(n_kicks)
    if n >= 5 and kicks > 0:
        iterated_local_search(path, rng, kicks)
    order = make_feasible(path.tour, oracle)
    length = math.fsum(oracle(order[i], order[i + 1]) for i in range(n - 1))
    return VisitingOrder(np.asarray(order, dtype=np.int64), length, "scalable", False,
                         path.moves)
