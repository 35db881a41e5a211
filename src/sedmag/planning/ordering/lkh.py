"""LKH-3 (through ``elkai``) as the open-path solver of graphs up to a few thousand
nodes: a dense integer matrix in millimetres, a dummy node that fixes the root and frees
the end, a seed from the caller's generator and a budget counted in trials.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix

from sedmag.planning.ordering.common import Adjacency, VisitingOrder
from sedmag.planning.ordering.oracle import DensePaths, make_feasible

__all__ = ["lkh_open_path"]

_LKH_MAX_TRIALS = 50  # LKH-3 trials of its one run (a counted budget: reproducible)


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


def lkh_order(g: csr_matrix, root: int, rng: np.random.Generator) -> VisitingOrder:
    """:func:`scalable_order` on a small graph: LKH-3 over the dense metric, then repair."""
    adj = Adjacency.from_csr(g)
    paths = DensePaths(g, adj)
    weights = np.rint(paths.dist * 1000.0).astype(np.int64)  # millimetres
    seed = int(rng.integers(1, 2**31 - 1))
    tour = lkh_open_path(weights, root, seed=seed, max_trials=_LKH_MAX_TRIALS,
                         subgradient=False)
    order = make_feasible(tour, paths)
    d = paths.dist
    length = math.fsum(float(d[a, b]) for a, b in zip(order[:-1], order[1:], strict=True))
    return VisitingOrder(np.asarray(order, dtype=np.int64), length, "scalable", False,
                         _LKH_MAX_TRIALS)
