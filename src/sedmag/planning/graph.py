"""Hinge sensors and graph reduction (paper Sec. III-B-2).

The sensor graph ``G(V, E)`` is the neighbour graph of the Hello phase: a symmetric CSR
matrix whose stored entries are links (the weights, RSS-estimated lengths in m, are not
used here). Functions take the graph first and keyword options (NetworkX style).

Hinge detection (Sec. III-B-2-b)
--------------------------------
Sensor ``v`` builds, from its 2-hop information alone, the subgraph ``G_v`` of its 1-hop
neighbours and their mutual links, *without* ``v``. If ``G_v`` is connected (algebraic
connectivity ``lambda2(L(G_v)) > 0``) ``v`` is *non-hinge*: every pair of its neighbours
stays connected without it, so ``v`` is not a cut vertex of ``G``. Otherwise it is *hinge*
(it may still be a global non-cut vertex: the test is one-sided, like the paper says).
Degree 0 and 1 sensors have connected (empty or single-node) neighbourhoods: non-hinge.

Both methods share one workhorse, the triangle list of ``G``: an edge ``(a, b)`` of
``G_v`` is exactly a triangle ``(v, a, b)`` of ``G``. Triangles are listed by the
degree-ordered "forward" algorithm, fully vectorized (wedges at each node's higher-ranked
neighbours, closed by a binary search in the CSR key array). Then

* ``method="components"`` (default, exact): the local graphs of all sensors are one big
  graph on the CSR slots ``(v, a)``; ``scipy.sparse.csgraph.connected_components`` labels
  it once and ``v`` is non-hinge iff all its slots share one label;
* ``method="eigvalsh"`` (the paper's test, literally): the small Laplacians, batched by
  size, go to ``numpy.linalg.eigvalsh``; non-hinge iff ``lambda2 > tol``.

They agree (``lambda2 > 0`` iff connected; a connected graph on at most ``m`` nodes has
``lambda2 >= 4 / (m * diam) > 4 / m^2``, far above the default ``tol=1e-8``).

Graph reduction (Sec. III-B-2-c)
--------------------------------
Hinge sensors start *fixed*. Non-hinge sensors are examined by increasing degree (ties by
index). One is *removable* iff it is not fixed and has at least two 1-hop neighbours that
are still in the graph. On removal: with no fixed neighbour its 3 highest-degree
neighbours become fixed; with 1 or 2 fixed neighbours, 2 or 1 of its highest-degree
non-fixed (and not removed) neighbours become fixed. Every removed sensor therefore keeps
at least two kept neighbours, around which the drone beacons.

The sequential rule can disconnect the kept graph: two non-hinge sensors can each be the
other's detour (see ``tests/test_graph.py``). **Repair** (our addition): if the kept graph
is disconnected, one multi-source Dijkstra from its largest component, where entering a
removed sensor costs 1 and a kept one ~0, finds for every other component a path through
the fewest removed sensors; those sensors are restored (kept). The result is connected
whenever ``G`` is.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

__all__ = ["hinge_sensors", "local_algebraic_connectivity", "reduce_graph", "graph_reduction",
           "GraphReduction", "articulation_points"]

_METHODS = ("components", "eigvalsh")


def _structure(links: csr_matrix) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """(n, indptr, indices, rev) of the symmetric graph with sorted rows, no self loops.

    ``rev[s]`` is the CSR slot of the reverse of the edge in slot ``s``.
    """
    g = csr_matrix(links, copy=True)
    if g.ndim != 2 or g.shape[0] != g.shape[1]:
        raise ValueError(f"links must be a square matrix, got shape {g.shape}")
    g.setdiag(0)
    g.eliminate_zeros()
    g.sort_indices()
    n, nnz = g.shape[0], g.nnz
    # the transpose of a matrix holding slot numbers holds the reverse slots
    numbered = csr_matrix((np.arange(1, nnz + 1, dtype=np.float64), g.indices, g.indptr),
                          shape=(n, n))
    t = numbered.T.tocsr()
    t.sort_indices()
    if not (np.array_equal(t.indptr, g.indptr) and np.array_equal(t.indices, g.indices)):
        raise ValueError("links must be symmetric (an undirected neighbour graph)")
    rev = t.data.astype(np.int64) - 1
    return n, g.indptr.astype(np.int64), g.indices.astype(np.int64), rev


def _index_dtype(n: int, nnz: int) -> Any:
    """int32 when node and slot numbers fit (half the memory traffic), else int64."""
    return np.int32 if max(n, nnz) < 2**31 - 1 else np.int64


def _triangles(n: int, indptr: np.ndarray, indices: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every triangle once, as CSR slots ``(s_uv, s_uw, s_vw)``.

    Degree-ordered
    forward algorithm: each triangle is found at its lowest-ranked vertex ``u`` as the wedge
    ``v - u - w`` of two higher-ranked neighbours, closed iff ``(v, w)`` is an edge (binary
    search in the globally sorted keys ``row * n + col``). O(sum of out-degree^2) memory.
    """
    it = _index_dtype(n, indices.shape[0])
    ip, ind = indptr.astype(it), indices.astype(it)
    deg = np.diff(ip)
    rows = np.repeat(np.arange(n, dtype=it), deg)
    keys = rows.astype(np.int64) * n + ind  # globally sorted: rows ascend, columns too
    rank = np.empty(n, dtype=it)
    rank[np.lexsort((np.arange(n), deg))] = np.arange(n, dtype=it)
    out_slots = np.flatnonzero(rank[ind] > rank[rows]).astype(it)
    out_deg = np.bincount(rows[out_slots], minlength=n).astype(it)
    out_start = (np.cumsum(out_deg) - out_deg).astype(it)
    # wedge (p, q), p < q, of each row's out-list: repeat p once per later q
    pos_in_row = np.arange(out_slots.shape[0], dtype=it) - np.repeat(out_start, out_deg)
    later = np.repeat(out_deg, out_deg) - 1 - pos_in_row
    total = int(later.sum(dtype=np.int64))
    if total == 0:
        empty = np.zeros(0, dtype=it)
        return empty, empty, empty
    first = np.repeat(np.arange(out_slots.shape[0], dtype=it), later)
    wt = it if total < 2**31 - 1 else np.int64
    block = np.repeat((np.cumsum(later, dtype=np.int64) - later).astype(wt), later)
    second = np.arange(total, dtype=wt)
    second -= block
    second += first
    second += 1
    second = second.astype(it, copy=False)
    a = out_slots[first]
    b = out_slots[second]
    query = ind[a].astype(np.int64) * n + ind[b]
    pos = np.minimum(np.searchsorted(keys, query), keys.shape[0] - 1).astype(it)
    closed = keys[pos] == query
    return a[closed], b[closed], pos[closed]


def _local_edges(n: int, indptr: np.ndarray, indices: np.ndarray, rev: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Edges of every local graph ``G_v`` as pairs of CSR slots of the same row ``v``."""
    uv, uw, vw = _triangles(n, indptr, indices)
    rev = rev.astype(uv.dtype, copy=False)
    first = np.concatenate([uv, rev[uv], rev[uw]])
    second = np.concatenate([uw, vw, rev[vw]])
    return first, second


def _connected_by_components(n: int, indptr: np.ndarray, indices: np.ndarray,
                             rev: np.ndarray) -> np.ndarray:
    nnz = indices.shape[0]
    first, second = _local_edges(n, indptr, indices, rev)
    local = coo_matrix((np.ones(first.shape[0], dtype=np.int8), (first, second)),
                       shape=(nnz, nnz)).tocsr()
    _, labels = connected_components(local, directed=False)
    deg = np.diff(indptr)
    ok = np.ones(n, dtype=bool)
    has = deg > 0
    if nnz:
        starts = indptr[:-1][has]
        lo = np.minimum.reduceat(labels, starts)
        hi = np.maximum.reduceat(labels, starts)
        ok[has] = lo == hi
    return ok


@numba.njit(cache=True, nogil=True)
def _connected_kernel(indptr: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Per sensor ``v``: is ``G_v`` (its neighbours and their mutual links) connected?

    A breadth-first search over ``v``'s neighbours, one sensor at a time, that stops as
    soon as it has reached them all (in a dense neighbourhood, after scanning a few
    neighbours' lists): at most O(sum of degree^2) time like the triangle listing of
    :func:`_connected_by_components` (the vectorized reference, kept for tests), and
    O(max degree) memory instead of arrays over every triangle of the graph (1.4 GB at
    30,000 sensors of the default grown layout)."""
    n = indptr.shape[0] - 1
    ok = np.ones(n, dtype=np.bool_)
    local = np.full(n, -1, dtype=np.int64)
    width = 1
    for v in range(n):
        width = max(width, indptr[v + 1] - indptr[v])
    seen = np.zeros(width, dtype=np.bool_)
    queue = np.empty(width, dtype=np.int64)
    for v in range(n):
        lo, hi = indptr[v], indptr[v + 1]
        d = hi - lo
        if d <= 1:
            continue
        for a in range(d):
            local[indices[lo + a]] = a
            seen[a] = False
        seen[0] = True
        queue[0] = 0
        head, tail = 0, 1
        while head < tail and tail < d:
            u = indices[lo + queue[head]]
            head += 1
            for k in range(indptr[u], indptr[u + 1]):
                b = local[indices[k]]
                if b >= 0 and not seen[b]:
                    seen[b] = True
                    queue[tail] = b
                    tail += 1
        ok[v] = tail == d
        for a in range(d):
            local[indices[lo + a]] = -1
    return ok


def _lambda2(n: int, indptr: np.ndarray, indices: np.ndarray, rev: np.ndarray) -> np.ndarray:
    """lambda2 of every local Laplacian; +inf for degree 0 or 1 (connected by convention)."""
    deg = np.diff(indptr)
    first, second = _local_edges(n, indptr, indices, rev)
    rows = np.repeat(np.arange(n, dtype=np.int64), deg)
    owner = rows[first]
    li = first - indptr[owner]
    lj = second - indptr[owner]
    out = np.full(n, np.inf)
    order = np.argsort(owner, kind="stable")
    owner, li, lj = owner[order], li[order], lj[order]
    for m in np.unique(deg[deg >= 2]).tolist():
        nodes = np.flatnonzero(deg == m)
        slot = np.full(n, -1, dtype=np.int64)
        slot[nodes] = np.arange(nodes.shape[0])
        sel = slot[owner] >= 0
        b = slot[owner[sel]]
        lap = np.zeros((nodes.shape[0], m, m))
        lap[b, li[sel], lj[sel]] = -1.0
        lap[b, lj[sel], li[sel]] = -1.0
        diag = np.arange(m)
        lap[:, diag, diag] = -lap.sum(axis=2)
        out[nodes] = np.linalg.eigvalsh(lap)[:, 1]
    return out


def local_algebraic_connectivity(links: csr_matrix) -> np.ndarray:
    """Algebraic connectivity (lambda2) of each sensor's neighbourhood subgraph ``G_v``.

    Parameters
    ----------
    links : scipy.sparse.csr_matrix
        Symmetric ``(N, N)`` neighbour graph (stored entries are links).

    Returns
    -------
    numpy.ndarray
        ``(N,)`` second-smallest eigenvalue of ``L(G_v) = D(G_v) - A(G_v)`` (paper
        Sec. III-B-2-b); ``inf`` for sensors with fewer than 2 neighbours.
    """
    return _lambda2(*_structure(links))


def hinge_sensors(links: csr_matrix, *, method: str = "components",
                  tol: float = 1e-8) -> np.ndarray:
    """Which sensors judge themselves *hinge* from 2-hop information (paper Sec. III-B-2-b).

    Parameters
    ----------
    links : scipy.sparse.csr_matrix
        Symmetric ``(N, N)`` neighbour graph (stored entries are links; weights unused).
    method : {"components", "eigvalsh"}, optional
        Exact connectivity of ``G_v`` by connected components (default) or the paper's
        ``lambda2(G_v) > tol`` by batched dense ``numpy.linalg.eigvalsh``. Same answers.
    tol : float, optional
        Threshold on lambda2 for ``method="eigvalsh"``.

    Returns
    -------
    numpy.ndarray
        ``(N,)`` bool, True where the neighbourhood without the sensor is disconnected.
        A False (non-hinge) entry implies the sensor is not a cut vertex of ``links``.

    Raises
    ------
    ValueError
        For a non-square or asymmetric matrix, or an unknown method.

    Examples
    --------
    >>> from scipy.sparse import csr_matrix
    >>> path = csr_matrix(([1, 1, 1, 1], ([0, 1, 1, 2], [1, 0, 2, 1])), shape=(3, 3))
    >>> hinge_sensors(path).tolist()
    [False, True, False]

    Notes
    -----
    Triangle listing costs O(sum over v of outdeg(v)^2) time and memory with a degree
    ordering; at the paper's density (mean degree ~22) 100,000 sensors take ~1 s.
    """
    if method not in _METHODS:
        raise ValueError(f"unknown method {method!r}; use one of {', '.join(_METHODS)}")
    structure = _structure(links)
    if method == "components":
        return ~_connected_kernel(structure[1], structure[2])
    return ~(_lambda2(*structure) > tol)


def articulation_points(links: csr_matrix) -> np.ndarray:
    """Global cut vertices of ``links`` (rustworkx), as an ``(N,)`` bool mask.

    The reference for the one-sided local test of :func:`hinge_sensors`.
    """
    import rustworkx as rx

    n, indptr, indices, _ = _structure(links)
    rows = np.repeat(np.arange(n), np.diff(indptr))
    upper = rows < indices
    g = rx.PyGraph(multigraph=False)
    g.add_nodes_from(range(n))
    g.add_edges_from_no_data(list(zip(rows[upper].tolist(), indices[upper].tolist(),
                                      strict=True)))
    mask = np.zeros(n, dtype=bool)
    mask[list(rx.articulation_points(g))] = True
    return mask


@dataclass(frozen=True, eq=False)
class GraphReduction:
    """Outcome of :func:`graph_reduction`.

    Attributes
    ----------
    fixed : (N,) bool, the sensors the drone visits (kept in the reduced graph).
    hinge : (N,) bool, the local hinge verdicts the reduction started from.
    removal_order : indices of the removed sensors, in the order the rule removed them
        (restored sensors excluded).
    restored : indices of sensors the paper's rule removed and the repair put back.
    paper_components : connected components of the kept graph after the paper's rule alone.
    """

    fixed: np.ndarray
    hinge: np.ndarray
    removal_order: np.ndarray
    restored: np.ndarray
    paper_components: int

    @property
    def removed(self) -> np.ndarray:
        """(N,) bool, the sensors left out of the drone's visiting order."""
        return ~self.fixed


def _paper_rule(n: int, indptr: np.ndarray, indices: np.ndarray,
                hinge: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The paper's sequential removal rule, compiled (:func:`_paper_rule_kernel`): the
    same visits in the same order as :func:`_paper_rule_reference` (tested), without a
    Python loop over every sensor (about 1.2 s at 100,000 sensors of mean degree 24)."""
    deg = np.diff(indptr).astype(np.int64)
    order = np.lexsort((np.arange(n), deg))
    order = np.ascontiguousarray(order[~hinge[order]], dtype=np.int64)
    return _paper_rule_kernel(order, np.ascontiguousarray(indptr, dtype=np.int64),
                              np.ascontiguousarray(indices, dtype=np.int64), deg,
                              hinge.astype(np.bool_))


@numba.njit(cache=True, nogil=True)
def _paper_rule_kernel(order: np.ndarray, indptr: np.ndarray, indices: np.ndarray,
                       deg: np.ndarray, fixed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_paper_rule_reference` over the non-hinge sensors ``order`` (by increasing
    degree, ties by index); ``fixed`` starts as the hinge verdicts and is updated in
    place. Each sensor's neighbours are taken by decreasing degree, ties by index."""
    n = indptr.shape[0] - 1
    removed = np.zeros(n, dtype=np.bool_)
    removal = np.empty(order.shape[0], dtype=np.int64)
    count = 0
    width = 1
    for v in range(n):
        width = max(width, indptr[v + 1] - indptr[v])
    live = np.empty(width, dtype=np.int64)
    key = np.empty(width, dtype=np.int64)
    for v in order:
        if fixed[v] or deg[v] < 2:
            continue
        k = 0
        for j in range(indptr[v], indptr[v + 1]):
            u = indices[j]
            if not removed[u]:
                live[k] = u
                key[k] = -deg[u] * n + u  # distinct: decreasing degree, then index
                k += 1
        if k < 2:
            continue
        removed[v] = True
        removal[count] = v
        count += 1
        want = 3
        for j in range(k):
            want -= fixed[live[j]]
        if want <= 0:
            continue
        by = np.argsort(key[:k])
        for j in range(k):
            u = live[by[j]]
            if not fixed[u]:
                fixed[u] = True
                want -= 1
                if want == 0:
                    break
    return removed, removal[:count]


def _paper_rule_reference(n: int, indptr: np.ndarray, indices: np.ndarray,
                          hinge: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """The paper's rule as a Python loop (the reference of :func:`_paper_rule`)."""
    deg = np.diff(indptr)
    deg_l = deg.tolist()
    fixed = hinge.tolist()
    removed = [False] * n
    # neighbours by decreasing degree, ties by index: the order "highest degree" picks
    nb_sorted = np.lexsort((indices, -deg[indices], np.repeat(np.arange(n), deg)))
    adj = indices[nb_sorted].tolist()
    ptr = indptr.tolist()
    order = np.lexsort((np.arange(n), deg))
    removal: list[int] = []
    for v in order[~hinge[order]].tolist():
        if fixed[v] or deg_l[v] < 2:
            continue
        live = [u for u in adj[ptr[v]:ptr[v + 1]] if not removed[u]]
        if len(live) < 2:
            continue
        removed[v] = True
        removal.append(v)
        want = 3 - sum([fixed[u] for u in live])
        if want <= 0:
            continue
        for u in live:
            if not fixed[u]:
                fixed[u] = True
                want -= 1
                if want == 0:
                    break
    return np.asarray(removed, dtype=bool), removal


def _kept_components(n: int, indptr: np.ndarray, indices: np.ndarray,
                     kept: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of the subgraph induced by ``kept`` (labels per kept node)."""
    g = csr_matrix((np.ones(indices.shape[0], dtype=np.int8), indices, indptr), shape=(n, n))
    idx = np.flatnonzero(kept)
    if idx.size == 0:
        return 0, np.zeros(0, dtype=np.int32)
    count, labels = connected_components(g[idx][:, idx], directed=False)
    return int(count), labels


def _repair(n: int, indptr: np.ndarray, indices: np.ndarray,
            removed: np.ndarray) -> tuple[np.ndarray, int]:
    """Restore removed sensors until the kept graph is connected; returns (restored, k)."""
    kept = ~removed
    count, labels = _kept_components(n, indptr, indices, kept)
    if count <= 1:
        return np.zeros(0, dtype=np.int64), count
    kept_idx = np.flatnonzero(kept)
    main = int(np.argmax(np.bincount(labels)))
    cost = np.where(removed[indices], 1.0, 1e-6)
    w = csr_matrix((cost, indices, indptr), shape=(n, n))
    dist, pred, _ = dijkstra(w, directed=True, indices=kept_idx[labels == main], min_only=True,
                          return_predecessors=True)
    restored: set[int] = set()
    for c in range(count):
        if c == main:
            continue
        members = kept_idx[labels == c]
        node = int(members[np.argmin(dist[members])])
        if not np.isfinite(dist[node]):
            continue  # G itself is disconnected here: nothing to repair with
        while pred[node] >= 0:
            node = int(pred[node])
            if removed[node]:
                restored.add(node)
    return np.asarray(sorted(restored), dtype=np.int64), count


def graph_reduction(links: csr_matrix, *, hinge: np.ndarray | None = None,
                    repair: bool = True) -> GraphReduction:
    """The paper's graph reduction by non-hinge sensor removal, with a connectivity repair.

    Parameters
    ----------
    links : scipy.sparse.csr_matrix
        Symmetric ``(N, N)`` neighbour graph (stored entries are links).
    hinge : numpy.ndarray, optional
        ``(N,)`` hinge verdicts; default :func:`hinge_sensors` of ``links``.
    repair : bool, optional
        Restore removed sensors until the kept graph is connected (default True; False
        gives the paper's rule alone).

    Returns
    -------
    GraphReduction

    Notes
    -----
    Rules: see the module docstring (paper Sec. III-B-2-c, steps 1-3). "Highest degree"
    is the degree in ``links``, ties broken by lower index; "two 1-hop neighbours" counts
    neighbours not yet removed. The sequential pass is O(sum of degrees); the repair is
    one multi-source Dijkstra, O(E log N).
    """
    n, indptr, indices, _ = _structure(links)
    if hinge is None:
        hinge = ~_connected_kernel(indptr, indices)
    hinge = np.asarray(hinge, dtype=bool)
    if hinge.shape != (n,):
        raise ValueError(f"hinge must have shape ({n},), got {hinge.shape}")
    removed, removal = _paper_rule(n, indptr, indices, hinge)
    restored = np.zeros(0, dtype=np.int64)
    components = 1
    if repair:
        restored, components = _repair(n, indptr, indices, removed)
        removed[restored] = False
    elif n:
        components = _kept_components(n, indptr, indices, ~removed)[0]
    order = np.asarray(removal, dtype=np.int64)
    order = order[removed[order]] if order.size else order
    return GraphReduction(fixed=~removed, hinge=hinge, removal_order=order, restored=restored,
                          paper_components=int(components))


def reduce_graph(links: csr_matrix, *, repair: bool = True) -> np.ndarray:
    """Sensors kept after graph reduction (paper Sec. III-B-2-c), as an ``(N,)`` bool mask.

    Shorthand for ``graph_reduction(links, repair=repair).fixed``; see
    :func:`graph_reduction`.
    """
    return graph_reduction(links, repair=repair).fixed
