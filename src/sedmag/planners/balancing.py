"""Localization-time balancing between drones (paper Sec. III-C, steps 1-6).

The split of :mod:`sedmag.planners.sectors` gives each drone a connected cell of
targets. Cells differ in size and density, so their localization times differ and the
mission waits for the slowest (eq. 2). :func:`balance_cells` moves boundary targets
from the slowest cell to a faster neighbour:

1. predict each cell's localization time ``T_i`` (a *predictor*, below);
2. the source region ``SR`` is the slowest cell;
3. end regions ``ER``: the cells linked to ``SR`` (a neighbour-table link between them),
   fastest first;
4. a *boundary target* of ``SR`` towards ``ER`` is one with a link into ``ER``. Boundary
   targets are tried one at a time, farthest (graph metric) from ``SR``'s root first; one
   moves, **with the part of ``SR`` that only it connects to the root** (nothing more when
   it is not a cut vertex of ``SR``), iff it is not ``SR``'s root and the bottleneck
   ``max(T_SR, T_ER)`` falls. Both cells stay connected: the group hangs on the target,
   which links into ``ER``. (Moving single targets only, as an earlier version did,
   stalls where the reduced graph is a tree: every remaining boundary target is a cut
   vertex, and a slow cell keeps its load);
5. ``T_SR`` and ``T_ER`` are recomputed after each move (the reduction is not: it is
   network-wide and fixed before the split);
6. when no boundary target of ``SR`` helps any ``ER`` (each such ``ER`` is "helpless",
   paper Fig. 11b), balancing stops.

Predictors (``predictor=``):

* ``"paper"``: the paper's statistical estimate, ``T = n E[path per target] / v`` with
  the corrected estimator :func:`sedmag.planning.analysis.expected_path_per_target` (eq. 9's
  ``f(theta)`` is not a density; the estimator averages the gray area over a uniform
  probe direction instead) at the cell's density ``delta = (1 + mean number of target
  neighbours) / (pi r^2)``, which the drone knows from the neighbour tables;
* ``"tour"``: ours, on the *planned* route: the greedy nearest-neighbour open path from
  the root through the cell in the graph metric, plus ``n`` times the estimator's
  expected search cost per target (its path beyond the hop), over ``v``.

Both are pure functions of the neighbour tables, so every drone would compute the same
split; the coordinator does it once.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from sedmag.planning.analysis import expected_path_per_target

__all__ = ["PREDICTORS", "predict_cell_time", "balance_cells"]

PREDICTORS = ("paper", "tour")

#: A cell's predicted localization time, s: ``f(links, members, root)``.
Predictor = Callable[[csr_matrix, np.ndarray, int], float]


def _density(sub: csr_matrix, range_m: float) -> float:
    """Targets per m^2 around the cell's targets, from their mean degree in ``sub``."""
    degree = np.diff(sub.indptr).mean() if sub.shape[0] else 0.0
    return (1.0 + float(degree)) / (math.pi * range_m * range_m)


def _greedy_path_m(sub: csr_matrix, root: int) -> float:
    """Length (m) of the nearest-neighbour open path from ``root`` over ``sub``'s graph
    metric (shortest paths along links)."""
    n = sub.shape[0]
    if n <= 1:
        return 0.0
    dist = dijkstra(sub, directed=False)
    seen = np.zeros(n, dtype=bool)
    here, total = root, 0.0
    seen[here] = True
    for _ in range(n - 1):
        row = np.where(seen, np.inf, dist[here])
        nxt = int(np.argmin(row))
        if not math.isfinite(row[nxt]):
            break  # disconnected cell: the repair fixes it
        total += float(row[nxt])
        here = nxt
        seen[here] = True
    return total


def predict_cell_time(links: csr_matrix, members: np.ndarray, root: int, *, predictor: str,
                      range_m: float, speed_mps: float) -> float:
    """Predicted localization time (s) of the cell ``members`` (target indices, sorted)
    rooted at ``root``, by ``predictor`` (see the module notes)."""
    n = int(members.size)
    if n == 0:
        return 0.0
    sub = links[members][:, members]
    delta = _density(sub, range_m)
    if predictor == "paper":
        return n * expected_path_per_target(delta, range_m, n) / speed_mps
    if predictor == "tour":
        local_root = int(np.searchsorted(members, root))
        search = expected_path_per_target(delta, range_m, n, hop_m=0.0)
        return (_greedy_path_m(sub, local_root) + n * search) / speed_mps
    raise ValueError(f"predictor={predictor!r} is unknown; use one of {', '.join(PREDICTORS)}")


def balance_cells(links: csr_matrix, owner: np.ndarray, roots: list[int | None],
                  eligible: np.ndarray, *, predictor: str, range_m: float,
                  speed_mps: float, max_moves: int | None = None) -> tuple[
                      np.ndarray, dict[str, Any]]:
    """Balance the cells' predicted times (steps 1-6 of the module notes).

    Parameters
    ----------
    links : (N, N) RSS-estimated link lengths, m.
    owner : (N,) drone of each sensor (-1: none); only eligible sensors are targets.
    roots : each drone's root (None: the drone serves nothing).
    eligible : (N,) the sensors drones target (all, or the reduction's fixed ones).
    predictor : ``"paper"`` or ``"tour"``.
    range_m : sensor range r, m. speed_mps : drone speed v, m/s.
    max_moves : bound on the moves (default: the number of targets).

    Returns
    -------
    The new owner array, and facts: predicted times before and after (s), the moves
    ``[sensor index, from, to]`` and the (source, end) pairs found helpless at least once.
    """
    owner = owner.copy()
    drones = len(roots)
    targets = eligible & (owner >= 0)
    rows = np.repeat(np.arange(owner.shape[0]), np.diff(links.indptr))
    cols = links.indices
    live = [d for d in range(drones) if roots[d] is not None]

    def members(d: int) -> np.ndarray:
        return np.flatnonzero(targets & (owner == d))

    def predict(d: int, cell: np.ndarray) -> float:
        root = roots[d]
        assert root is not None
        return predict_cell_time(links, cell, root, predictor=predictor, range_m=range_m,
                                 speed_mps=speed_mps)

    times = {d: predict(d, members(d)) for d in live}
    initial = [round(times.get(d, 0.0), 6) for d in range(drones)]
    moves: list[list[int]] = []
    helpless: list[list[int]] = []
    budget = int(targets.sum()) if max_moves is None else max_moves
    while len(moves) < budget and len(live) > 1:
        source = max(live, key=lambda d: (times[d], -d))
        cell = members(source)
        crossing = targets[rows] & targets[cols] & (owner[rows] == source) & \
            (owner[cols] != source)
        ends = sorted({int(owner[c]) for c in cols[crossing]}, key=lambda d: (times[d], d))
        moved = False
        for end in ends:
            if times[end] >= times[source]:
                break
            move = _helpful_move(links, cell, members(end), owner, rows, cols, crossing,
                                 source, end, roots[source], times, predict)
            if move is None:
                if [source, end] not in helpless:
                    helpless.append([source, end])
                continue
            group, t_source, t_end = move
            owner[group] = end
            times[source], times[end] = t_source, t_end
            moves.extend([int(v), source, end] for v in group)
            moved = True
            break
        if not moved:
            break
    return owner, {"predictor": predictor, "predicted_s_initial": initial,
                   "predicted_s": [round(times.get(d, 0.0), 6) for d in range(drones)],
                   "moves": moves, "helpless": helpless}


def _helpful_move(links: csr_matrix, cell: np.ndarray, end_cell: np.ndarray,
                  owner: np.ndarray, rows: np.ndarray, cols: np.ndarray,
                  crossing: np.ndarray, source: int, end: int,
                  root: int | None, times: dict[int, float],
                  predict: Callable[[int, np.ndarray], float]) -> tuple[
                      np.ndarray, float, float] | None:
    """The first boundary target of ``source`` towards ``end`` (farthest from the root
    first) whose move, with the part of ``source`` it alone connects to the root, lowers
    the bottleneck; returns the moved sensors and the two new times."""
    boundary = np.unique(rows[crossing & (owner[cols] == end)])
    if boundary.size == 0 or root is None:
        return None
    sub = links[cell][:, cell]
    local_root = int(np.searchsorted(cell, root))
    from_root = dijkstra(sub, directed=False, indices=local_root)
    local = np.searchsorted(cell, boundary)
    bottleneck = max(times[source], times[end])
    for k in np.argsort(-from_root[local], kind="stable").tolist():
        v = int(boundary[k])
        if v == root:
            continue
        group = _hanging_group(sub, local[k], local_root)
        rest = np.setdiff1d(np.arange(cell.size), group, assume_unique=True)
        t_source = predict(source, cell[rest])
        t_end = predict(end, np.union1d(end_cell, cell[group]))
        if max(t_source, t_end) < bottleneck - 1e-9:
            return cell[group], t_source, t_end
    return None


def _hanging_group(sub: csr_matrix, v: int, root: int) -> np.ndarray:
    """Local indices that leave the cell with boundary target ``v``: ``v`` and every part
    of the cell that removing ``v`` cuts off from the root (empty parts when ``v`` is
    not a cut vertex). The group is connected through ``v``, which links into the end
    region, so both cells stay connected."""
    keep = np.ones(sub.shape[0], dtype=bool)
    keep[v] = False
    rest = np.flatnonzero(keep)
    _, labels = connected_components(sub[rest][:, rest], directed=False)
    root_label = labels[np.searchsorted(rest, root)]
    return np.sort(np.concatenate([[v], rest[labels != root_label]])).astype(np.int64)
