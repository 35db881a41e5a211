"""What every visiting-order solver shares: the result type, the graph input, planned
lengths and feasibility (the definitions of :mod:`sedmag.planning.ordering`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix, issparse
from scipy.sparse.csgraph import connected_components, dijkstra

from sedmag.core.errors import DeploymentError, PlannerError

__all__ = ["VisitingOrder", "planned_length", "is_feasible"]

INF = math.inf


CHUNK_CELLS = 2_000_000  # cells of one dense Dijkstra chunk (16 MB of float64)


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


def as_graph(graph: Any) -> csr_matrix:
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


def check_root(root: Any, n: int) -> int:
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
    g = as_graph(graph)
    arr = _as_order(order, g.shape[0])
    return planned_length_csr(g, arr)


def planned_length_csr(g: csr_matrix, order: np.ndarray) -> float:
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
        chunk = max(1, CHUNK_CELLS // g.shape[0])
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
    g = as_graph(graph)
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


@dataclass(frozen=True)
class Adjacency:
    """CSR arrays of the graph as Python lists, for fast scalar access in pure Python."""

    n: int
    indptr: list[int]
    indices: list[int]
    weights: list[float]

    @classmethod
    def from_csr(cls, g: csr_matrix) -> Adjacency:
        return cls(g.shape[0], g.indptr.tolist(), g.indices.tolist(), g.data.tolist())

    def neighbours(self, u: int) -> list[int]:
        return self.indices[self.indptr[u] : self.indptr[u + 1]]
