"""The LMAT route (Han et al. 2013): the vertices of a lattice of equilateral triangles,
row by row, so that a sensor inside a triangle hears its three non-collinear vertices.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from sedmag.planners.static.geometry import as_polygon, check_resolution, clip_route, snap_points

__all__ = ["lmat_route", "lmat_lattice"]

def lmat_lattice(bounds: tuple[float, float, float, float], resolution_m: float) -> np.ndarray:
    """LMAT's lattice over a box, in flight order, before fitting it to a polygon.

    Equilateral triangles of side ``s = resolution_m`` (m): rows ``s sqrt(3) / 2`` apart
    from ``miny`` up to at least ``maxy``, odd rows shifted by ``s / 2``; each row has
    ``c = ceil(W / s) + 2`` points from ``minx - s/2`` (so every point of the box lies in
    a triangle), flown in alternate directions. With ``rows`` rows its length is
    ``rows (c - 1) s + (rows - 1) s`` (every join between rows is one triangle side).

    Parameters
    ----------
    bounds : (minx, miny, maxx, maxy) of the box, m.
    resolution_m : triangle side, m.
    """
    check_resolution(resolution_m)
    minx, miny, maxx, maxy = bounds
    s = resolution_m
    dy = s * math.sqrt(3) / 2
    rows = max(2, math.ceil((maxy - miny) / dy - 1e-12) + 1)
    cols = math.ceil((maxx - minx) / s - 1e-12) + 2
    pts = []
    for j in range(rows):
        xs = minx - s / 2 + (s / 2 if j % 2 else 0.0) + s * np.arange(cols)
        if j % 2:
            xs = xs[::-1]
        pts.append(np.column_stack([xs, np.full(cols, miny + j * dy)]))
    return np.vstack(pts)


def lmat_route(polygon: shapely.Polygon, resolution_m: float) -> np.ndarray:
    """LMAT: :func:`lmat_lattice` over the polygon's bounding box, with points outside
    the polygon moved to its nearest point (:func:`snap_points`) and the route fitted
    into it (:func:`clip_route`).

    On a convex polygon snapping never lengthens a step (projection is non-expansive), so
    the route is at most the lattice's length, and every point inside the polygon is
    still within ``resolution`` of the three (snapped) vertices of its triangle.
    """
    polygon = as_polygon(polygon)
    lattice = lmat_lattice(polygon.bounds, resolution_m)
    return clip_route(snap_points(lattice, polygon), polygon)
