"""Compiled (numba) form of the sparse visiting-order solver's distances and its first tour.

The sparse solver (distance tables with a cache of exact graph distances, landmark (ALT)
lower bounds, A* on demand, nearest-neighbour start, 2-opt and Or-opt with candidate
lists and don't-look bits, iterated local search with local double-bridge kicks) was pure
Python: about 40 % of a 10,000-sensor SEDMAG mission. This module is the same algorithm,
move for move, compiled with numba (already the project's dependency for trilateration):
the pure-Python solver stays in :mod:`sedmag.planning.ordering.scalable` as the
reference, and the tests check that both return the same order on random graphs.

No well-kept compiled library fits this problem: LKH-3 (elkai), fast-tsp, OR-Tools and
PyVRP take a dense ``N x N`` matrix (800 MB at 10,000 sensors, 80 GB at 100,000) or a
Python callback per distance, while this metric (shortest paths of a sparse graph) is
computed on demand. Up to 2,000 sensors the order uses LKH-3 on the dense
matrix; this kernel is for the larger fields.

State shared by the functions (the "oracle" tuple ``orc``): the graph's CSR arrays
``(indptr, indices, weights)``, the distance ``cache`` and the known ``lower`` bounds
(numba typed dicts keyed ``min * n + max``), the table ``radius`` of each node (every
node closer than it is cached), the landmark distances ``lms`` (``(n, L)``; ``L = 0``:
none, small graphs) and scratch arrays of the searches (reset after each one). The local
search over the tour is in :mod:`sedmag.planning.ordering.tour_kernels`.
"""

from __future__ import annotations

import heapq
import math
from typing import Any

import numba
import numpy as np
from numba import types
from numba.typed import Dict

__all__ = ["new_oracle", "near_tables", "fill_tables", "nn_tour", "pair_distances",
           "shortest_path", "make_feasible"]

_INF = math.inf


_ACTIVE_LANDMARKS = 4  # as sedmag.planning.ordering.oracle._ACTIVE_LANDMARKS


jit = numba.njit(cache=True, nogil=True)


def new_oracle(indptr: np.ndarray, indices: np.ndarray, weights: np.ndarray,
               radius: np.ndarray, landmarks: np.ndarray | None) -> tuple[Any, ...]:
    """The oracle tuple for a graph of ``radius.shape[0]`` nodes (empty cache)."""
    n = radius.shape[0]
    cache = Dict.empty(key_type=types.int64, value_type=types.float64)
    lower = Dict.empty(key_type=types.int64, value_type=types.float64)
    lms = np.zeros((n, 0)) if landmarks is None else np.ascontiguousarray(landmarks, float)
    return (np.ascontiguousarray(indptr, np.int64), np.ascontiguousarray(indices, np.int64),
            np.ascontiguousarray(weights, np.float64), cache, lower,
            np.array(radius, dtype=np.float64), lms, np.full(n, _INF),
            np.zeros(n, dtype=np.bool_), np.full(n, np.nan), np.full(n, -1, dtype=np.int64))


@jit
def near_tables(ip: np.ndarray, ind: np.ndarray, w: np.ndarray, kk: int,
                limit0: float) -> tuple[np.ndarray, ...]:
    """Each node's distance table, as ``oracle.build_oracle`` makes it with
    scipy's Dijkstra in chunks, but one bounded search per node (no dense ``(chunk, N)``
    block, which made that build quadratic in N).

    Node ``i``'s table holds every node within ``limit0 * 2**p`` of it (scipy's
    ``limit``: distances ``<= limit``), for the least ``p`` at which it holds more than
    ``kk`` nodes, sorted by distance then index. Returns ``(ptr, cols, vals, passes,
    radius)``: rows in CSR form (self included), each node's ``p`` and final limit."""
    n = ip.shape[0] - 1
    best = np.full(n, _INF)
    done = np.zeros(n, dtype=np.bool_)
    cap = n * (kk + 8) + 16
    cols = np.empty(cap, dtype=np.int64)
    vals = np.empty(cap)
    ptr = np.zeros(n + 1, dtype=np.int64)
    passes = np.zeros(n, dtype=np.int64)
    radius = np.zeros(n)
    m = 0
    for i in range(n):
        limit = limit0
        p = 0
        while True:
            found = [i]
            best[i] = 0.0
            touched = [i]
            heap = [(0.0, i)]
            while heap:
                du, u = heapq.heappop(heap)
                if done[u]:
                    continue
                done[u] = True
                if u != i:
                    found.append(u)
                for k in range(ip[u], ip[u + 1]):
                    v = ind[k]
                    nd = du + w[k]
                    if nd <= limit and nd < best[v]:
                        if best[v] == _INF:
                            touched.append(v)
                        best[v] = nd
                        heapq.heappush(heap, (nd, v))
            count = len(found)
            nodes = np.empty(count, dtype=np.int64)
            dist = np.empty(count)
            for q in range(count):
                nodes[q] = found[q]
            nodes.sort()
            for q in range(count):
                dist[q] = best[nodes[q]]
            for v in touched:
                best[v] = _INF
                done[v] = False
            if count > kk:
                break
            limit *= 2.0
            p += 1
        by = np.argsort(dist, kind="mergesort")  # ties: the lower index first
        if m + count > cap:
            cap = 2 * cap + count
            cols = np.concatenate((cols[:m], np.empty(cap - m, dtype=np.int64)))
            vals = np.concatenate((vals[:m], np.empty(cap - m)))
        for q in range(count):
            cols[m + q] = nodes[by[q]]
            vals[m + q] = dist[by[q]]
        m += count
        ptr[i + 1] = m
        passes[i] = p
        radius[i] = limit
    return ptr, cols[:m].copy(), vals[:m].copy(), passes, radius


@jit
def fill_tables(orc: Any, ptr: np.ndarray, cols: np.ndarray, vals: np.ndarray,
                nodes: np.ndarray) -> None:
    """Cache every table entry, node by node in the order ``nodes`` (a later value of a
    pair overwrites an earlier one, as in ``_build_oracle``)."""
    cache = orc[3]
    n = ptr.shape[0] - 1
    for i in nodes:
        for q in range(ptr[i], ptr[i + 1]):
            cache[_key(i, cols[q], n)] = vals[q]


@jit
def _key(a: int, b: int, n: int) -> int:
    return a * n + b if a < b else b * n + a


@jit
def _dijkstra_to(orc: Any, src: int, dst: int, limit: float, track: bool) -> float:
    """``d(src, dst)`` if below ``limit``, else inf; caches every settled node's distance
    from ``src``; with ``track``, leaves shortest-path predecessors in ``orc[10]`` (the
    caller reads and resets them)."""
    ip, ind, w, cache = orc[0], orc[1], orc[2], orc[3]
    best, done, parent = orc[7], orc[8], orc[10]
    n = best.shape[0]
    touched = [src]
    best[src] = 0.0
    heap = [(0.0, src)]
    result = _INF
    while heap:
        du, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        cache[_key(src, u, n)] = du
        if u == dst:
            result = du
            break
        for k in range(ip[u], ip[u + 1]):
            v = ind[k]
            nd = du + w[k]
            if nd < limit and nd < best[v]:
                if best[v] == _INF:
                    touched.append(v)
                best[v] = nd
                if track:
                    parent[v] = u
                heapq.heappush(heap, (nd, v))
    for v in touched:
        best[v] = _INF
        done[v] = False
    return result


@jit
def _astar_to(orc: Any, src: int, dst: int, limit: float) -> float:
    """A* for ``d(src, dst)`` with the ALT bound of the few best landmarks
    (``oracle._astar_to``)."""
    ip, ind, w, cache = orc[0], orc[1], orc[2], orc[3]
    lms, best, done, heur = orc[6], orc[7], orc[8], orc[9]
    n = best.shape[0]
    nl = lms.shape[1]
    gaps = np.empty(nl)
    for j in range(nl):
        gaps[j] = abs(lms[src, j] - lms[dst, j])
    active = np.argsort(gaps, kind="mergesort")[max(0, nl - _ACTIVE_LANDMARKS):]
    target = np.empty(active.shape[0])
    for j in range(active.shape[0]):
        target[j] = lms[dst, active[j]]
    touched = [src]
    best[src] = 0.0
    heap = [(0.0, 0.0, src)]
    result = _INF
    while heap:
        _, du, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        cache[_key(src, u, n)] = du
        if u == dst:
            result = du
            break
        for k in range(ip[u], ip[u + 1]):
            v = ind[k]
            nd = du + w[k]
            if nd < best[v]:
                hv = heur[v]
                if np.isnan(hv):
                    hv = abs(lms[v, active[0]] - target[0])
                    for j in range(1, active.shape[0]):
                        g = abs(lms[v, active[j]] - target[j])
                        if g > hv:
                            hv = g
                    heur[v] = hv
                    touched.append(v)
                if nd + hv < limit:
                    best[v] = nd
                    heapq.heappush(heap, (nd + hv, nd, v))
    for v in touched:
        best[v] = _INF
        done[v] = False
        heur[v] = np.nan
    return result


@jit
def distance_upto(orc: Any, a: int, b: int, bound: float) -> float:
    """``d(a, b)`` if it is ``< bound``, else inf (or the exact value if known): the
    ``_DistanceOracle.upto`` of :mod:`sedmag.planning.ordering`."""
    cache, lower, radius, lms = orc[3], orc[4], orc[5], orc[6]
    n = radius.shape[0]
    key = _key(a, b, n)
    if key in cache:
        return cache[key]
    if a == b:
        return 0.0
    lb = max(radius[a], radius[b], lower.get(key, 0.0))
    if bound <= lb:
        return _INF
    nl = lms.shape[1]
    if nl == 0:
        d = _dijkstra_to(orc, a, b, bound, False)
        radius[a] = max(radius[a], min(d, bound))
    else:
        gap = 0.0
        for j in range(nl):
            g = abs(lms[a, j] - lms[b, j])
            if g > gap:
                gap = g
        if bound <= gap:
            return _INF
        d = _astar_to(orc, a, b, bound)
    if d == _INF:
        lower[key] = bound
    return d


@jit
def distance(orc: Any, a: int, b: int) -> float:
    return distance_upto(orc, a, b, _INF)


@jit
def pair_distances(orc: Any, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact ``d(a[i], b[i])`` (m), in order (each query may fill the cache)."""
    out = np.empty(a.shape[0])
    for i in range(a.shape[0]):
        out[i] = distance(orc, a[i], b[i])
    return out


@jit
def shortest_path(orc: Any, a: int, b: int) -> np.ndarray:
    """Nodes of a shortest path from ``a`` to ``b`` (both included)."""
    parent = orc[10]
    _dijkstra_to(orc, a, b, _INF, True)
    out = [b]
    while out[-1] != a:
        out.append(parent[out[-1]])
    parent[:] = -1
    m = len(out)
    path = np.empty(m, dtype=np.int64)
    for i in range(m):
        path[i] = out[m - 1 - i]
    return path


@jit
def make_feasible(orc: Any, tour: np.ndarray) -> np.ndarray:
    """``oracle.make_feasible``: insert the unplaced nodes of a shortest path
    before any node without an earlier neighbour, drop later duplicates."""
    ip, ind = orc[0], orc[1]
    n = tour.shape[0]
    placed = np.zeros(n, dtype=np.bool_)
    reached = np.zeros(n, dtype=np.bool_)
    out = np.empty(n, dtype=np.int64)
    m = 0
    for r in range(n):
        v = tour[r]
        if placed[v]:
            continue
        if r > 0 and not reached[v]:
            path = shortest_path(orc, out[m - 1], v)
            for q in range(1, path.shape[0] - 1):
                u = path[q]
                if not placed[u]:
                    placed[u] = True
                    out[m] = u
                    m += 1
                    for k in range(ip[u], ip[u + 1]):
                        reached[ind[k]] = True
        placed[v] = True
        out[m] = v
        m += 1
        for k in range(ip[v], ip[v + 1]):
            reached[ind[k]] = True
    return out[:m]


@jit
def _nearest_unvisited(orc: Any, src: int, visited: np.ndarray) -> int:
    ip, ind, w, cache = orc[0], orc[1], orc[2], orc[3]
    best, done = orc[7], orc[8]
    n = best.shape[0]
    touched = [src]
    best[src] = 0.0
    heap = [(0.0, src)]
    found = -1
    while heap:
        du, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        cache[_key(src, u, n)] = du
        if not visited[u]:
            found = u
            break
        for k in range(ip[u], ip[u + 1]):
            v = ind[k]
            nd = du + w[k]
            if nd < best[v]:
                if best[v] == _INF:
                    touched.append(v)
                best[v] = nd
                heapq.heappush(heap, (nd, v))
    for v in touched:
        best[v] = _INF
        done[v] = False
    return found


@jit
def nn_tour(orc: Any, near_ptr: np.ndarray, near_idx: np.ndarray, root: int) -> np.ndarray:
    """Greedy nearest-unvisited open tour from ``root`` (``oracle.nn_tour``)."""
    n = near_ptr.shape[0] - 1
    visited = np.zeros(n, dtype=np.bool_)
    visited[root] = True
    tour = np.empty(n, dtype=np.int64)
    tour[0] = root
    cur = root
    for step in range(1, n):
        nxt = -1
        for k in range(near_ptr[cur], near_ptr[cur + 1]):
            j = near_idx[k]
            if not visited[j]:
                nxt = j
                break
        if nxt < 0:
            nxt = _nearest_unvisited(orc, cur, visited)
        visited[nxt] = True
        tour[step] = nxt
        cur = nxt
    return tour
