"""The oracle's path: what a drone that knew every true position could fly, the
``path_oracle_m`` of the metrics (docs/bounds.md).

From the true positions: candidate beacon points on a square grid (spacing ``r / 3``)
within ``r`` of some sensor; a small set of them such that every sensor is within ``r``
of at least ``k`` of them, not all on one line (the set multicover's LP relaxation by
HiGHS, :func:`scipy.optimize.linprog`, then a greedy cover weighted by the LP's values,
then a pass that drops every point the others make redundant); then LKH-3
(:func:`~sedmag.planning.ordering.lkh.lkh_open_path`) orders each drone's points
(each point goes to the drone whose start is nearest) into an open path from its start.
Deterministic: the greedy ties break by index and LKH's seed comes from the mission's.

Under disk reception (``--reception disk``) with beacons at the base range (ground reach
``r``) every sensor would localize from the oracle's beacons, so the path is feasible and
the lower bound never exceeds it. It is a reference, not an optimum: a planner may beat it
(with wider beacons, or a better cover than the greedy one).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog
from scipy.sparse import csc_matrix
from scipy.spatial import cKDTree

from sedmag.planning.ordering.lkh import lkh_open_path

__all__ = ["OraclePath", "beacon_cover", "oracle_path"]

#: Candidate grid spacing, in sensor ranges.
SPACING_RANGES = 1.0 / 3.0


@dataclass(frozen=True)
class OraclePath:
    """The oracle's reference path.

    Attributes
    ----------
    length_m : total length over the drones, m.
    beacons : (B, 2) the beacon points, m.
    paths : each drone's path, its start first, as (P, 2) points, m.
    """

    length_m: float
    beacons: np.ndarray
    paths: tuple[np.ndarray, ...]


def _non_collinear(points: np.ndarray) -> bool:
    if len(points) < 3:
        return False
    centred = points - points.mean(axis=0)
    s = np.linalg.svd(centred, compute_uv=False)
    return bool(s[1] > 1e-6 * max(s[0], 1e-12))


def beacon_cover(positions: np.ndarray, range_m: float, *, k: int = 3,
                 spacing_m: float | None = None) -> np.ndarray:
    """Beacon points (B, 2), m, such that every sensor is within ``range_m`` of at least
    ``k`` of them and they are not all collinear: an LP-weighted greedy multicover over
    grid candidates, then redundant points dropped (the latest chosen first).

    Raises
    ------
    ValueError : if some sensor has fewer than ``k`` non-collinear candidates (a grid
        spacing too coarse for the range).
    """
    pts = np.asarray(positions, dtype=float).reshape(-1, 2)
    r = float(range_m)
    g = r * SPACING_RANGES if spacing_m is None else float(spacing_m)
    lo, hi = pts.min(axis=0) - r, pts.max(axis=0) + r
    xs = np.arange(lo[0], hi[0] + g / 2, g)
    ys = np.arange(lo[1], hi[1] + g / 2, g)
    gx, gy = np.meshgrid(xs, ys)
    cand = np.column_stack([gx.ravel(), gy.ravel()])
    reach = r * (1.0 - 1e-9)  # a hair inside the range: heard whatever the rounding
    near, _ = cKDTree(pts).query(cand, distance_upper_bound=reach)
    cand = cand[np.isfinite(near)]
    hears = cKDTree(cand).query_ball_point(pts, reach)
    rows = np.concatenate([np.full(len(h), i) for i, h in enumerate(hears)])
    cols = np.concatenate([np.asarray(h, dtype=np.int64) for h in hears])
    a = csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(pts), len(cand)))
    counts = np.diff(a.tocsr().indptr)
    if counts.min() < k:
        raise ValueError(f"oracle: a sensor has {int(counts.min())} candidate beacon points "
                         f"within {r:g} m; needs {k} (a finer grid)")
    # the LP relaxation (HiGHS) says which candidates a small cover uses; the greedy
    # weighs each candidate's gain by its LP value (plus a little, so that any may serve)
    lp = linprog(np.ones(len(cand)), A_ub=-a, b_ub=-float(k) * np.ones(len(pts)),
                 bounds=(0, 1), method="highs")
    weight = (lp.x if lp.status == 0 else np.zeros(len(cand))) + 1e-3
    need = np.full(len(pts), k, dtype=np.int64)
    chosen: list[int] = []
    taken = np.zeros(len(cand), dtype=bool)
    at = a.T.tocsr()  # candidate -> sensors
    while need.max() > 0:
        gain = (at @ (need > 0).astype(float)) * weight
        gain[taken] = -1
        c = int(np.argmax(gain))
        chosen.append(c)
        taken[c] = True
        s = at.indices[at.indptr[c]:at.indptr[c + 1]]
        need[s] -= 1
    chosen = _prune(chosen, at, a.tocsr(), k, len(pts))
    _fix_collinear(chosen, cand, a.tocsr(), pts)
    return cand[np.asarray(chosen, dtype=np.int64)]


def _prune(chosen: list[int], at: csc_matrix, a: csc_matrix, k: int, n: int) -> list[int]:
    """Drop chosen points whose sensors all keep ``k`` beacons without them."""
    have = np.zeros(n, dtype=np.int64)
    for c in chosen:
        have[at.indices[at.indptr[c]:at.indptr[c + 1]]] += 1
    keep = []
    for c in reversed(chosen):
        s = at.indices[at.indptr[c]:at.indptr[c + 1]]
        if np.all(have[s] > k):
            have[s] -= 1
        else:
            keep.append(c)
    return keep[::-1]


def _fix_collinear(chosen: list[int], cand: np.ndarray, a: csc_matrix,
                   pts: np.ndarray) -> None:
    """Add, for each sensor whose beacons lie on one line, the candidate in its range
    farthest from that line."""
    taken = set(chosen)
    for i in range(len(pts)):
        row = a.indices[a.indptr[i]:a.indptr[i + 1]]
        mine = [c for c in row if c in taken]
        if _non_collinear(cand[mine]):
            continue
        p0 = cand[mine[0]]
        t = cand[mine[-1]] - p0
        t = t / max(np.linalg.norm(t), 1e-12)
        off = np.abs((cand[row] - p0) @ np.array([-t[1], t[0]]))
        best = int(row[int(np.argmax(off))])
        chosen.append(best)
        taken.add(best)


def _open_path_length(points: np.ndarray, seed: int) -> tuple[float, np.ndarray]:
    """LKH-3's open path from ``points[0]`` through all of them: (length m, the points in
    order)."""
    if len(points) <= 2:
        return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()), points
    d = np.sqrt(((points[:, None, :] - points[None, :, :]) ** 2).sum(axis=2))
    order = lkh_open_path(np.rint(d * 1000.0).astype(np.int64), 0, seed=seed)
    ordered = points[order]
    return math.fsum(np.linalg.norm(np.diff(ordered, axis=0), axis=1)), ordered


def oracle_path(positions: np.ndarray, starts: Sequence[tuple[float, float]], range_m: float,
                *, min_beacons: int = 3, seed: int = 0) -> OraclePath:
    """The oracle's reference path (see the module notes) for sensors at ``positions``
    (true, m), drones starting at ``starts``, beacons of ground reach ``range_m``; each
    sensor gets ``max(3, min_beacons)`` beacons not all on one line."""
    beacons = beacon_cover(positions, range_m, k=max(3, int(min_beacons)))
    x = np.asarray(starts, dtype=float).reshape(-1, 2)
    owner = cKDTree(x).query(beacons)[1] if len(x) > 1 else np.zeros(len(beacons), int)
    paths, total = [], 0.0
    for j in range(len(x)):
        pts = np.concatenate([x[j:j + 1], beacons[owner == j]])
        length, ordered = _open_path_length(pts, seed=1 + (seed * 7919 + j) % (2**31 - 2))
        paths.append(ordered)
        total += length
    return OraclePath(length_m=total, beacons=beacons, paths=tuple(paths))
