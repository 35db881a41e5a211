"""Static-path baselines: the drone flies a fixed route and beacons at fixed points.

A static path ignores the sensors entirely: it depends only on the region polygon and a
``resolution`` (m), so its energy does not depend on the density (paper Fig. 8) and some
sensors may end with too few or collinear beacons (paper Fig. 5). Definitions are ours,
built from the original papers' descriptions (see ``docs/baselines.md``):

* **Z-curve / Z-power** (Rezazadeh et al., IEEE Sensors J. 14(9), 2014; SEDMAG ref. [13]):
  the bounding box is split into quadrants recursively until a cell's sides are at most
  ``resolution``; the drone visits the cell centres in Z (Morton) order. Z-power's
  transmit-power rule (:func:`zpower_ranges`): at each beacon point the drone uses the
  least power whose range reaches the previous and the next beacon point on the curve,
  never less than the default beacon range.
* **SCAN** (Koutsonikolas, Das, Hu, Computer Communications 30(13), 2007): lines parallel
  to x, ``resolution`` apart at most, joined at the ends (boustrophedon). **Double-SCAN**:
  SCAN along x, then along y.
* **HILBERT** (same paper): the order-``n`` Hilbert curve through the centres of the
  ``4**n`` cells of the bounding box, cell sides at most ``resolution``.
* **CIRCLES** (Huang and Zaruba, 2007): concentric circles about the region's centroid,
  radii ``(k - 1/2) resolution``, each a regular polygon with sides at most
  ``resolution``, joined by radial steps.
* **LMAT** (Han et al., 2013): the vertices of a lattice of equilateral triangles of side
  ``resolution``, row by row (boustrophedon); every sensor inside a triangle hears its
  three vertices, which are never collinear.

Every route is built on the polygon's bounding box and then fitted to the polygon
(:func:`clip_route`): design points outside it are moved to the nearest point of the
polygon, and the pieces of the route outside it are replaced by walks along its boundary,
so the drone never leaves its sector. Route construction is pure (functions returning
``(K, 2)`` arrays of waypoints, m); the planners only fly the result.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import shapely
from shapely.ops import nearest_points, substring

from sedmag.core.errors import ConfigError
from sedmag.core.validation import Interval, Limit, OneOf, check_fields
from sedmag.physics.radio import ground_to_slant
from sedmag.planners.base import DroneControl
from sedmag.protocol import MissionBrief, PlanGenerator

__all__ = [
    "BEACON_MODES",
    "ZcurvePlanner",
    "ScanPlanner",
    "DoubleScanPlanner",
    "HilbertPlanner",
    "CirclesPlanner",
    "LmatPlanner",
    "zcurve_route",
    "scan_route",
    "double_scan_route",
    "hilbert_route",
    "circles_route",
    "lmat_route",
    "lmat_lattice",
    "clip_route",
    "snap_points",
    "route_length",
    "beacon_schedule",
    "zpower_ranges",
    "morton_order",
    "hilbert_order",
    "quadtree_depth",
]

#: Where a static planner beacons: at the route's vertices, or every ``resolution`` m.
BEACON_MODES = ("vertices", "spacing")

_TOL = 1e-9


# --- geometry helpers -----------------------------------------------------------------


def _polygon(region: shapely.Polygon | Sequence[Sequence[float]]) -> shapely.Polygon:
    return region if isinstance(region, shapely.Polygon) else shapely.Polygon(region)


def _dedupe(points: np.ndarray, tol: float = 1e-9) -> np.ndarray:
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
    polygon = _polygon(polygon)
    out = np.asarray(points, dtype=float).copy().reshape(-1, 2)
    for k, (x, y) in enumerate(out):
        p = shapely.Point(x, y)
        if not polygon.covers(p):
            q = nearest_points(polygon, p)[0]
            out[k] = (q.x, q.y)
    return _dedupe(out)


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
    polygon = _polygon(polygon)
    route = _dedupe(np.asarray(route, dtype=float))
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
    return _dedupe(np.asarray(out))


# --- orders on a 2^n x 2^n grid --------------------------------------------------------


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


def _check_resolution(resolution_m: float) -> None:
    if not (math.isfinite(resolution_m) and resolution_m > 0):
        raise ConfigError(f"resolution={resolution_m} m must be a positive number")


# --- routes ---------------------------------------------------------------------------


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
    _check_resolution(resolution_m)
    polygon = _polygon(polygon)
    return clip_route(snap_points(_cell_centres(polygon, resolution_m, "z"), polygon),
                      polygon)


def hilbert_route(polygon: shapely.Polygon, resolution_m: float) -> np.ndarray:
    """Hilbert route through the cell centres of the recursive quadrant split.

    On a square of side ``L``: ``4**n - 1`` steps of one cell side ``L / 2**n`` (m).
    """
    _check_resolution(resolution_m)
    polygon = _polygon(polygon)
    return clip_route(snap_points(_cell_centres(polygon, resolution_m, "hilbert"),
                                  polygon), polygon)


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
    _check_resolution(resolution_m)
    polygon = _polygon(polygon)
    minx, miny, maxx, maxy = polygon.bounds
    return clip_route(_scan_lines(minx, miny, maxx, maxy, resolution_m, axis=0), polygon)


def double_scan_route(polygon: shapely.Polygon, resolution_m: float) -> np.ndarray:
    """Double-SCAN: SCAN along x, then SCAN along y, started from the corner of the
    y-scan nearest to where the x-scan ends (joined straight).

    On a box: both scans' lengths plus the join; on an ``L`` x ``L`` square with an even
    number ``m`` of lines, ``d = L / m``: ``2 (m L + (m - 1) d) + d / sqrt(2)``.
    """
    _check_resolution(resolution_m)
    polygon = _polygon(polygon)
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
    _check_resolution(resolution_m)
    polygon = _polygon(polygon)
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
    _check_resolution(resolution_m)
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
    polygon = _polygon(polygon)
    lattice = lmat_lattice(polygon.bounds, resolution_m)
    return clip_route(snap_points(lattice, polygon), polygon)


# --- beaconing ------------------------------------------------------------------------


def beacon_schedule(route: np.ndarray, resolution_m: float,
                    mode: str) -> tuple[np.ndarray, np.ndarray]:
    """Stops along ``route`` and which of them are beacon points.

    Parameters
    ----------
    route : (K, 2) waypoints, m.
    resolution_m : spacing of beacon points along the route in ``"spacing"`` mode, m.
    mode : ``"vertices"`` (beacon at every waypoint) or ``"spacing"`` (beacon at arc
        length 0, ``resolution``, ``2 resolution``, ... and at the route's end).

    Returns
    -------
    (stops, is_beacon): (S, 2) points to fly through in order, m, and (S,) booleans.
    """
    if mode not in BEACON_MODES:
        raise ConfigError(f"beacons={mode!r} is unknown; use one of {BEACON_MODES}")
    route = _dedupe(np.asarray(route, dtype=float))
    if mode == "vertices" or route.shape[0] == 1:
        return route, np.ones(route.shape[0], dtype=bool)
    stops = [route[0]]
    flags = [True]
    carried = 0.0  # arc length since the last beacon point
    for a, b in zip(route[:-1], route[1:], strict=True):
        seg = float(np.linalg.norm(b - a))
        t = resolution_m - carried
        while t < seg - 1e-9:
            stops.append(a + (b - a) * (t / seg))
            flags.append(True)
            t += resolution_m
        carried = seg - (t - resolution_m)
        stops.append(b)
        flags.append(False)
    flags[-1] = True
    return np.asarray(stops), np.asarray(flags)


def zpower_ranges(points: np.ndarray, altitude_m: float, floor_m: float,
                  ceiling_m: float) -> np.ndarray:
    """Z-power transmit-power rule: slant range (m) per beacon point.

    At beacon point ``i`` the drone uses the least power whose range reaches the
    previous and the next beacon point (ground distance ``g_i = max(|p_i - p_{i-1}|,
    |p_i - p_{i+1}|)``, slant ``sqrt(g_i**2 + h**2)``), clipped to ``[floor_m,
    ceiling_m]``.

    Parameters
    ----------
    points : (B, 2) beacon points in flight order, m.
    altitude_m : flight altitude, m.
    floor_m, ceiling_m : least and largest slant range, m.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if points.shape[0] < 2:
        return np.full(points.shape[0], floor_m)
    gaps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    reach = np.maximum(np.r_[0.0, gaps], np.r_[gaps, 0.0])
    return np.clip(ground_to_slant(reach, altitude_m), floor_m, ceiling_m)


# --- planners -------------------------------------------------------------------------


def _fly(brief: MissionBrief, route: np.ndarray, resolution_m: float, mode: str,
         ranges: np.ndarray | float, extra: dict[str, Any]) -> PlanGenerator:
    """Fly ``route`` from the brief's start, beaconing per the schedule."""
    drone = DroneControl(brief)
    stops, is_beacon = beacon_schedule(route, resolution_m, mode)
    n_beacons = int(is_beacon.sum())
    ranges = np.broadcast_to(np.asarray(ranges, dtype=float), (n_beacons,))
    approach = math.dist(brief.start, (float(stops[0][0]), float(stops[0][1])))
    b = 0
    for point, beacon in zip(stops, is_beacon, strict=True):
        yield from drone.move(point)
        if beacon:
            yield from drone.beacon(float(ranges[b]))
            b += 1
    facts = {"route_length_m": route_length(route), "approach_m": approach,
             "planned_beacon_points": n_beacons, "resolution_m": resolution_m,
             "beacons": mode, "mean_beacon_range_m": float(np.mean(ranges)) if b else 0.0}
    facts.update(extra)
    return facts


#: The most route points a static planner may lay over one sector: (sector side /
#: resolution)^2 at most this (a 100 m sector: resolution >= 0.2 m). Finer routes would
#: take minutes to build and far more actions than any mission allows.
MAX_ROUTE_POINTS = 250_000


def _options(brief: MissionBrief, resolution_m: float | None,
             beacon_range_m: float | None) -> tuple[float, float]:
    res = brief.sensor_range_m if resolution_m is None else resolution_m
    _check_resolution(res)
    minx, miny, maxx, maxy = shapely.Polygon(brief.sector).bounds
    side = max(maxx - minx, maxy - miny)
    if (side / res) ** 2 > MAX_ROUTE_POINTS:
        raise ConfigError(
            f"planner option resolution_m={res:g} over a {side:.4g} m sector gives about "
            f"{(side / res) ** 2:.2g} route points (at most {MAX_ROUTE_POINTS}); use "
            f"resolution_m >= {side / math.sqrt(MAX_ROUTE_POINTS):.3g}")
    rng_m = brief.sensor_range_m if beacon_range_m is None else beacon_range_m
    if not 0 < rng_m:
        raise ConfigError(f"beacon_range_m={beacon_range_m} must be > 0 m")
    return res, min(rng_m, brief.max_range_m)


@dataclass(frozen=True)
class _StaticPlanner:
    """Common options of the static paths.

    Parameters
    ----------
    resolution_m : spacing of path lines, cells and beacon points, m. ``None``: the
        sensor range (``brief.sensor_range_m``, 12.59 m at the paper's values).
    beacons : ``"vertices"`` (beacon only at the route's vertices) or ``"spacing"``
        (every ``resolution_m`` along the route).
    beacon_range_m : slant range of every beacon, m. ``None``: the drone's range at the
        sensors' transmit power (the sensor range); never above the drone's maximum.
    """

    name: str = "static"
    resolution_m: float | None = None
    beacons: str = "vertices"
    beacon_range_m: float | None = None

    limits: ClassVar[dict[str, Limit]] = {
        "resolution_m": Interval(0, 1e7, closed="right", unit="m"),
        "beacons": OneOf(BEACON_MODES),
        "beacon_range_m": Interval(0, 1e7, closed="right", unit="m"),
    }

    def __post_init__(self) -> None:
        check_fields(self, owner=f"planner {self.name!r}")

    def route(self, brief: MissionBrief, resolution_m: float) -> np.ndarray:
        """The route over the brief's sector, m."""
        raise NotImplementedError

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        """Fly the route over ``brief.sector``; ``rng`` is unused (the path is fixed)."""
        res, beacon_range = _options(brief, self.resolution_m, self.beacon_range_m)
        route = self.route(brief, res)
        return _fly(brief, route, res, self.beacons, beacon_range, {})


@dataclass(frozen=True)
class ZcurvePlanner(_StaticPlanner):
    """Z-curve with Z-power transmit-power control (see :func:`zcurve_route`,
    :func:`zpower_ranges`).

    Parameters
    ----------
    power_control : apply the Z-power rule (default); else every beacon uses
        ``beacon_range_m``. The rule's floor is ``beacon_range_m`` (default: the sensor
        range), its ceiling the drone's maximum range.
    """

    name: str = "zcurve"
    power_control: bool = True

    def route(self, brief: MissionBrief, resolution_m: float) -> np.ndarray:
        return zcurve_route(shapely.Polygon(brief.sector), resolution_m)

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        """Fly the Z-curve of ``brief.sector`` with Z-power ranges."""
        res, floor = _options(brief, self.resolution_m, self.beacon_range_m)
        route = self.route(brief, res)
        stops, is_beacon = beacon_schedule(route, res, self.beacons)
        if self.power_control:
            ranges = zpower_ranges(stops[is_beacon], brief.drone_config.altitude_m, floor,
                                   brief.max_range_m)
        else:
            ranges = np.full(int(is_beacon.sum()), floor)
        return _fly(brief, route, res, self.beacons, ranges,
                    {"power_control": self.power_control})


@dataclass(frozen=True)
class ScanPlanner(_StaticPlanner):
    """SCAN (see :func:`scan_route`); beacons every ``resolution_m`` by default."""

    name: str = "scan"
    beacons: str = "spacing"

    def route(self, brief: MissionBrief, resolution_m: float) -> np.ndarray:
        return scan_route(shapely.Polygon(brief.sector), resolution_m)


@dataclass(frozen=True)
class DoubleScanPlanner(_StaticPlanner):
    """Double-SCAN (see :func:`double_scan_route`); beacons every ``resolution_m``."""

    name: str = "double-scan"
    beacons: str = "spacing"

    def route(self, brief: MissionBrief, resolution_m: float) -> np.ndarray:
        return double_scan_route(shapely.Polygon(brief.sector), resolution_m)


@dataclass(frozen=True)
class HilbertPlanner(_StaticPlanner):
    """HILBERT (see :func:`hilbert_route`); beacons at the cell centres."""

    name: str = "hilbert"

    def route(self, brief: MissionBrief, resolution_m: float) -> np.ndarray:
        return hilbert_route(shapely.Polygon(brief.sector), resolution_m)


@dataclass(frozen=True)
class CirclesPlanner(_StaticPlanner):
    """CIRCLES (see :func:`circles_route`); beacons at the polygons' vertices, at most
    ``resolution_m`` apart along each circle."""

    name: str = "circles"

    def route(self, brief: MissionBrief, resolution_m: float) -> np.ndarray:
        return circles_route(shapely.Polygon(brief.sector), resolution_m)


@dataclass(frozen=True)
class LmatPlanner(_StaticPlanner):
    """LMAT (see :func:`lmat_route`); beacons at the lattice points.

    ``beacon_range_m`` defaults here to the slant range that covers one triangle side on
    the ground (``sqrt(resolution**2 + h**2)``), so that every sensor inside a triangle
    hears its three vertices; never above the drone's maximum.
    """

    name: str = "lmat"

    def route(self, brief: MissionBrief, resolution_m: float) -> np.ndarray:
        return lmat_route(shapely.Polygon(brief.sector), resolution_m)

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        """Fly the lattice of ``brief.sector``."""
        res, beacon_range = _options(brief, self.resolution_m, self.beacon_range_m)
        if self.beacon_range_m is None:
            beacon_range = min(float(ground_to_slant(res, brief.drone_config.altitude_m)),
                               brief.max_range_m)
        return _fly(brief, self.route(brief, res), res, self.beacons, beacon_range, {})
