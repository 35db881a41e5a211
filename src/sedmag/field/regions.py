"""Monitoring regions and their split into per-drone sectors."""

from __future__ import annotations

import math

import shapely

from sedmag.core.errors import DeploymentError

__all__ = ["make_region", "grid_shape", "grid_sectors", "equal_area_sectors", "vertices"]


def make_region(points: tuple[tuple[float, float], ...]) -> shapely.Polygon:
    """A valid, non-empty polygon from vertices (m), or a clear error."""
    region = shapely.Polygon(points)
    if not region.is_valid or region.area <= 0:
        raise DeploymentError(f"region {points} is not a valid polygon with positive area")
    return region


def vertices(polygon: shapely.Polygon) -> tuple[tuple[float, float], ...]:
    """The exterior vertices of ``polygon`` (m), without the closing repeat."""
    return tuple((float(x), float(y)) for x, y in list(polygon.exterior.coords)[:-1])


def grid_shape(count: int) -> tuple[int, int]:
    """(columns, rows) of the most square grid with ``count`` cells: 6 -> (3, 2)."""
    rows = max(r for r in range(1, int(math.isqrt(count)) + 1) if count % r == 0)
    return count // rows, rows


def grid_sectors(region: shapely.Polygon, count: int) -> list[shapely.Polygon]:
    """Split ``region`` into ``count`` equal cells of its bounding box (clipped to it),
    numbered row by row from the bottom left, one per drone (SPEC section 4)."""
    cols, rows = grid_shape(count)
    minx, miny, maxx, maxy = region.bounds
    w, h = (maxx - minx) / cols, (maxy - miny) / rows
    cells = []
    for r in range(rows):
        for c in range(cols):
            box = shapely.box(minx + c * w, miny + r * h, minx + (c + 1) * w, miny + (r + 1) * h)
            cell = region.intersection(box)
            if cell.geom_type != "Polygon":
                cell = cell.convex_hull if not cell.is_empty else box
            cells.append(cell)
    return cells


def _cut(piece: shapely.Polygon, fraction: float, axis: int) -> float:
    """Coordinate along ``axis`` (0: x, 1: y) left of (below) which ``piece`` holds
    ``fraction`` of its area, to 1e-9 of the piece's extent (bisection)."""
    minx, miny, maxx, maxy = piece.bounds
    lo, hi = (minx, maxx) if axis == 0 else (miny, maxy)
    target = fraction * piece.area
    for _ in range(60):
        mid = (lo + hi) / 2.0
        box = shapely.box(minx, miny, mid, maxy) if axis == 0 else \
            shapely.box(minx, miny, maxx, mid)
        if piece.intersection(box).area < target:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2.0


def _polygon(cell: shapely.Geometry, fallback: shapely.Polygon) -> shapely.Polygon:
    """``cell``'s area as one polygon: lines and points an intersection leaves on a
    border are dropped; a piece in several parts becomes their convex hull."""
    if cell.geom_type == "GeometryCollection":
        parts = [g for g in cell.geoms if g.geom_type in ("Polygon", "MultiPolygon")]
        cell = shapely.union_all(parts) if parts else shapely.Polygon()
    if cell.geom_type == "Polygon" and not cell.is_empty:
        return cell
    return cell.convex_hull if not cell.is_empty else fallback


def equal_area_sectors(region: shapely.Polygon, count: int) -> list[shapely.Polygon]:
    """Split ``region`` into ``count`` sectors of equal area, numbered as
    :func:`grid_sectors` (row by row from the bottom left): ``grid_shape(count)``
    columns of equal area, each cut into rows of equal area. On a rectangle this is the
    grid itself; on any other polygon the grid's cells would differ in area (an L-shape's
    corner cell can be empty), these do not. A piece that comes out in several parts is
    kept whole as its convex hull, as in :func:`grid_sectors`."""
    cols, rows = grid_shape(count)
    if shapely.box(*region.bounds).difference(region).area <= 1e-9 * region.area:
        return grid_sectors(region, count)
    minx, miny, maxx, maxy = region.bounds
    xs = [minx] + [_cut(region, c / cols, 0) for c in range(1, cols)] + [maxx]
    columns = [_polygon(region.intersection(shapely.box(xs[c], miny, xs[c + 1], maxy)),
                        shapely.box(xs[c], miny, xs[c + 1], maxy)) for c in range(cols)]
    grid: list[list[shapely.Polygon]] = []
    for column in columns:
        ys = [miny] + [_cut(column, r / rows, 1) for r in range(1, rows)] + [maxy]
        grid.append([_polygon(column.intersection(shapely.box(minx, ys[r], maxx, ys[r + 1])),
                              shapely.box(minx, ys[r], maxx, ys[r + 1]))
                     for r in range(rows)])
    return [grid[c][r] for r in range(rows) for c in range(cols)]
