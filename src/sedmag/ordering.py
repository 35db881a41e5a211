"""Sensors' visiting order (paper Sec. III-A-1).

SEDMAG's drone knows the sensor graph ``G(V, E)``: vertices are sensors, an edge joins two
neighbouring sensors and weighs their RSS-estimated distance (m). Starting from the root (the
sensor closest to the drone), it visits every sensor once, moving between consecutive targets
along shortest paths of ``G``. The paper (Sec. III-A-1) enumerates every depth-first tree (DFT)
of ``G`` from the root, costs each by the length of the walk that visits its nodes in DFS
order, and keeps the cheapest. This module provides

* :func:`exact_dft_order`, that paper-faithful search, made practical by branch and bound with
  a budget of expanded states (exponential in the worst case, as in the paper; the budget
  is counted, not timed, so the result does not depend on the machine's load; an opt-in
  wall-time limit exists and makes the result machine-dependent);
* :func:`scalable_order`, an open travelling-salesman path from the root over the
  shortest-path metric of ``G``, followed by a repair that makes the order *feasible*, i.e.
  every sensor after the root is adjacent in ``G`` to an earlier one (so WSA can always
  start from a visited neighbour). Up to ``dense_max_n`` sensors (default 2,000) the path
  is LKH-3's (through ``elkai``) on the dense integer matrix of graph distances in
  millimetres, with a dummy node that fixes the root and frees the end; its seed comes from
  the caller's generator and its budget is counted in trials, so the order is reproducible.
  Beyond that, or with ``dense_max_n=0``, a sparse solver (nearest-neighbour start, 2-opt
  and Or-opt with candidate lists, iterated local search) that needs no ``N x N`` matrix,
  compiled with numba (:mod:`sedmag.ordering_kernels`); its pure-Python form stays here
  (:func:`_sparse_order_python`) as the reference the tests compare it with.

Definitions
-----------
visiting order
    A permutation of ``range(N)`` whose first entry is the root.
planned length (m)
    ``sum_k d(order[k], order[k+1])`` with ``d`` the shortest-path distance in ``G`` (Dijkstra
    on the estimated weights), exactly how the paper costs a DFT's visiting order.
feasible
    Every node after the first has an edge to at least one node earlier in the order. Every
    DFS order is feasible.
"""

from __future__ import annotations

import heapq
import math
import operator
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix, issparse
from scipy.sparse.csgraph import connected_components, dijkstra

from sedmag.core.errors import DeploymentError, PlannerError

__all__ = [
    "VisitingOrder",
    "planned_length",
    "is_feasible",
    "exact_dft_order",
    "scalable_order",
    "lkh_open_path",
    "visiting_order",
    "METHODS",
]

METHODS = ("exact-dft", "scalable")
"""Names accepted by :func:`visiting_order`."""

_INF = math.inf
_DENSE_MAX_N = 300  # up to this many nodes the scalable solver uses all-pairs distances
_RADIUS_FACTOR = 1.5  # first table radius, in median link lengths
_KICK_SPAN = 30  # a kick rearranges a window of this many consecutive path positions
_N_LANDMARKS = 12  # landmarks of the ALT lower bound (large graphs only)
_ACTIVE_LANDMARKS = 4  # landmarks used by one A* query's heuristic
_CHUNK_CELLS = 2_000_000  # cells of one dense Dijkstra chunk (16 MB of float64)
_MEMO_CAP = 1_000_000  # dominance-memo entries kept by the exact search
_LB_CACHE_CAP = 200_000  # cached MST lower bounds (per visited set) in the exact search
_MST_MAX_M = 64  # above this many unvisited nodes the exact search uses the cheap bound
_EXACT_DENSE_MAX_N = 3000  # above this the exact search only returns a greedy DFS order
_LKH_DENSE_MAX_N = 2000  # up to this many nodes scalable_order runs LKH-3 on a dense matrix
_LKH_MAX_TRIALS = 50  # LKH-3 trials of its one run (a counted budget: reproducible)


@dataclass(frozen=True)
class VisitingOrder:
    """A visiting order of the sensors and how it was obtained.

    Attributes
    ----------
    order : numpy.ndarray
        ``(N,)`` int64 node indices, ``order[0]`` is the root; a permutation of ``range(N)``.
    planned_length_m : float
        Planned length, m: sum of shortest-path distances in the graph between consecutive
        nodes of ``order`` (paper Sec. III-A-1).
    method : str
        ``"exact-dft"`` or ``"scalable"``.
    proved_optimal : bool
        ``True`` when the exact search finished within its budget, so ``order`` is the
        cheapest DFS order; always ``False`` for ``"scalable"``.
    expanded : int
        Search states expanded (exact), or improving local-search moves made (scalable,
        including moves inside iterated-local-search kicks that were later undone).
    stopped_by : str or None
        What ended an unfinished exact search: ``"expansions"`` (its budget; reproducible)
        or ``"time"`` (the opt-in wall-time limit; not reproducible), ``"size"`` (graph too
        large for the search: greedy DFS order); ``None`` otherwise.
    """

    order: np.ndarray
    planned_length_m: float
    method: str
    proved_optimal: bool
    expanded: int
    stopped_by: str | None = None


# --------------------------------------------------------------------------- validation


def _as_graph(graph: Any) -> csr_matrix:
    """Validate ``graph`` and return it as a canonical float64 CSR matrix.

    Parameters
    ----------
    graph : scipy sparse matrix/array or array_like
        Symmetric ``(N, N)`` link lengths, m; entry ``> 0`` is a link, absent/zero is none.

    Returns
    -------
    scipy.sparse.csr_matrix
        Float64 copy without explicit zeros, sorted indices.

    Raises
    ------
    DeploymentError
        (a :class:`ValueError`) if the matrix is not square, has negative or non-finite
        weights, is not symmetric, is empty, or is not connected.
    """
    if issparse(graph):
        g = csr_matrix(graph, dtype=np.float64, copy=True)
    else:
        arr = np.asarray(graph, dtype=np.float64)
        if arr.ndim != 2:
            raise DeploymentError(f"graph must be a 2-D (N, N) matrix, got shape {arr.shape}")
        g = csr_matrix(arr)
    n_rows, n_cols = g.shape
    if n_rows != n_cols:
        raise DeploymentError(f"graph must be square (N, N), got shape {g.shape}")
    if n_rows == 0:
        raise DeploymentError("graph has no nodes")
    g.eliminate_zeros()
    g.sum_duplicates()
    g.sort_indices()
    if not np.all(np.isfinite(g.data)):
        raise DeploymentError("graph weights must be finite (m)")
    if np.any(g.data < 0):
        raise DeploymentError("graph weights must be positive link lengths (m)")
    if g.diagonal().any():
        g.setdiag(0.0)
        g.eliminate_zeros()
    diff = abs(g - g.T)
    scale = float(g.data.max()) if g.nnz else 1.0
    if diff.nnz and float(diff.max()) > 1e-9 * scale:
        raise DeploymentError("graph must be symmetric (undirected links)")
    n_comp, _ = connected_components(g, directed=False)
    if n_comp != 1:
        raise DeploymentError(f"graph must be connected, it has {n_comp} components")
    return g


def _check_root(root: Any, n: int) -> int:
    """Return ``root`` as an int, raising :class:`PlannerError` unless ``0 <= root < n``."""
    if isinstance(root, bool) or not isinstance(root, int | np.integer):
        raise PlannerError(f"root must be an integer node index, got {root!r}")
    r = int(root)
    if not 0 <= r < n:
        raise PlannerError(f"root {r} is out of range for a graph of {n} nodes")
    return r


def _as_order(order: Any, n: int) -> np.ndarray:
    """Return ``order`` as a 1-D int64 array of node indices in ``range(n)``."""
    arr = np.asarray(order)
    if arr.ndim != 1 or (arr.size and not np.issubdtype(arr.dtype, np.integer)):
        raise PlannerError("order must be a 1-D sequence of integer node indices")
    arr = arr.astype(np.int64)
    if arr.size and (arr.min() < 0 or arr.max() >= n):
        raise PlannerError(f"order has node indices outside range(0, {n})")
    return arr


# --------------------------------------------------------------------------- public metrics


def planned_length(graph: Any, order: Sequence[int] | np.ndarray) -> float:
    """Planned length of a visiting order (paper Sec. III-A-1).

    Parameters
    ----------
    graph : scipy.sparse.csr_matrix
        Symmetric ``(N, N)`` link lengths, m (absent = no link); must be connected.
    order : sequence of int
        Node indices in visiting order (any sequence; a visiting order is a permutation).

    Returns
    -------
    float
        ``sum_k d(order[k], order[k+1])``, m, with ``d`` the exact shortest-path distance in
        ``graph``; 0 for fewer than two nodes.

    Notes
    -----
    Distances are computed with bounded Dijkstra searches (``limit`` doubled until every
    consecutive pair is resolved), so no ``N x N`` matrix is built for large graphs.
    """
    g = _as_graph(graph)
    arr = _as_order(order, g.shape[0])
    return _planned_length_csr(g, arr)


def _planned_length_csr(g: csr_matrix, order: np.ndarray) -> float:
    """Planned length (m) of ``order`` on a validated graph ``g``."""
    if order.size < 2:
        return 0.0
    src, dst = order[:-1], order[1:]
    dists = np.full(src.size, np.inf)
    dists[src == dst] = 0.0
    todo = np.flatnonzero(src != dst)
    limit = 2.0 * float(g.data.max())
    while todo.size:
        sources, inverse = np.unique(src[todo], return_inverse=True)
        chunk = max(1, _CHUNK_CELLS // g.shape[0])
        found = np.full(todo.size, np.inf)
        for start in range(0, sources.size, chunk):
            block = dijkstra(g, directed=True, indices=sources[start : start + chunk],
                             limit=limit)
            sel = (inverse >= start) & (inverse < start + chunk)
            found[sel] = block[inverse[sel] - start, dst[todo[sel]]]
        ok = np.isfinite(found)
        dists[todo[ok]] = found[ok]
        todo = todo[~ok]
        limit *= 4.0
    return math.fsum(dists.tolist())


def is_feasible(graph: Any, order: Sequence[int] | np.ndarray) -> bool:
    """Whether a visiting order is feasible.

    Parameters
    ----------
    graph : scipy.sparse.csr_matrix
        Symmetric ``(N, N)`` link lengths, m (absent = no link); must be connected.
    order : sequence of int
        Candidate visiting order.

    Returns
    -------
    bool
        ``True`` iff ``order`` is a permutation of ``range(N)`` and every node after the first
        has an edge to at least one node earlier in ``order`` (so the drone can always search
        for the next target from an already visited neighbour, paper Sec. III-A-2).
    """
    g = _as_graph(graph)
    n = g.shape[0]
    arr = np.asarray(order)
    if arr.ndim != 1 or arr.size != n or (n and not np.issubdtype(arr.dtype, np.integer)):
        return False
    arr = arr.astype(np.int64)
    if not np.array_equal(np.sort(arr), np.arange(n)):
        return False
    pos = np.empty(n, dtype=np.int64)
    pos[arr] = np.arange(n)
    coo = g.tocoo()
    earliest = np.full(n, n, dtype=np.int64)
    np.minimum.at(earliest, coo.row, pos[coo.col])
    rest = arr[1:]
    return bool(np.all(earliest[rest] < pos[rest]))


# --------------------------------------------------------------------------- graph helpers


@dataclass(frozen=True)
class _Adjacency:
    """CSR arrays of the graph as Python lists, for fast scalar access in pure Python."""

    n: int
    indptr: list[int]
    indices: list[int]
    weights: list[float]

    @classmethod
    def from_csr(cls, g: csr_matrix) -> _Adjacency:
        return cls(g.shape[0], g.indptr.tolist(), g.indices.tolist(), g.data.tolist())

    def neighbours(self, u: int) -> list[int]:
        return self.indices[self.indptr[u] : self.indptr[u + 1]]


def _dijkstra_to(
    adj: _Adjacency, src: int, dst: int, limit: float, cache: dict[int, float] | None = None
) -> tuple[float, dict[int, int]]:
    """Shortest-path distance from ``src`` to ``dst`` if it is below ``limit``.

    Parameters
    ----------
    adj : _Adjacency
        The graph.
    src, dst : int
        End nodes.
    limit : float
        Search radius, m: only distances strictly below it are found.
    cache : dict, optional
        If given, the exact distance from ``src`` to every settled node is stored in it
        (key ``min * n + max``).

    Returns
    -------
    distance : float
        ``d(src, dst)`` in m, or ``inf`` if it is ``>= limit``.
    parent : dict
        Shortest-path predecessor of every reached node (``src`` maps to ``-1``).
    """
    n, ip, ind, w = adj.n, adj.indptr, adj.indices, adj.weights
    best = {src: 0.0}
    parent = {src: -1}
    heap = [(0.0, src)]
    done: set[int] = set()
    while heap:
        du, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        if cache is not None:
            cache[src * n + u if src < u else u * n + src] = du
        if u == dst:
            return du, parent
        for k in range(ip[u], ip[u + 1]):
            v = ind[k]
            nd = du + w[k]
            if nd < limit and nd < best.get(v, _INF):
                best[v] = nd
                parent[v] = u
                heapq.heappush(heap, (nd, v))
    return _INF, parent


def _astar_to(
    adj: _Adjacency,
    src: int,
    dst: int,
    limit: float,
    landmarks: list[list[float]],
    cache: dict[int, float],
) -> float:
    """A* search for ``d(src, dst)`` with the landmark (ALT) lower bound as heuristic.

    Parameters
    ----------
    adj : _Adjacency
        The graph.
    src, dst : int
        End nodes.
    limit : float
        Only distances strictly below it (m) are found; partial paths whose lower bound
        reaches it are pruned.
    landmarks : list of list of float
        ``landmarks[v][l]`` is the shortest-path distance (m) from landmark ``l`` to ``v``;
        ``max_l |d(l, v) - d(l, dst)|`` is a consistent lower bound on ``d(v, dst)``.
    cache : dict
        Receives the exact distance from ``src`` of every settled node.

    Returns
    -------
    float
        ``d(src, dst)`` in m, or ``inf`` if it is ``>= limit``.
    """
    n, ip, ind, w = adj.n, adj.indptr, adj.indices, adj.weights
    target = landmarks[dst]
    # the few landmarks that bound this pair best ("active landmarks") give nearly the
    # whole heuristic at a fraction of the cost
    gaps = list(map(abs, map(operator.sub, landmarks[src], target)))
    active = sorted(range(len(gaps)), key=gaps.__getitem__)[-_ACTIVE_LANDMARKS:]
    target = [target[i] for i in active]
    best = {src: 0.0}
    heuristic: dict[int, float] = {}
    heap = [(0.0, 0.0, src)]
    done: set[int] = set()
    while heap:
        _, du, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        cache[src * n + u if src < u else u * n + src] = du
        if u == dst:
            return du
        for k in range(ip[u], ip[u + 1]):
            v = ind[k]
            nd = du + w[k]
            if nd < best.get(v, _INF):
                hv = heuristic.get(v)
                if hv is None:
                    lv = landmarks[v]
                    hv = max(map(abs, map(operator.sub, [lv[i] for i in active], target)))
                    heuristic[v] = hv
                if nd + hv < limit:
                    best[v] = nd
                    heapq.heappush(heap, (nd + hv, nd, v))
    return _INF


def _landmark_rows(g: csr_matrix, root: int, count: int) -> list[np.ndarray]:
    """Distances (m) from ``count`` landmarks to every node, one array per landmark.

    Landmarks are chosen by farthest-point traversal from ``root`` (each new one is the node
    farthest from those already chosen), which spreads them around the field's rim, where the
    ALT bound ``max_l |d(l, a) - d(l, b)|`` is tightest.
    """
    n = g.shape[0]
    rows = []
    nearest = dijkstra(g, directed=True, indices=root)
    for _ in range(min(count, n)):
        chosen = int(np.argmax(nearest))
        row = dijkstra(g, directed=True, indices=chosen)
        rows.append(row)
        np.minimum(nearest, row, out=nearest)
    return rows


def _landmark_table(g: csr_matrix, root: int, count: int) -> list[list[float]]:
    """:func:`_landmark_rows` as per-node lists (the pure-Python solver's form)."""
    return np.array(_landmark_rows(g, root, count)).T.tolist()


def _nearest_unvisited(
    adj: _Adjacency, src: int, visited: list[bool], cache: dict[int, float]
) -> tuple[int, float]:
    """Nearest unvisited node from ``src`` in the graph metric (Dijkstra until one is settled).

    Returns ``(node, distance_m)``, or ``(-1, inf)`` when every node is visited.
    """
    n, ip, ind, w = adj.n, adj.indptr, adj.indices, adj.weights
    best = {src: 0.0}
    heap = [(0.0, src)]
    done: set[int] = set()
    while heap:
        du, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        cache[src * n + u if src < u else u * n + src] = du
        if not visited[u]:
            return u, du
        for k in range(ip[u], ip[u + 1]):
            v = ind[k]
            nd = du + w[k]
            if nd < best.get(v, _INF):
                best[v] = nd
                heapq.heappush(heap, (nd, v))
    return -1, _INF


# --------------------------------------------------------------------------- distance oracle


class _DistanceOracle:
    """Exact shortest-path distances on demand, with a cache and known lower bounds.

    ``near[i]`` lists every node ``j`` with ``d(i, j) < radius[i]`` (sorted by distance), all
    cached; a pair missing from the cache is therefore at least ``max(radius)`` of its ends
    apart. :meth:`upto` answers "``d(a, b)`` if it is below ``bound``" and only runs a (bounded)
    Dijkstra when the known lower bound does not already settle the question.
    """

    def __init__(self, adj: _Adjacency, cache: dict[int, float], radius: list[float],
                 near: list[list[int]], landmarks: list[list[float]] | None) -> None:
        self.adj = adj
        self.n = adj.n
        self.cache = cache
        self.radius = radius
        self.near = near
        self.landmarks = landmarks
        self.lower: dict[int, float] = {}

    def __call__(self, a: int, b: int) -> float:
        """Exact ``d(a, b)``, m."""
        return self.upto(a, b, _INF)

    def upto(self, a: int, b: int, bound: float) -> float:
        """``d(a, b)`` in m if it is ``< bound``, else ``inf`` (or the exact value if known)."""
        key = a * self.n + b if a < b else b * self.n + a
        d = self.cache.get(key)
        if d is not None:
            return d
        if a == b:
            return 0.0
        lb = max(self.radius[a], self.radius[b], self.lower.get(key, 0.0))
        if bound <= lb:
            return _INF
        lms = self.landmarks
        if lms is None:
            d, _ = _dijkstra_to(self.adj, a, b, bound, self.cache)
            # every node closer to a than min(d, bound) is now cached
            self.radius[a] = max(self.radius[a], min(d, bound))
        else:
            if bound <= max(map(abs, map(operator.sub, lms[a], lms[b]))):
                return _INF
            d = _astar_to(self.adj, a, b, bound, lms, self.cache)
        if d == _INF:
            self.lower[key] = bound
        return d

    def path(self, a: int, b: int) -> list[int]:
        """Nodes of a shortest path from ``a`` to ``b`` (both included)."""
        _, parent = _dijkstra_to(self.adj, a, b, _INF, self.cache)
        out = [b]
        while out[-1] != a:
            out.append(parent[out[-1]])
        out.reverse()
        return out


def _build_oracle(g: csr_matrix, adj: _Adjacency, k: int, root: int) -> _DistanceOracle:
    """Distance tables: every node's neighbourhood up to a radius holding ``k`` other nodes.

    Small graphs (``N <= _DENSE_MAX_N``) get all pairs. Larger ones run scipy's Dijkstra in
    chunks of sources with a ``limit`` (m) that starts at the median link length and is
    doubled for the nodes that have fewer than ``k`` others within it; a chunk's dense output
    is at most ``_CHUNK_CELLS`` cells, so memory stays ``O(N k)`` overall.
    """
    n = g.shape[0]
    near: list[list[int]] = [[] for _ in range(n)]
    radius = [0.0] * n
    cache: dict[int, float] = {}
    limit = _INF if n <= _DENSE_MAX_N else _RADIUS_FACTOR * float(np.median(g.data))
    todo = np.arange(n)
    chunk = max(1, _CHUNK_CELLS // n)
    while todo.size:
        short: list[np.ndarray] = []
        for start in range(0, todo.size, chunk):
            sources = todo[start : start + chunk]
            block = dijkstra(g, directed=True, indices=sources, limit=limit)
            rows, cols = np.nonzero(np.isfinite(block))
            vals = block[rows, cols]
            order = np.lexsort((vals, rows))
            rows, cols, vals = rows[order], cols[order], vals[order]
            counts = np.bincount(rows, minlength=sources.size)
            ok = counts > min(k, n - 1)
            short.append(sources[~ok])
            bounds = np.concatenate(([0], np.cumsum(counts))).tolist()
            cols_l, vals_l = cols.tolist(), vals.tolist()
            for r in np.flatnonzero(ok).tolist():
                i = int(sources[r])
                lo, hi = bounds[r], bounds[r + 1]
                near[i] = cols_l[lo:hi]
                radius[i] = limit
                for j, d in zip(cols_l[lo:hi], vals_l[lo:hi], strict=True):
                    cache[i * n + j if i < j else j * n + i] = d
        todo = np.concatenate(short) if short else np.arange(0)
        limit *= 2.0
    for i in range(n):  # drop self (distance 0, first after sorting, or tied with 0-length)
        if i in near[i]:
            near[i].remove(i)
    landmarks = None if n <= _DENSE_MAX_N else _landmark_table(g, root, _N_LANDMARKS)
    return _DistanceOracle(adj, cache, radius, near, landmarks)


# --------------------------------------------------------------------------- scalable solver


def _nn_tour(oracle: _DistanceOracle, root: int) -> list[int]:
    """Greedy nearest-unvisited open tour from ``root`` in the graph metric."""
    n = oracle.n
    visited = [False] * n
    visited[root] = True
    tour = [root]
    cur = root
    for _ in range(n - 1):
        nxt = -1
        for j in oracle.near[cur]:
            if not visited[j]:
                nxt = j
                break
        if nxt < 0:
            nxt, _ = _nearest_unvisited(oracle.adj, cur, visited, oracle.cache)
        visited[nxt] = True
        tour.append(nxt)
        cur = nxt
    return tour


class _PathTour:
    """An open path with a fixed first node, improved by 2-opt and Or-opt moves.

    ``tour[0]`` (the root) never moves; the path end is free. ``pos[v]`` is ``v``'s index.
    """

    def __init__(self, tour: list[int], oracle: _DistanceOracle, cand: list[list[int]],
                 eps: float) -> None:
        self.tour = tour
        self.n = len(tour)
        self.pos = [0] * self.n
        for i, v in enumerate(tour):
            self.pos[v] = i
        self.d = oracle
        self.cand = cand
        self.eps = eps
        self.moves = 0
        self.length_m = self.length()  # kept up to date by every move and kick

    # -- helpers -------------------------------------------------------------------------

    def length(self) -> float:
        """Planned length of the path, m."""
        t, d = self.tour, self.d
        return math.fsum(d(t[i], t[i + 1]) for i in range(self.n - 1))

    def _reverse(self, lo: int, hi: int) -> None:
        """Reverse ``tour[lo..hi]`` (inclusive) in place."""
        t, pos = self.tour, self.pos
        t[lo : hi + 1] = t[lo : hi + 1][::-1]
        for k in range(lo, hi + 1):
            pos[t[k]] = k

    def _move_segment(self, s: int, e: int, q: int, reverse: bool) -> None:
        """Move ``tour[s..e]`` between ``tour[q]`` and ``tour[q+1]`` (``q`` outside it)."""
        t, pos = self.tour, self.pos
        seg = t[s : e + 1]
        if reverse:
            seg.reverse()
        if q > e:
            lo, hi = s, q
            new = t[e + 1 : q + 1] + seg
        else:
            lo, hi = q + 1, e
            new = seg + t[q + 1 : s]
        t[lo : hi + 1] = new
        for k in range(lo, hi + 1):
            pos[t[k]] = k

    # -- moves ---------------------------------------------------------------------------

    def _two_opt(self, a: int) -> list[int] | None:
        """Try an improving 2-opt move adding edge ``(a, c)`` for a candidate ``c``."""
        t, pos, n, d, eps = self.tour, self.pos, self.n, self.d, self.eps
        i = pos[a]
        # successor variant: (a, sa), (c, sc) -> (a, c), (sa, sc)
        if i + 1 < n:
            sa = t[i + 1]
            d_a = d(a, sa)
            for c in self.cand[a]:
                dac = d(c, a)
                if dac >= d_a - eps:
                    break
                j = pos[c]
                if j == i + 1 or j + 1 == i:
                    continue
                if j + 1 < n:
                    sc = t[j + 1]
                    d_c = d(c, sc)
                    new = d.upto(sa, sc, d_a + d_c - dac - eps)
                    if d_a + d_c - dac - new > eps:
                        lo, hi = (i + 1, j) if i < j else (j + 1, i)
                        self._reverse(lo, hi)
                        self.length_m -= d_a + d_c - dac - new
                        return [a, sa, c, sc]
                elif i < j:  # c is the path end: reverse the suffix after a
                    self._reverse(i + 1, j)
                    self.length_m -= d_a - dac
                    return [a, sa, c]
        # a is the path end and c earlier: reverse the suffix after c
        else:
            for c in self.cand[a]:
                j = pos[c]
                if j + 1 >= i:
                    continue
                sc = t[j + 1]
                gain = d(c, sc) - d(c, a)
                if gain > eps:
                    self._reverse(j + 1, i)
                    self.length_m -= gain
                    return [a, c, sc]
        # predecessor variant: (pa, a), (pc, c) -> (a, c), (pa, pc)
        if i >= 1:
            pa = t[i - 1]
            d_a = d(pa, a)
            for c in self.cand[a]:
                dac = d(c, a)
                if dac >= d_a - eps:
                    break
                j = pos[c]
                if j == 0 or j == i - 1 or j - 1 == i:
                    continue
                pc = t[j - 1]
                d_c = d(pc, c)
                new = d.upto(pa, pc, d_a + d_c - dac - eps)
                if d_a + d_c - dac - new > eps:
                    lo, hi = (i, j - 1) if i < j else (j, i - 1)
                    self._reverse(lo, hi)
                    self.length_m -= d_a + d_c - dac - new
                    return [a, pa, c, pc]
        return None

    def _or_opt(self, a: int) -> list[int] | None:
        """Try moving a segment of 1-3 nodes ending at ``a`` next to one of its candidates."""
        t, pos, n, d, eps = self.tour, self.pos, self.n, self.d, self.eps
        i = pos[a]
        spans = ((i, i), (i, i + 1), (i - 1, i), (i, i + 2), (i - 2, i))
        for s, e in spans:
            if s < 1 or e >= n:
                continue
            p, first, last = t[s - 1], t[s], t[e]
            if e + 1 < n:
                nx = t[e + 1]
                through = d(p, first) + d(last, nx)
                removed = through - d.upto(p, nx, through - eps)
            else:
                nx = -1
                removed = d(p, first)
            if removed <= eps:
                continue
            other = last if a == first else first
            for c in self.cand[a]:
                dac = d(c, a)
                if dac >= removed - eps:
                    break
                j = pos[c]
                if s <= j <= e:
                    continue
                # insert between c and its successor, a next to c
                if c != p:
                    if j + 1 < n:
                        sc = t[j + 1]
                        base = dac - d(c, sc)
                        add = base + d.upto(other, sc, removed - base - eps)
                    else:
                        sc = -1
                        add = dac
                    if removed - add > eps:
                        self._move_segment(s, e, j, reverse=(a != first))
                        self.length_m -= removed - add
                        return [p, nx, c, sc, first, last]
                # insert between c's predecessor and c, a next to c
                if j >= 1 and c != nx:
                    pc = t[j - 1]
                    base = dac - d(pc, c)
                    add = base + d.upto(pc, other, removed - base - eps)
                    if removed - add > eps:
                        self._move_segment(s, e, j - 1, reverse=(a != last))
                        self.length_m -= removed - add
                        return [p, nx, c, pc, first, last]
        return None

    def optimize(self, queue: deque[int]) -> None:
        """Apply improving moves until no node in ``queue`` (don't-look bits) has one."""
        in_queue = [False] * self.n
        for v in queue:
            in_queue[v] = True
        while queue:
            a = queue.popleft()
            in_queue[a] = False
            touched = self._two_opt(a) or self._or_opt(a)
            if touched is None:
                continue
            self.moves += 1
            for v in touched:
                if v >= 0 and not in_queue[v]:
                    in_queue[v] = True
                    queue.append(v)
            if not in_queue[a]:
                in_queue[a] = True
                queue.append(a)

    def kick(self, rng: np.random.Generator, span: int) -> list[int]:
        """Random local double bridge ``A B C D -> A C B D``; returns the touched nodes.

        ``B`` and ``C`` are consecutive segments within ``span`` positions of each other
        (``D`` may be empty, which also moves the path end).
        """
        n, t, d = self.n, self.tour, self.d
        span = min(span, n - 1)
        start = 1 + int(rng.integers(0, n - span)) if n - 1 > span else 1
        cuts = np.sort(rng.choice(np.arange(start, start + span + 1), size=3, replace=False))
        p1, p2, p3 = (int(x) for x in cuts)
        if p3 - p2 < 1 or p2 - p1 < 1:
            return []
        before = d(t[p1 - 1], t[p1]) + d(t[p2 - 1], t[p2])
        after = d(t[p1 - 1], t[p2]) + d(t[p3 - 1], t[p1])
        if p3 < n:
            before += d(t[p3 - 1], t[p3])
            after += d(t[p2 - 1], t[p3])
        touched = [t[p1 - 1], t[p1], t[p2 - 1], t[p2], t[p3 - 1]]
        if p3 < n:
            touched.append(t[p3])
        t[p1:p3] = t[p2:p3] + t[p1:p2]
        for k in range(p1, p3):
            self.pos[t[k]] = k
        self.length_m += after - before
        return touched


class _DensePaths:
    """All-pairs shortest paths of a small graph: distances (m) and predecessors, with the
    interface :func:`_make_feasible` needs (``n``, ``adj``, ``path``)."""

    def __init__(self, g: csr_matrix, adj: _Adjacency) -> None:
        self.adj = adj
        self.n = adj.n
        self.dist, self.pred = dijkstra(g, directed=True, return_predecessors=True)

    def path(self, a: int, b: int) -> list[int]:
        """Nodes of a shortest path from ``a`` to ``b`` (both included)."""
        out = [b]
        while out[-1] != a:
            out.append(int(self.pred[a, out[-1]]))
        out.reverse()
        return out


def lkh_open_path(weights: np.ndarray, root: int, *, seed: int, runs: int = 1,
                  max_trials: int | None = None, subgradient: bool = True) -> list[int]:
    """LKH-3's (``elkai``) open path over a dense integer matrix, from ``root``, free end.

    The usual dummy-node reduction: one extra node at distance 0 from ``root`` and
    ``max(weights) + 1`` from every other node, so every tour through it costs that constant
    once if it is adjacent to ``root`` and at least twice otherwise (a rotation of any such
    tour is cheaper); cutting the tour at the dummy gives a path that starts at ``root``.

    Parameters
    ----------
    weights : (N, N) symmetric non-negative integers (e.g. millimetres), N >= 2.
    root : first node of the path.
    seed : LKH's SEED (its only randomness).
    runs, max_trials : LKH's RUNS and MAX_TRIALS (LKH's default trials: N).
    subgradient : LKH's SUBGRADIENT (the Held-Karp ascent for its candidate sets); off is
        faster and slightly worse.

    Returns
    -------
    list of int, a permutation of ``range(N)`` starting at ``root``.
    """
    from elkai import _elkai  # the extension module: elkai's own wrapper has no SEED

    n = weights.shape[0]
    big = int(weights.max()) + 1
    rows = []
    for i in range(n):
        row = weights[i].tolist()
        row.append(0 if i == root else big)
        rows.append(" ".join(map(str, row)))
    rows.append(" ".join(str(0 if i == root else big) for i in range(n)) + " 0")
    problem = (f"TYPE : TSP\nDIMENSION : {n + 1}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
               f"EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n" + "\n".join(rows)
               + "\n")
    params = (f"RUNS = {int(runs)}\nSEED = {int(seed)}\nPROBLEM_FILE = :stdin:\n"
              + ("" if max_trials is None else f"MAX_TRIALS = {int(max_trials)}\n")
              + ("" if subgradient else "SUBGRADIENT = NO\n"))
    tour = [int(x) - 1 for x in _elkai.solve_problem(params, problem)]
    k = tour.index(n)
    path = tour[k + 1:] + tour[:k]
    if path[0] != root:
        path.reverse()
    if path[0] != root:  # the dummy sits between two other nodes: rotate (never longer)
        i = path.index(root)
        path = path[i:] + path[:i]
    return path


def _lkh_order(g: csr_matrix, root: int, rng: np.random.Generator) -> VisitingOrder:
    """:func:`scalable_order` on a small graph: LKH-3 over the dense metric, then repair."""
    adj = _Adjacency.from_csr(g)
    paths = _DensePaths(g, adj)
    weights = np.rint(paths.dist * 1000.0).astype(np.int64)  # millimetres
    seed = int(rng.integers(1, 2**31 - 1))
    tour = lkh_open_path(weights, root, seed=seed, max_trials=_LKH_MAX_TRIALS,
                         subgradient=False)
    order = _make_feasible(tour, paths)
    d = paths.dist
    length = math.fsum(float(d[a, b]) for a, b in zip(order[:-1], order[1:], strict=True))
    return VisitingOrder(np.asarray(order, dtype=np.int64), length, "scalable", False,
                         _LKH_MAX_TRIALS)


def _make_feasible(tour: list[int], oracle: _DistanceOracle | _DensePaths) -> list[int]:
    """Make an order feasible without lengthening it (paper's WSA needs a visited neighbour).

    Walk the order; when the next node has no earlier neighbour, first insert the unvisited
    intermediate nodes of a shortest path from the previous node (they lie on that path, so
    the planned length is unchanged), and drop their later duplicates (by the triangle
    inequality this cannot increase the length).
    """
    n = oracle.n
    adj = oracle.adj
    placed = [False] * n
    reached = [False] * n  # has a placed neighbour
    out: list[int] = []

    def place(v: int) -> None:
        placed[v] = True
        out.append(v)
        for u in adj.neighbours(v):
            reached[u] = True

    place(tour[0])
    for v in tour[1:]:
        if placed[v]:
            continue
        if not reached[v]:
            for u in oracle.path(out[-1], v)[1:-1]:
                if not placed[u]:
                    place(u)
        place(v)
    return out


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
    5. feasibility repair (:func:`_make_feasible`), which never lengthens the order.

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
    g = _as_graph(graph)
    n = g.shape[0]
    root = _check_root(root, n)
    if n == 1:
        return VisitingOrder(np.array([root], dtype=np.int64), 0.0, "scalable", False, 0)
    if n_candidates < 1:
        raise PlannerError(f"n_candidates must be >= 1, got {n_candidates}")
    if n <= dense_max_n:
        return _lkh_order(g, root, rng)
    return _sparse_order(g, root, rng, n_candidates, n_kicks)


def _sparse_order(g: csr_matrix, root: int, rng: np.random.Generator, n_candidates: int,
                  n_kicks: int | None) -> VisitingOrder:
    """The sparse solver, compiled (:mod:`sedmag.ordering_kernels`): the same moves as
    :func:`_sparse_order_python`, the pure-Python reference kept for tests."""
    from sedmag import ordering_kernels as ok

    n = g.shape[0]
    k = min(n_candidates, n - 1)
    limit0 = _INF if n <= _DENSE_MAX_N else _RADIUS_FACTOR * float(np.median(g.data))
    ip, ind = g.indptr.astype(np.int64), g.indices.astype(np.int64)
    ptr, cols, vals, passes, radius = ok.near_tables(ip, ind, g.data, min(k, n - 1), limit0)
    landmarks = None if n <= _DENSE_MAX_N else np.array(_landmark_rows(g, root, _N_LANDMARKS)).T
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
    cuts = _draw_kicks(rng, n, kicks) if n >= 5 and kicks > 0 else np.zeros((0, 3), np.int64)
    tour, _, moves = ok.improve(orc, tour, cand_ptr, cand_idx, eps, length, cuts)
    order = ok.make_feasible(orc, tour)
    length = math.fsum(ok.pair_distances(orc, order[:-1], order[1:]).tolist())
    return VisitingOrder(order.astype(np.int64), length, "scalable", False, int(moves))


def _draw_kicks(rng: np.random.Generator, n: int, kicks: int) -> np.ndarray:
    """The cut positions of ``kicks`` local double-bridge kicks, ``(kicks, 3)`` sorted:
    the draws :meth:`_PathTour.kick` makes, in the same order (they do not depend on
    the path, so they can be made up front)."""
    span = min(max(3, min(n - 1, _KICK_SPAN)), n - 1)
    out = np.empty((kicks, 3), dtype=np.int64)
    for r in range(kicks):
        start = 1 + int(rng.integers(0, n - span)) if n - 1 > span else 1
        out[r] = np.sort(rng.choice(np.arange(start, start + span + 1), size=3,
                                    replace=False))
    return out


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
    adj = _Adjacency.from_csr(g)
    k = min(n_candidates, n - 1)
    oracle = _build_oracle(g, adj, k, root)
    cand = [lst[:k] for lst in oracle.near]
    eps = 1e-9 * float(np.median(g.data))
    path = _PathTour(_nn_tour(oracle, root), oracle, cand, eps)
    path.optimize(deque(path.tour))
    kicks = _default_kicks(n) if n_kicks is None else int(n_kicks)
    if n >= 5 and kicks > 0:
        _iterated_local_search(path, rng, kicks)
    order = _make_feasible(path.tour, oracle)
    length = math.fsum(oracle(order[i], order[i + 1]) for i in range(n - 1))
    return VisitingOrder(np.asarray(order, dtype=np.int64), length, "scalable", False,
                         path.moves)


def _iterated_local_search(path: _PathTour, rng: np.random.Generator, kicks: int) -> None:
    """Kick-and-repair loop on ``path``, keeping the best path found (in place)."""
    span = max(3, min(path.n - 1, _KICK_SPAN))
    for _ in range(kicks):
        saved = path.tour[:], path.pos[:], path.length_m
        touched = path.kick(rng, span)
        if not touched:
            continue
        path.optimize(deque(touched))
        if path.length_m >= saved[2] - path.eps:
            path.tour, path.pos, path.length_m = saved


# --------------------------------------------------------------------------- exact DFT search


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
    g = _as_graph(graph)
    n = g.shape[0]
    root = _check_root(root, n)
    if max_expansions < 0 or (time_limit_s is not None
                              and not (time_limit_s >= 0 and math.isfinite(time_limit_s))):
        raise PlannerError("max_expansions and time_limit_s must be finite and >= 0")
    if n == 1:
        return VisitingOrder(np.array([root], dtype=np.int64), 0.0, "exact-dft", True, 0)
    adj = _Adjacency.from_csr(g)
    nbrs = [adj.neighbours(u) for u in range(n)]
    if n > _EXACT_DENSE_MAX_N:
        weight = {(u, v): w for u in range(n) for v, w in
                  zip(nbrs[u], adj.weights[adj.indptr[u] : adj.indptr[u + 1]], strict=True)}
        order = _greedy_dfs(nbrs, root, lambda last, v: weight.get((last, v), _INF))
        arr = np.asarray(order, dtype=np.int64)
        return VisitingOrder(arr, _planned_length_csr(g, arr), "exact-dft", False, 0,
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
    return VisitingOrder(arr, _planned_length_csr(g, arr), "exact-dft", not search.stopped,
                         search.expanded, search.stopped_by)


# --------------------------------------------------------------------------- dispatcher


def visiting_order(
    graph: Any,
    root: int,
    *,
    method: str = "scalable",
    rng: np.random.Generator,
    **options: Any,
) -> VisitingOrder:
    """Visiting order of the sensors by the chosen method (paper Sec. III-A-1).

    Parameters
    ----------
    graph : scipy.sparse.csr_matrix
        Symmetric ``(N, N)`` link lengths, m (absent = no link); connected.
    root : int
        Index of the first sensor.
    method : {"scalable", "exact-dft"}
        :func:`scalable_order` (default) or :func:`exact_dft_order`.
    rng : numpy.random.Generator
        Randomness for the scalable solver (the exact search does not use it).
    **options
        Keyword options of the chosen solver (e.g. ``time_limit_s`` for ``"exact-dft"``).

    Returns
    -------
    VisitingOrder

    Raises
    ------
    ValueError
        (:class:`~sedmag.core.errors.PlannerError`) for an unknown method, naming the valid ones.
    """
    if method == "scalable":
        return scalable_order(graph, root, rng=rng, **options)
    if method == "exact-dft":
        return exact_dft_order(graph, root, **options)
    raise PlannerError(f"unknown visiting-order method {method!r}; valid: {', '.join(METHODS)}")
