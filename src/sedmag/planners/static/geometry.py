"""Fitting a route to its polygon: design points outside it are moved to its nearest
point, and the pieces of a route outside it become walks along its boundary; plus the
small helpers every route family shares.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
from shapely.ops import nearest_points, substring

from sedmag.core.errors import ConfigError

__all__ = ["clip_route", "snap_points", "route_length"]

_TOL = 1e-9


def as_polygon(region: shapely.Polygon | Sequence[Sequence[float]]) -> shapely.Polygon:
    return region if isinstance(region, shapely.Polygon) else shapely.Polygon(region)


def dedupe(points: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Drop consecutive repeats (closer than ``tol`` m)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if points.shape[0] < 2:
        return points
    keep = np.ones(points.shape[0], dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(points, axis=0), axis=1) > tol
    return points[keep]


def route_length(route: np.ndarray) -> float:
    """Length (m) of the polyline through ``route`` ((K, 2) waypoints, m)."""
    route = np.asarray(route, dtype=float)
    if route.shape[0] < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(route, axis=0), axis=1).sum())


def snap_points(points: np.ndarray, polygon: shapely.Polygon) -> np.ndarray:
    """Move each point (m) outside ``polygon`` to the polygon's nearest point.

    For a convex polygon this never increases the distance to any point inside it
    (projection onto a convex set is non-expansive), so coverage inside is kept.
    """
    polygon = as_polygon(polygon)
    out = np.asarray(points, dtype=float).copy().reshape(-1, 2)
    for k, (x, y) in enumerate(out):
        p = shapely.Point(x, y)
        if not polygon.covers(p):
            q = nearest_points(polygon, p)[0]
            out[k] = (q.x, q.y)
    return dedupe(out)


def _boundary_walk(a: np.ndarray, b: np.ndarray, ring: shapely.LinearRing) -> np.ndarray:
    """The shorter way (m) from ``a`` to ``b`` along ``ring`` (both on or near it)."""
    total = ring.length
    da, db = ring.project(shapely.Point(a)), ring.project(shapely.Point(b))
    forward = (db - da) % total
    if forward <= total / 2:
        start, length, reverse = da, forward, False
    else:
        start, length, reverse = db, total - forward, True
    end = start + length
    if end <= total:
        coords = list(substring(ring, start, end).coords)
    else:
        coords = list(substring(ring, start, total).coords) + list(
            substring(ring, 0.0, end - total).coords)
    pts = np.asarray(coords, dtype=float).reshape(-1, 2)
    if reverse:
        pts = pts[::-1]
    return np.vstack([a, pts, b])


def _inside_parts(a: np.ndarray, b: np.ndarray,
                  polygon: shapely.Polygon) -> list[tuple[np.ndarray, np.ndarray]]:
    """The pieces of segment ``a``-``b`` inside ``polygon``, in order from ``a``."""
    seg = shapely.LineString([a, b])
    inter = polygon.intersection(seg)
    lines = [g for g in getattr(inter, "geoms", [inter])
             if g.geom_type == "LineString" and not g.is_empty and g.length > _TOL]
    direction = (b - a) / max(float(np.linalg.norm(b - a)), _TOL)
    parts = []
    for line in lines:
        c = np.asarray(line.coords, dtype=float)
        p, q = c[0], c[-1]
        if float(np.dot(q - p, direction)) < 0:
            p, q = q, p
        parts.append((float(np.dot(p - a, direction)), p, q))
    parts.sort(key=lambda t: t[0])
    return [(p, q) for _, p, q in parts]


def clip_route(route: np.ndarray, polygon: shapely.Polygon) -> np.ndarray:
    """Fit a route (waypoints, m) into ``polygon``.

    Every segment is cut to its parts inside the polygon; consecutive parts are joined
    straight when that join stays inside, else along the shorter way round the polygon's
    boundary. A route that misses the polygon entirely becomes one point on its surface.

    Returns
    -------
    (K, 2) waypoints, m, of a polyline that lies in the polygon (up to rounding).
    """
    polygon = as_polygon(polygon)
    route = dedupe(np.asarray(route, dtype=float))
    if route.shape[0] == 1:
        return snap_points(route, polygon)
    if polygon.buffer(1e-7).covers(shapely.LineString(route)):
        return route
    pieces: list[list[np.ndarray]] = []
    for a, b in zip(route[:-1], route[1:], strict=True):
        for p, q in _inside_parts(a, b, polygon):
            if pieces and np.linalg.norm(pieces[-1][-1] - p) <= 1e-7:
                pieces[-1].append(q)
            else:
                pieces.append([p, q])
    if not pieces:
        c = polygon.point_on_surface()
        return np.array([[c.x, c.y]])
    grown = polygon.buffer(1e-7)
    out: list[np.ndarray] = list(pieces[0])
    for piece in pieces[1:]:
        a, b = out[-1], piece[0]
        if not grown.covers(shapely.LineString([a, b])):
            out.extend(_boundary_walk(a, b, polygon.exterior)[1:-1])
        out.extend(piece)
    return dedupe(np.asarray(out))


def check_resolution(resolution_m: float) -> None:
    if not (math.isfinite(resolution_m) and resolution_m > 0):
        raise ConfigError(f"resolution={resolution_m} m must be a positive number")
