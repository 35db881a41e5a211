"""The CIRCLES route (Huang and Zaruba 2007): concentric circles about the region's
centroid, joined by radial steps.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from sedmag.planners.static.geometry import as_polygon, check_resolution, clip_route

__all__ = ["circles_route"]

def circles_route(polygon: shapely.Polygon, resolution_m: float) -> np.ndarray:
    """CIRCLES: concentric circles about the polygon's centroid, radii
    ``r_k = (k - 1/2) resolution`` for ``k = 1..K``, ``K = ceil(D / resolution)`` with
    ``D`` the farthest polygon vertex from the centre (so the outermost circle passes
    within ``resolution / 2`` of it).

    Circle ``k`` is a regular ``n_k``-gon, ``n_k = max(3, ceil(2 pi r_k / resolution))``,
    started at angle 0 and flown counter-clockwise back to its start; a radial step of
    ``resolution`` joins it to the next. Unclipped length:
    ``sum_k 2 n_k r_k sin(pi / n_k) + (K - 1) resolution`` (m).
    """
    check_resolution(resolution_m)
    polygon = as_polygon(polygon)
    c = polygon.centroid
    centre = np.array([c.x, c.y])
    far = max(math.dist((c.x, c.y), v) for v in polygon.exterior.coords)
    k_max = max(1, math.ceil(far / resolution_m - 1e-12))
    pts = []
    for k in range(1, k_max + 1):
        r = (k - 0.5) * resolution_m
        n = max(3, math.ceil(2 * math.pi * r / resolution_m - 1e-12))
        a = 2 * math.pi * np.arange(n + 1) / n
        pts.append(centre + r * np.column_stack([np.cos(a), np.sin(a)]))
    return clip_route(np.vstack(pts), polygon)
