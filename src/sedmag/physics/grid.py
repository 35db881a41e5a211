"""A uniform grid over fixed 2-D points for ball queries (the simulator's "who can hear").

:class:`BallGrid` answers ``query(point, r)`` with the same indices, in the same
(increasing) order, as ``scipy.spatial.cKDTree.query_ball_point(point, r,
return_sorted=True)``: every point whose squared distance ``dx*dx + dy*dy`` is at most
``r*r``. The simulator asks this once per beacon; the KD-tree's call costs tens of
microseconds of Python-side overhead (a Python list of results, then an array), about a
third of a beacon's cost in a 10,000-sensor mission, while a compiled scan of the few
grid cells a beacon reaches costs a few microseconds. Tests compare it with the KD-tree
on random points and radii, points at exactly the radius included.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["BallGrid", "ball_indices"]


class BallGrid:
    """Points binned into square cells of side ``cell_m`` (m) for ball queries.

    Parameters
    ----------
    points : (N, 2) positions, m.
    cell_m : cell side, m (enlarged if the bounding box would need more than ``4 N``
        cells).
    """

    def __init__(self, points: np.ndarray, cell_m: float) -> None:
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        self._x = np.ascontiguousarray(pts[:, 0])
        self._y = np.ascontiguousarray(pts[:, 1])
        n = pts.shape[0]
        lo = pts.min(axis=0) if n else np.zeros(2)
        hi = pts.max(axis=0) if n else np.zeros(2)
        span = np.maximum(hi - lo, 1e-9)
        cell = max(float(cell_m), 1e-9)
        while math.ceil(span[0] / cell) * math.ceil(span[1] / cell) > max(4 * n, 16):
            cell *= 2.0
        self._x0, self._y0, self._cell = float(lo[0]), float(lo[1]), cell
        self._nx = int(span[0] // cell) + 1
        self._ny = int(span[1] // cell) + 1
        ix = np.clip(((self._x - self._x0) // cell).astype(np.int64), 0, self._nx - 1)
        iy = np.clip(((self._y - self._y0) // cell).astype(np.int64), 0, self._ny - 1)
        key = iy * self._nx + ix
        self._order = np.argsort(key, kind="stable").astype(np.int64)
        self._ptr = np.zeros(self._nx * self._ny + 1, dtype=np.int64)
        np.cumsum(np.bincount(key, minlength=self._nx * self._ny), out=self._ptr[1:])

    def arrays(self) -> tuple:
        """The grid as one tuple, for compiled callers of :func:`ball_indices`."""
        return (self._x, self._y, self._order, self._ptr, self._x0, self._y0, self._cell,
                self._nx, self._ny)

    def query(self, point: tuple[float, float], r: float) -> np.ndarray:
        """Indices (increasing, int64) of the points within ``r`` (m) of ``point`` (m)."""
        return _ball(self._x, self._y, self._order, self._ptr, self._x0, self._y0,
                     self._cell, self._nx, self._ny, float(point[0]), float(point[1]),
                     float(r))


@numba.njit(cache=True, nogil=True)
def ball_indices(grid: tuple, px: float, py: float, r: float) -> np.ndarray:
    """:meth:`BallGrid.query` from compiled code, ``grid`` being :meth:`BallGrid.arrays`."""
    return _ball(grid[0], grid[1], grid[2], grid[3], grid[4], grid[5], grid[6], grid[7],
                 grid[8], px, py, r)


@numba.njit(cache=True, nogil=True)
def _ball(xs: np.ndarray, ys: np.ndarray, order: np.ndarray, ptr: np.ndarray, x0: float,
          y0: float, cell: float, nx: int, ny: int, px: float, py: float,
          r: float) -> np.ndarray:
    r2 = r * r
    # one cell of margin on each side: a point at the radius is never lost to rounding
    ix0 = max(0, int(math.floor((px - r - x0) / cell)) - 1) if r < 1e300 else 0
    ix1 = min(nx - 1, int(math.floor((px + r - x0) / cell)) + 1) if r < 1e300 else nx - 1
    iy0 = max(0, int(math.floor((py - r - y0) / cell)) - 1) if r < 1e300 else 0
    iy1 = min(ny - 1, int(math.floor((py + r - y0) / cell)) + 1) if r < 1e300 else ny - 1
    count = 0
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            c = iy * nx + ix
            count += ptr[c + 1] - ptr[c]
    out = np.empty(count, dtype=np.int64)
    m = 0
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            c = iy * nx + ix
            for q in range(ptr[c], ptr[c + 1]):
                i = order[q]
                dx = xs[i] - px
                dy = ys[i] - py
                if dx * dx + dy * dy <= r2:
                    out[m] = i
                    m += 1
    found = out[:m].copy()
    found.sort()
    return found
