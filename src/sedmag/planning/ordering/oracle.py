"""Graph distances for the scalable solver: Dijkstra and A* with landmark (ALT) lower
bounds, each node's table of its nearest nodes (the distance oracle), the dense all-pairs
form for small graphs, and the repair that makes a tour feasible.
"""

from __future__ import annotations

import heapq
import operator

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from sedmag.planning.ordering.common import CHUNK_CELLS, INF, Adjacency

DENSE_MAX_N = 300  # up to this many nodes the scalable solver uses all-pairs distances


RADIUS_FACTOR = 1.5  # first table radius, in median link lengths


N_LANDMARKS = 12  # landmarks of the ALT lower bound (large graphs only)


_ACTIVE_LANDMARKS = 4  # landmarks used by one A* query's heuristic


def _dijkstra_to(
    adj: Adjacency, src: int, dst: int, limit: float, cache: dict[int, float] | None = None
) -> tuple[float, dict[int, int]]:
    """Shortest-path distance from ``src`` to ``dst`` if it is below ``limit``.

    Parameters
    ----------
    adj : Adjacency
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
            if nd < limit and nd < best.get(v, INF):
                best[v] = nd
                parent[v] = u
                heapq.heappush(heap, (nd, v))
    return INF, parent


def _astar_to(
    adj: Adjacency,
    src: int,
    dst: int,
    limit: float,
    landmarks: list[list[float]],
    cache: dict[int, float],
) -> float:
    """A* search for ``d(src, dst)`` with the landmark (ALT) lower bound as heuristic.

    Parameters
    ----------
    adj : Adjacency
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
            if nd < best.get(v, INF):
                hv = heuristic.get(v)
                if hv is None:
                    lv = landmarks[v]
                    hv = max(map(abs, map(operator.sub, [lv[i] for i in active], target)))
                    heuristic[v] = hv
                if nd + hv < limit:
                    best[v] = nd
                    heapq.heappush(heap, (nd + hv, nd, v))
    return INF


def landmark_rows(g: csr_matrix, root: int, count: int) -> list[np.ndarray]:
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
    """:func:`landmark_rows` as per-node lists (the pure-Python solver's form)."""
    return np.array(landmark_rows(g, root, count)).T.tolist()


def _nearest_unvisited(
    adj: Adjacency, src: int, visited: list[bool], cache: dict[int, float]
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
            if nd < best.get(v, INF):
                best[v] = nd
                heapq.heappush(heap, (nd, v))
    return -1, INF


class DistanceOracle:
    """Exact shortest-path distances on demand, with a cache and known lower bounds.

    ``near[i]`` lists every node ``j`` with ``d(i, j) < radius[i]`` (sorted by distance), all
    cached; a pair missing from the cache is therefore at least ``max(radius)`` of its ends
    apart. :meth:`upto` answers "``d(a, b)`` if it is below ``bound``" and only runs a (bounded)
    Dijkstra when the known lower bound does not already settle the question.
    """

    def __init__(self, adj: Adjacency, cache: dict[int, float], radius: list[float],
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
        return self.upto(a, b, INF)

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
            return INF
        lms = self.landmarks
        if lms is None:
            d, _ = _dijkstra_to(self.adj, a, b, bound, self.cache)
            # every node closer to a than min(d, bound) is now cached
            self.radius[a] = max(self.radius[a], min(d, bound))
        else:
            if bound <= max(map(abs, map(operator.sub, lms[a], lms[b]))):
                return INF
            d = _astar_to(self.adj, a, b, bound, lms, self.cache)
        if d == INF:
            self.lower[key] = bound
        return d

    def path(self, a: int, b: int) -> list[int]:
        """Nodes of a shortest path from ``a`` to ``b`` (both included)."""
        _, parent = _dijkstra_to(self.adj, a, b, INF, self.cache)
        out = [b]
        while out[-1] != a:
            out.append(parent[out[-1]])
        out.reverse()
        return out


def build_oracle(g: csr_matrix, adj: Adjacency, k: int, root: int) -> DistanceOracle:
    """Distance tables: every node's neighbourhood up to a radius holding ``k`` other nodes.

    Small graphs (``N <= DENSE_MAX_N``) get all pairs. Larger ones run scipy's Dijkstra in
    chunks of sources with a ``limit`` (m) that starts at the median link length and is
    doubled for the nodes that have fewer than ``k`` others within it; a chunk's dense output
    is at most ``CHUNK_CELLS`` cells, so memory stays ``O(N k)`` overall.
    """
    n = g.shape[0]
    near: list[list[int]] = [[] for _ in range(n)]
    radius = [0.0] * n
    cache: dict[int, float] = {}
    limit = INF if n <= DENSE_MAX_N else RADIUS_FACTOR * float(np.median(g.data))
    todo = np.arange(n)
    chunk = max(1, CHUNK_CELLS // n)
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
    landmarks = None if n <= DENSE_MAX_N else _landmark_table(g, root, N_LANDMARKS)
    return DistanceOracle(adj, cache, radius, near, landmarks)


def nn_tour(oracle: DistanceOracle, root: int) -> list[int]:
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


class DensePaths:
    """All-pairs shortest paths of a small graph: distances (m) and predecessors, with the
    interface :func:`make_feasible` needs (``n``, ``adj``, ``path``)."""

    def __init__(self, g: csr_matrix, adj: Adjacency) -> None:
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


def make_feasible(tour: list[int], oracle: DistanceOracle | DensePaths) -> list[int]:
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
