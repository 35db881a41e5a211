"""Space-filling-curve routes: Z-curve (Morton order, Rezazadeh et al. 2014) and HILBERT
(Koutsonikolas et al. 2007) through the centres of a quadtree's cells.
"""

from __future__ import annotations

import numpy as np
import shapely

from sedmag.planners.static.geometry import as_polygon, check_resolution, clip_route, snap_points

__all__ = ["zcurve_route", "hilbert_route", "morton_order", "hilbert_order", "quadtree_depth"]

def quadtree_depth(width_m: float, height_m: float, resolution_m: float) -> int:
    """Smallest ``n`` with both ``width / 2**n`` and ``height / 2**n`` at most
    ``resolution_m`` (m): the depth of the recursive quadrant split."""
    side = max(width_m, height_m)
    n = 0
    while side / 2**n > resolution_m * (1 + 1e-12):
        n += 1
    return n


def morton_order(n: int) -> np.ndarray:
    """(4**n, 2) integer cell coordinates of a ``2**n`` x ``2**n`` grid in Z (Morton)
    order: within every 2 x 2 block, bottom-left, bottom-right, top-left, top-right."""
    k = np.arange(4**n, dtype=np.int64)
    x = np.zeros_like(k)
    y = np.zeros_like(k)
    for bit in range(n):
        x |= ((k >> (2 * bit)) & 1) << bit
        y |= ((k >> (2 * bit + 1)) & 1) << bit
    return np.stack([x, y], axis=1)


def hilbert_order(n: int) -> np.ndarray:
    """(4**n, 2) integer cell coordinates of a ``2**n`` x ``2**n`` grid along the
    order-``n`` Hilbert curve, from (0, 0) to (2**n - 1, 0); consecutive cells share a
    side."""
    side = 2**n
    out = np.empty((side * side, 2), dtype=np.int64)
    for d in range(side * side):
        x = y = 0
        t = d
        s = 1
        while s < side:
            rx = 1 & (t // 2)
            ry = 1 & (t ^ rx)
            if ry == 0:
                if rx == 1:
                    x, y = s - 1 - x, s - 1 - y
                x, y = y, x
            x += s * rx
            y += s * ry
            t //= 4
            s *= 2
        out[d] = (x, y)
    return out


def _cell_centres(polygon: shapely.Polygon, resolution_m: float,
                  order: str) -> np.ndarray:
    minx, miny, maxx, maxy = polygon.bounds
    n = quadtree_depth(maxx - minx, maxy - miny, resolution_m)
    cells = morton_order(n) if order == "z" else hilbert_order(n)
    w, h = (maxx - minx) / 2**n, (maxy - miny) / 2**n
    return np.column_stack([minx + (cells[:, 0] + 0.5) * w, miny + (cells[:, 1] + 0.5) * h])


def zcurve_route(polygon: shapely.Polygon, resolution_m: float) -> np.ndarray:
    """Z-curve route: cell centres of the recursive quadrant split in Morton order.

    Parameters
    ----------
    polygon : the region (or sector), m.
    resolution_m : largest cell side, m.

    Returns
    -------
    (K, 2) waypoints, m. On a square of side ``L`` with ``n`` = :func:`quadtree_depth`
    its length is ``s Z(n)``, ``s = L / 2**n``, with ``Z(0) = 0`` and
    ``Z(n) = 4 Z(n-1) + 2 sqrt(1 + (2**(n-1) - 1)**2) + sqrt(1 + (2**n - 1)**2)``.
    """
    check_resolution(resolution_m)
    polygon = as_polygon(polygon)
    return clip_route(snap_points(_cell_centres(polygon, resolution_m, "z"), polygon),
                      polygon)


def hilbert_route(polygon: shapely.Polygon, resolution_m: float) -> np.ndarray:
    """Hilbert route through the cell centres of the recursive quadrant split.

    On a square of side ``L``: ``4**n - 1`` steps of one cell side ``L / 2**n`` (m).
    """
    check_resolution(resolution_m)
    polygon = as_polygon(polygon)
    return clip_route(snap_points(_cell_centres(polygon, resolution_m, "hilbert"),
                                  polygon), polygon)
