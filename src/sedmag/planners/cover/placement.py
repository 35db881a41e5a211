"""Where to beacon: a greedy set-multicover of candidate points, and the tour over them.

Sensor ``i`` (predicted position ``p_i``, uncertainty margin ``m_i``) is *covered* by a
candidate point ``c`` when ``|c - p_i| <= max(R - m_i, R / 2)`` (``R``: the cover
radius). It is *served* when it holds at least ``k`` covering points (beacons already
heard count) whose bearings are spread: the smaller eigenvalue of the scatter
``S_i = sum_c u_ic u_ic^T`` of the unit vectors ``u_ic`` from the sensor to its points is
at least ``spread``. (Three bearings spanning only 60 degrees give 0.5; 0, 90 and 180
degrees give 1.) The greedy rule picks, again and again, the candidate that serves the
most unserved sensors' needs (one unit per sensor short of ``k`` points, or, once it has
``k``, one unit if the point raises ``lambda_min(S_i)`` by at least 0.1), evaluated
lazily (gains only fall). For the counting part this is the greedy set-multicover, within
``H(k N)`` (``ln(k N) + 1``) of the smallest cover (Dobson, 1982); the spread rule is a
heuristic on top.

:func:`predicted_crlb` is the position bound of :mod:`sedmag.physics.bounds` at the
predicted positions from a set of planned beacon points, used to add points beside the
sensors whose bound would exceed the target.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from scipy.spatial import cKDTree

from sedmag.core.config import RadioConfig
from sedmag.physics.bounds import position_crlb_ragged
from sedmag.planning.ordering import lkh_open_path

__all__ = ["candidate_grid", "greedy_multicover", "predicted_crlb", "order_points",
           "leg_points", "CoverState"]

#: Above this many points a tour is ordered by strips instead of LKH-3 (time budget).
LKH_MAX_POINTS = 800


class CoverState:
    """Per-sensor coverage: count of covering points and the scatter of their bearings."""

    def __init__(self, n: int) -> None:
        self.count = np.zeros(n, dtype=np.int64)
        self.s = np.zeros((n, 3))  # sxx, sxy, syy

    def add(self, sensors: np.ndarray, units: np.ndarray) -> None:
        np.add.at(self.count, sensors, 1)
        np.add.at(self.s, sensors, np.stack([units[:, 0] ** 2, units[:, 0] * units[:, 1],
                                             units[:, 1] ** 2], axis=1))

    def lam_min(self, sensors: np.ndarray, extra: np.ndarray | None = None) -> np.ndarray:
        s = self.s[sensors]
        if extra is not None:
            s = s + np.stack([extra[:, 0] ** 2, extra[:, 0] * extra[:, 1], extra[:, 1] ** 2],
                             axis=1)
        tr, det = s[:, 0] + s[:, 2], s[:, 0] * s[:, 2] - s[:, 1] ** 2
        return np.asarray(tr / 2 - np.sqrt(np.maximum(tr * tr / 4 - det, 0.0)))


def candidate_grid(positions: np.ndarray, spacing_m: float, reach_m: float) -> np.ndarray:
    """Points of a square grid of ``spacing_m`` (m) within ``reach_m`` (m) of a position."""
    lo = positions.min(axis=0) - reach_m
    hi = positions.max(axis=0) + reach_m
    xs = np.arange(lo[0], hi[0] + spacing_m, spacing_m)
    ys = np.arange(lo[1], hi[1] + spacing_m, spacing_m)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    near, _ = cKDTree(positions).query(grid, distance_upper_bound=reach_m)
    return grid[np.isfinite(near)]


def _units(points: np.ndarray, positions: np.ndarray) -> np.ndarray:
    u = points - positions
    norm = np.linalg.norm(u, axis=1)
    return np.where(norm[:, None] > 1e-9, u / np.maximum(norm, 1e-9)[:, None], 0.0)


def greedy_multicover(positions: np.ndarray, margins: np.ndarray, candidates: np.ndarray,
                      radius_m: float, *, k: int = 3, spread: float = 0.6,
                      state: CoverState | None = None,
                      needy: np.ndarray | None = None) -> np.ndarray:
    """Indices of the chosen candidates (in the order chosen); see the module notes.

    ``state`` holds coverage the sensors already have (it is updated); ``needy`` limits
    the sensors to serve (default: every sensor with a finite position)."""
    n = positions.shape[0]
    state = state if state is not None else CoverState(n)
    finite = np.isfinite(positions[:, 0])
    want = finite if needy is None else (needy & finite)
    if not want.any() or candidates.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    idx = np.flatnonzero(want)
    pts = positions[idx]
    reach = np.maximum(radius_m - margins[idx], radius_m / 2.0)
    tree = cKDTree(candidates)
    rows: list[list[int]] = [[] for _ in range(candidates.shape[0])]
    for row, cands in enumerate(tree.query_ball_point(pts, reach)):
        for c in cands:
            rows[c].append(row)
    members = [np.asarray(r, dtype=np.int64) for r in rows]

    def served(local: np.ndarray) -> np.ndarray:
        sensors = idx[local]
        return (state.count[sensors] >= k) & (state.lam_min(sensors) >= spread)

    def gain(c: int) -> int:
        local = members[c]
        if local.size == 0:
            return 0
        sensors = idx[local]
        short = state.count[sensors] < k
        lam = state.lam_min(sensors)
        units = _units(candidates[c][None, :], pts[local])
        better = state.lam_min(sensors, units) >= lam + 0.1
        wants = ~short & (lam < spread) & better
        return int(short.sum() + wants.sum())

    heap = [(-gain(c), c) for c in range(candidates.shape[0]) if members[c].size]
    heapq.heapify(heap)
    chosen: list[int] = []
    used = np.zeros(candidates.shape[0], dtype=bool)
    while heap:
        neg, c = heapq.heappop(heap)
        if used[c]:
            continue
        g = gain(c)
        if g <= 0:
            continue
        if heap and g < -heap[0][0]:
            heapq.heappush(heap, (-g, c))
            continue
        used[c] = True
        chosen.append(c)
        hit = members[c]
        state.add(idx[hit], _units(candidates[c][None, :], pts[hit]))
        if served(np.arange(idx.size)).all():
            break
    return np.asarray(chosen, dtype=np.int64)


def predicted_crlb(positions: np.ndarray, beacons: np.ndarray, reach_m: float,
                   altitude_m: float, radio: RadioConfig) -> np.ndarray:
    """(n,) position bound (m) of each sensor at ``positions`` from the ``beacons``
    within ``reach_m`` (m) of it (NaN for a position the beacons cannot fix)."""
    n = positions.shape[0]
    if beacons.shape[0] == 0:
        return np.full(n, np.nan)
    lists = cKDTree(beacons).query_ball_point(np.nan_to_num(positions, nan=1e12), reach_m)
    counts = np.asarray([len(x) for x in lists], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(counts)])
    flat = np.asarray([j for x in lists for j in x], dtype=np.int64)
    wp = beacons[flat] if flat.size else np.zeros((0, 2))
    return np.asarray(position_crlb_ragged(positions, offsets, wp, altitude_m, radio))


def order_points(start: tuple[float, float], points: np.ndarray, seed: int,
                 strip_m: float) -> np.ndarray:
    """``points`` in flight order from ``start``: LKH-3's open path (the start a fixed
    first node, free end) up to :data:`LKH_MAX_POINTS`, else boustrophedon strips of
    width ``strip_m`` (linear time)."""
    if points.shape[0] <= 1:
        return points
    if points.shape[0] > LKH_MAX_POINTS:
        strip = np.floor((points[:, 1] - points[:, 1].min()) / strip_m).astype(np.int64)
        key_x = np.where(strip % 2 == 0, points[:, 0], -points[:, 0])
        order = np.lexsort((key_x, strip))
        ordered = points[order]
        if math.dist(start, ordered[-1]) < math.dist(start, ordered[0]):
            ordered = ordered[::-1]
        return ordered
    pts = np.concatenate([np.asarray(start, dtype=float)[None, :], points])
    d = np.sqrt(((pts[:, None, :] - pts[None, :, :]) ** 2).sum(axis=2))
    path = lkh_open_path(np.rint(d * 1000.0).astype(np.int64), 0, seed=seed,
                         max_trials=50, subgradient=False)
    return pts[path[1:]]


def leg_points(start: tuple[float, float], route: np.ndarray, spacing_m: float) -> np.ndarray:
    """Stops along ``route`` from ``start``: every route point, and points every
    ``spacing_m`` (m) along each leg (beacon points of the flight)."""
    out: list[np.ndarray] = []
    here = np.asarray(start, dtype=float)
    for p in route:
        seg = float(np.linalg.norm(p - here))
        steps = int(math.floor(seg / spacing_m))
        for s in range(1, steps + 1):
            t = s * spacing_m / seg
            if t < 1.0 - 1e-9 and seg - s * spacing_m > 0.25 * spacing_m:
                out.append(here + (p - here) * t)
        out.append(np.asarray(p, dtype=float))
        here = np.asarray(p, dtype=float)
    return np.asarray(out).reshape(-1, 2)
