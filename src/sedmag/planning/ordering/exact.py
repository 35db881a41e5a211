"""The paper's exact visiting order (Sec. III-A-1): the cheapest depth-first tree from the
root, by branch and bound over DFS orders with a budget of expanded states.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.sparse.csgraph import dijkstra

from sedmag.core.errors import PlannerError
from sedmag.planning.ordering.common import (
    INF,
    Adjacency,
    VisitingOrder,
    as_graph,
    check_root,
    planned_length_csr,
)

__all__ = ["exact_dft_order"]

_MEMO_CAP = 1_000_000  # dominance-memo entries kept by the exact search


_LB_CACHE_CAP = 200_000  # cached MST lower bounds (per visited set) in the exact search


_MST_MAX_M = 64  # above this many unvisited nodes the exact search uses the cheap bound


_EXACT_DENSE_MAX_N = 3000  # above this the exact search only returns a greedy DFS order


def _greedy_dfs(nbrs: list[list[int]], root: int, step: Callable[[int, int], float]) -> list[int]:
    """A DFS order from ``root`` that always moves to the cheapest admissible node.

    The admissible nodes are the unvisited neighbours of the deepest stack node that still
    has some; ``step(last, v)`` (m) ranks them from the last visited node.
    """
    n = len(nbrs)
    visited = [False] * n
    visited[root] = True
    order = [root]
    stack = [root]
    while stack:
        top = stack[-1]
        options = [v for v in nbrs[top] if not visited[v]]
        if not options:
            stack.pop()
            continue
        last = order[-1]
        v = min(options, key=lambda u: step(last, u))
        visited[v] = True
        order.append(v)
        stack.append(v)
    return order


def _mst_weight(sub: np.ndarray) -> float:
    """Weight (m) of a minimum spanning tree of the complete graph with distance matrix sub."""
    m = sub.shape[0]
    if m <= 1:
        return 0.0
    in_tree = np.zeros(m, dtype=bool)
    in_tree[0] = True
    best = sub[0].copy()
    total = 0.0
    for _ in range(m - 1):
        masked = np.where(in_tree, np.inf, best)
        j = int(np.argmin(masked))
        total += float(masked[j])
        in_tree[j] = True
        np.minimum(best, sub[j], out=best)
    return total


@dataclass
class _ExactSearch:
    """Branch-and-bound over DFS orders (state, bounds and statistics of one search)."""

    dist: list[list[float]]
    dmat: np.ndarray
    nbrs: list[list[int]]
    nbr_mask: list[int]
    nn_dist: list[float]
    deadline: float | None
    max_expansions: int
    expanded: int = 0
    stopped: bool = False
    stopped_by: str | None = None

    def __post_init__(self) -> None:
        self.n = len(self.nbrs)
        self.full = (1 << self.n) - 1
        self.memo: dict[tuple[int, tuple[int, ...], int], float] = {}
        self.mst_cache: dict[int, float] = {}

    def lower_bound(self, mask: int, last: int, nn_left: float) -> float:
        """Lower bound (m) on the rest of the walk from ``last`` through the unvisited nodes.

        The rest is a Hamiltonian path from ``last`` over the unvisited set ``U``: its first
        hop is at least ``min_u d(last, u)`` and the remainder spans ``U``, so it is at least
        the MST of ``U`` (used when ``|U| <= 64``, cached per visited set); each unvisited node
        is also entered once, which gives ``sum_u nn(u)`` (``nn_left``, the only bound used
        for larger ``U``).
        """
        left = self.full & ~mask
        if not left:
            return 0.0
        if left.bit_count() > _MST_MAX_M:
            return nn_left
        unvisited = []
        rest = left
        while rest:
            low = rest & -rest
            unvisited.append(low.bit_length() - 1)
            rest ^= low
        row = self.dist[last]
        first = min(row[u] for u in unvisited)
        mst = self.mst_cache.get(left)
        if mst is None:
            idx = np.array(unvisited)
            mst = _mst_weight(self.dmat[np.ix_(idx, idx)])
            if len(self.mst_cache) < _LB_CACHE_CAP:
                self.mst_cache[left] = mst
        return max(first + mst, nn_left)

    def children(self, mask: int, stack: tuple[int, ...], last: int) -> list[int]:
        """Admissible next nodes, nearest to ``last`` first."""
        top = stack[-1]
        options = [v for v in self.nbrs[top] if not mask >> v & 1]
        options.sort(key=self.dist[last].__getitem__)
        return options

    def over_budget(self) -> bool:
        """Count one expansion; ``True`` (and remember it) once the budget is spent."""
        self.expanded += 1
        if self.expanded >= self.max_expansions:
            self.stopped, self.stopped_by = True, "expansions"
        elif (self.deadline is not None and self.expanded % 256 == 0
              and time.monotonic() > self.deadline):
            self.stopped, self.stopped_by = True, "time"
        return self.stopped

    def run(self, root: int, best_order: list[int], best_len: float) -> tuple[list[int], float]:
        """Depth-first branch and bound from ``root`` starting with an incumbent order."""
        tol = 1e-9 * max(best_len, 1.0)
        mask0 = 1 << root
        stack0 = (root,) if self.nbr_mask[root] & ~mask0 else ()
        nn_total = math.fsum(self.nn_dist) - self.nn_dist[root]
        path = [root]
        frames: list[list[Any]] = [
            [mask0, stack0, 0.0, nn_total, self.children(mask0, stack0, root), 0]]
        while frames:
            frame = frames[-1]
            mask, stack, g, nn_left, options, k = frame
            if k == len(options):
                frames.pop()
                path.pop()
                continue
            frame[5] = k + 1
            v = options[k]
            last = path[-1]
            g2 = g + self.dist[last][v]
            mask2 = mask | (1 << v)
            if mask2 == self.full:
                if g2 < best_len - tol:
                    best_len, best_order = g2, [*path, v]
                continue
            nn2 = nn_left - self.nn_dist[v]
            if g2 + self.lower_bound(mask2, v, nn2) >= best_len - tol:
                continue
            free = self.full & ~mask2
            stack2 = tuple(s for s in (*stack, v) if self.nbr_mask[s] & free)
            key = (mask2, stack2, v)
            seen = self.memo.get(key)
            if seen is not None and seen <= g2 + tol:
                continue
            if seen is not None or len(self.memo) < _MEMO_CAP:
                self.memo[key] = g2
            if self.over_budget():
                break
            path.append(v)
            frames.append([mask2, stack2, g2, nn2, self.children(mask2, stack2, v), 0])
        return best_order, best_len


def exact_dft_order(
    graph: Any,
    root: int,
    *,
    max_expansions: int = 2_000_000,
    time_limit_s: float | None = None,
) -> VisitingOrder:
    """Cheapest depth-first visiting order, as in the paper (Sec. III-A-1), by branch and bound.

    The paper builds every depth-first tree (DFT) of the graph from the root, costs the walk
    that visits its nodes in DFS order (moving along shortest paths, Dijkstra) and keeps the
    cheapest (order ``SP``, length ``L_SP``). This search enumerates the same DFS orders: the
    next node is an unvisited neighbour of the deepest stack node that still has one. It
    prunes with

    * all-pairs shortest paths computed up front (``scipy.sparse.csgraph.dijkstra``);
    * an incumbent from a greedy DFS (nearest admissible node first);
    * a lower bound on the remaining cost: ``max(min_u d(last, u) + MST(U), sum_u nn(u))``
      over the unvisited set ``U``;
    * dominance: states with the same visited set, the same stack (nodes that still have
      unvisited neighbours) and the same last node keep only the cheapest partial walk.

    Parameters
    ----------
    graph : scipy.sparse.csr_matrix
        Symmetric ``(N, N)`` link lengths, m (RSS estimates; absent = no link); connected.
    root : int
        Index of the first sensor.
    max_expansions : int, optional
        Budget of search states expanded (default 2,000,000). The search is deterministic:
        the same graph and budget give the same order on any machine, at any load.
    time_limit_s : float or None, optional
        Opt-in wall-time limit, s (default ``None``: none). When it stops the search the
        order depends on the machine's speed and load, so it is not reproducible.

    Returns
    -------
    VisitingOrder
        The best DFS order found (always a DFS order, hence feasible), its planned length
        (m), ``method="exact-dft"``, ``proved_optimal=True`` iff the search finished within
        budget, and the number of states expanded.

    Raises
    ------
    ValueError
        For a bad graph (not square, symmetric, connected) or root out of range.

    Notes
    -----
    Exponential in the worst case, like the paper's search (77.8 s for 480 sensors there).
    Above 3000 nodes the all-pairs matrix is not built: the greedy DFS order is returned
    with ``proved_optimal=False``, ``expanded=0`` and ``stopped_by="size"``.
    """
    start = time.monotonic()
    g = as_graph(graph)
    n = g.shape[0]
    root = check_root(root, n)
    if max_expansions < 0 or (time_limit_s is not None
                              and not (time_limit_s >= 0 and math.isfinite(time_limit_s))):
        raise PlannerError("max_expansions and time_limit_s must be finite and >= 0")
    if n == 1:
        return VisitingOrder(np.array([root], dtype=np.int64), 0.0, "exact-dft", True, 0)
    adj = Adjacency.from_csr(g)
    nbrs = [adj.neighbours(u) for u in range(n)]
    if n > _EXACT_DENSE_MAX_N:
        weight = {(u, v): w for u in range(n) for v, w in
                  zip(nbrs[u], adj.weights[adj.indptr[u] : adj.indptr[u + 1]], strict=True)}
        order = _greedy_dfs(nbrs, root, lambda last, v: weight.get((last, v), INF))
        arr = np.asarray(order, dtype=np.int64)
        return VisitingOrder(arr, planned_length_csr(g, arr), "exact-dft", False, 0,
                             "size")
    dmat = dijkstra(g, directed=True)
    dist = dmat.tolist()
    order = _greedy_dfs(nbrs, root, lambda last, v: dist[last][v])
    length = math.fsum(dist[order[i]][order[i + 1]] for i in range(n - 1))
    masked = dmat + np.diag(np.full(n, np.inf))
    search = _ExactSearch(
        dist=dist,
        dmat=dmat,
        nbrs=nbrs,
        nbr_mask=[sum(1 << v for v in nb) for nb in nbrs],
        nn_dist=masked.min(axis=1).tolist(),
        deadline=None if time_limit_s is None else start + time_limit_s,
        max_expansions=max_expansions,
    )
    order, length = search.run(root, order, length)
    arr = np.asarray(order, dtype=np.int64)
    return VisitingOrder(arr, planned_length_csr(g, arr), "exact-dft", not search.stopped,
                         search.expanded, search.stopped_by)
