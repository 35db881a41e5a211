"""SCAN and Double-SCAN routes (Koutsonikolas, Das and Hu 2007): parallel lines at most
``resolution`` apart, joined at the ends.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from sedmag.planners.static.geometry import as_polygon, check_resolution, clip_route

__all__ = ["scan_route", "double_scan_route"]

def _scan_lines(minx: float, miny: float, maxx: float, maxy: float, resolution_m: float,
                axis: int) -> np.ndarray:
    """Boustrophedon over the box: lines along ``axis`` (0 = x), spanning the box."""
    lo, hi = (miny, maxy) if axis == 0 else (minx, maxx)
    a0, a1 = (minx, maxx) if axis == 0 else (miny, maxy)
    m = max(1, math.ceil((hi - lo) / resolution_m - 1e-12))
    d = (hi - lo) / m
    pts = []
    for k in range(m):
        c = lo + (k + 0.5) * d
        ends = (a0, a1) if k % 2 == 0 else (a1, a0)
        for e in ends:
            pts.append((e, c) if axis == 0 else (c, e))
    return np.asarray(pts, dtype=float)


def scan_route(polygon: shapely.Polygon, resolution_m: float) -> np.ndarray:
    """SCAN: ``m = ceil(H / resolution)`` lines parallel to x across the bounding box
    (width ``W``, height ``H``), ``d = H / m`` apart (the outer ones ``d / 2`` from the
    border), joined at alternate ends.

    On a box its length is ``m W + (m - 1) d`` (m); for an ``L`` x ``L`` square with
    ``L / R`` an integer and ``resolution = R``: ``L**2 / R + L - R``.
    """
    check_resolution(resolution_m)
    polygon = as_polygon(polygon)
    minx, miny, maxx, maxy = polygon.bounds
    return clip_route(_scan_lines(minx, miny, maxx, maxy, resolution_m, axis=0), polygon)


def double_scan_route(polygon: shapely.Polygon, resolution_m: float) -> np.ndarray:
    """Double-SCAN: SCAN along x, then SCAN along y, started from the corner of the
    y-scan nearest to where the x-scan ends (joined straight).

    On a box: both scans' lengths plus the join; on an ``L`` x ``L`` square with an even
    number ``m`` of lines, ``d = L / m``: ``2 (m L + (m - 1) d) + d / sqrt(2)``.
    """
    check_resolution(resolution_m)
    polygon = as_polygon(polygon)
    minx, miny, maxx, maxy = polygon.bounds
    first = _scan_lines(minx, miny, maxx, maxy, resolution_m, axis=0)
    second = _scan_lines(minx, miny, maxx, maxy, resolution_m, axis=1)
    options = []
    for flip_x in (False, True):
        for flip_y in (False, True):
            s = second.copy()
            if flip_x:
                s[:, 0] = minx + maxx - s[:, 0]
            if flip_y:
                s[:, 1] = miny + maxy - s[:, 1]
            options.append(s)
    best = min(options, key=lambda s: float(np.linalg.norm(s[0] - first[-1])))
    return clip_route(np.vstack([first, best]), polygon)
