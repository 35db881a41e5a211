"""Lower bounds on a mission's path, from the true positions: the yardstick of
``path_lower_bound_m`` (docs/bounds.md has the proofs).

A mission that localizes every sensor from beacons that reach a ground distance of at
most ``r`` must fly a path (the union of its drones' ground tracks, each from its start)
that comes within ``r`` of every sensor. Three bounds on the length ``L`` of any such
path hold; :func:`path_lower_bound` takes the largest:

- the covering bound (:func:`covering_bound`): with ``delta`` the sensors' covering radius
  over the region (:func:`covering_radius`), the path's ``(r + delta)``-neighbourhood
  covers the region, so ``L >= (A - k pi (r + delta)^2) / (2 (r + delta))`` for ``k``
  drones (``k = 1``: one path);
- the same over the union of the disks of radius ``d`` about the sensors, for the best
  ``d`` (:func:`hole_covering_bound`): no region needed, and strong where the field has
  holes (which make ``delta`` large);
- the spanning-tree bound (:func:`spanning_tree_bound`): the points where the path first
  serves its sensors, in time order, are at least ``|s_a - s_b| - 2 r`` apart, so ``L >=
  max(0, d(start, S) - r) + sum over the edges e of the sensors' Euclidean minimum
  spanning tree of max(0, |e| - 2 r)`` for one drone (and two forms for ``k`` drones).

Only the simulator computes them (the truth side); nothing in :mod:`sedmag.protocol`
carries them, so a planner never sees one.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial import Delaunay, QhullError, Voronoi, cKDTree

__all__ = ["PathBound", "covering_bound", "covering_radius", "emst_lengths",
           "hole_covering_bound", "path_lower_bound", "spanning_tree_bound",
           "union_area_lower"]

#: Relative safety margin added to the computed covering radius: the Voronoi vertices and
#: the edge crossings are floating-point points, so the distance evaluated at them may be
#: short of the true maximum by a few ulps; a larger delta only lowers the covering bound.
_DELTA_MARGIN = 1e-9

#: The most nearly collinear sensors whose Voronoi diagram is replaced by every bisector
#: and circumcentre (when Qhull cannot build it).
_BRUTE_MAX = 120

#: The most grid cells of the union-of-disks area (:func:`union_area_lower`).
_MAX_CELLS = 2_000_000


@dataclass(frozen=True)
class PathBound:
    """The lower bound on a mission's path and its parts (m).

    Attributes
    ----------
    lower_bound_m : the largest of ``covering_m``, ``hole_covering_m`` and
        ``spanning_tree_m``.
    covering_m : the covering bound over the region (0 when the region is small for the
        range).
    hole_covering_m : the covering bound over the disks about the sensors
        (:func:`hole_covering_bound`): stronger where the field has holes.
    hole_radius_m : the disks' radius that gave ``hole_covering_m``.
    spanning_tree_m : the spanning-tree bound.
    covering_radius_m : ``delta``, the largest distance from a point of the region to its
        nearest sensor.
    range_m : ``r``, the ground reach the bound assumes.
    drones : ``k``, the number of paths.
    """

    lower_bound_m: float
    covering_m: float
    hole_covering_m: float
    hole_radius_m: float
    spanning_tree_m: float
    covering_radius_m: float
    range_m: float
    drones: int


def _unique(points: np.ndarray) -> np.ndarray:
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    return np.unique(pts, axis=0)


def _polygon_vertices(region: shapely.Geometry) -> np.ndarray:
    return shapely.get_coordinates(shapely.boundary(region))


def _collinear(pts: np.ndarray) -> bool:
    if len(pts) < 3:
        return True
    centred = pts - pts.mean(axis=0)
    s = np.linalg.svd(centred, compute_uv=False)
    return bool(s[1] <= 1e-12 * max(s[0], 1e-300))


def _bisector(a: np.ndarray, b: np.ndarray, far: float) -> np.ndarray:
    """The perpendicular bisector of ``a`` and ``b`` as a segment of half-length ``far``."""
    t = (b - a) / np.linalg.norm(b - a)
    n = np.array([-t[1], t[0]])
    mid = (a + b) / 2.0
    return np.array([mid - far * n, mid + far * n])


def _voronoi_candidates(pts: np.ndarray, centre: np.ndarray,
                        far: float) -> tuple[np.ndarray, np.ndarray]:
    """The Voronoi diagram's edges as segments (rays cut at distance ``far``) and its
    vertices; ``far`` is at least the diameter of the points and the region together,
    ``centre`` a point among them. Any superset of them is as good (only points inside
    the region are kept, and the distance to the nearest sensor is evaluated there)."""
    if _collinear(pts):  # the cells are slabs between consecutive points on the line
        order = np.argsort(pts @ (pts[-1] - pts[0]))
        return (np.array([_bisector(pts[a], pts[b], far)
                          for a, b in zip(order[:-1], order[1:], strict=True)]),
                np.zeros((0, 2)))
    try:
        vor = Voronoi(pts)
    except QhullError:  # nearly collinear: every bisector and every circumcentre
        if len(pts) > _BRUTE_MAX:
            raise ValueError(f"covering_radius: Qhull cannot build the Voronoi diagram of "
                             f"these {len(pts)} nearly collinear sensors") from None
        i, j = np.triu_indices(len(pts), 1)
        return np.array([_bisector(pts[a], pts[b], far) for a, b in zip(i, j, strict=True)]), \
            _circumcentres(pts)
    rv = np.asarray(vor.ridge_vertices)
    finite = (rv >= 0).all(axis=1)
    segments = vor.vertices[rv[finite]]
    # a ray from its finite vertex, perpendicular to p-q: both directions are kept (no
    # test of which way the ray points can go wrong), long enough to cross the region
    # from a vertex however far (nearly collinear sensors put it far out)
    start = vor.vertices[rv[~finite].max(axis=1)]
    rp = vor.ridge_points[~finite]
    t = pts[rp[:, 1]] - pts[rp[:, 0]]
    n = np.column_stack([-t[:, 1], t[:, 0]]) / np.linalg.norm(t, axis=1)[:, None]
    reach = (far + np.linalg.norm(start - centre, axis=1))[:, None]
    rays = np.stack([start - reach * n, start + reach * n], axis=1)
    return np.concatenate([segments, rays]), vor.vertices


def _circumcentres(pts: np.ndarray) -> np.ndarray:
    """Circumcentres of every non-degenerate triple of ``pts``."""
    i, j, k = np.array(list(itertools.combinations(range(len(pts)), 3))).reshape(-1, 3).T
    a, b, c = pts[i], pts[j], pts[k]
    d = 2.0 * (a[:, 0] * (b[:, 1] - c[:, 1]) + b[:, 0] * (c[:, 1] - a[:, 1])
               + c[:, 0] * (a[:, 1] - b[:, 1]))
    ok = np.abs(d) > 1e-12
    a2, b2, c2 = (a * a).sum(1), (b * b).sum(1), (c * c).sum(1)
    ux = (a2 * (b[:, 1] - c[:, 1]) + b2 * (c[:, 1] - a[:, 1]) + c2 * (a[:, 1] - b[:, 1]))
    uy = (a2 * (c[:, 0] - b[:, 0]) + b2 * (a[:, 0] - c[:, 0]) + c2 * (b[:, 0] - a[:, 0]))
    return np.column_stack([ux[ok] / d[ok], uy[ok] / d[ok]])


def covering_radius(positions: np.ndarray, region: shapely.Geometry) -> float:
    """The sensors' covering radius over ``region``: the largest distance from a point of
    the region to its nearest sensor (the radius of the largest empty circle centred in
    the region), m.

    Exact, from the Voronoi diagram (:class:`scipy.spatial.Voronoi`): on each Voronoi cell
    the distance to the nearest sensor is the distance to the cell's own sensor, a convex
    function, so on the cell's part inside the region it peaks at a vertex of that part:
    a Voronoi vertex inside the region, a crossing of a Voronoi edge with the region's
    boundary, or a vertex of the region (holes included). The distance is evaluated at
    all of them (a KD-tree) and the largest is returned, raised by a relative ``1e-9`` so
    floating point never makes it short (a larger delta only weakens the bound).

    Parameters
    ----------
    positions : (N, 2) sensor positions, m, N >= 1 (they may lie outside the region).
    region : a polygon (or multipolygon) with positive area, m.
    """
    pts = _unique(positions)
    if len(pts) == 0:
        raise ValueError("covering_radius needs at least one sensor")
    candidates = [_polygon_vertices(region)]
    if len(pts) > 1:
        minx, miny, maxx, maxy = region.bounds
        lo = np.minimum(pts.min(axis=0), (minx, miny))
        hi = np.maximum(pts.max(axis=0), (maxx, maxy))
        far = 4.0 * float(np.hypot(*(hi - lo))) + 1.0
        lines, vertices = _voronoi_candidates(pts, (lo + hi) / 2.0, far)
        boundary = shapely.boundary(region)
        lines_g = shapely.linestrings(lines)
        hit = shapely.STRtree(lines_g).query(boundary, predicate="intersects")
        crossings = shapely.intersection(lines_g[hit], boundary)
        candidates.append(shapely.get_coordinates(crossings))
        candidates.append(vertices[shapely.intersects_xy(region, vertices[:, 0],
                                                         vertices[:, 1])])
    cand = np.concatenate([c.reshape(-1, 2) for c in candidates])
    dist, _ = cKDTree(pts).query(cand)
    delta = float(dist.max())
    scale = max(1.0, float(np.hypot(*(np.ptp(cand, axis=0)))))
    return delta + _DELTA_MARGIN * scale


def covering_bound(area_m2: float, range_m: float, delta_m: float, drones: int = 1) -> float:
    """``max(0, (A - k pi rho^2) / (2 rho))`` with ``rho = r + delta``, m.

    The ``rho``-neighbourhood of a path of length ``L`` has area at most
    ``2 rho L + pi rho^2`` (one disk at its start, and each leg adds at most its
    stadium minus the disk at its start); ``k`` paths add ``k`` disks. If the paths come
    within ``r`` of every sensor and every point of the region is within ``delta`` of a
    sensor, their ``rho``-neighbourhood covers the region: ``A <= 2 rho L + k pi rho^2``.
    """
    rho = float(range_m) + float(delta_m)
    if rho <= 0:
        raise ValueError("covering_bound needs r + delta > 0")
    return max(0.0, (float(area_m2) - drones * math.pi * rho * rho) / (2.0 * rho))


def _delaunay_edges(simplices: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The distinct edges (i < j) of a triangulation."""
    e = np.sort(np.concatenate([simplices[:, [0, 1]], simplices[:, [1, 2]],
                                simplices[:, [0, 2]]]), axis=1).astype(np.int64)
    key = np.unique(e[:, 0] * n + e[:, 1])
    return key // n, key % n


def union_area_lower(positions: np.ndarray, radii: np.ndarray, *, cell_m: float,
                     max_cells: int = _MAX_CELLS) -> np.ndarray:
    """For each radius ``d`` of ``radii``, a lower bound on the area (m^2) of the union of
    the disks of radius ``d`` about the sensors: the area of the grid cells (side
    ``cell_m``, coarsened to at most ``max_cells`` cells) whose centre lies within ``d -
    cell/sqrt(2)`` of a sensor, every point of which is within ``d`` of it. One KD-tree
    query gives every radius at once."""
    pts = _unique(positions)
    radii = np.asarray(radii, dtype=float)
    reach = float(radii.max())
    lo, hi = pts.min(axis=0) - reach, pts.max(axis=0) + reach
    h = max(float(cell_m), math.sqrt(float(np.prod(hi - lo)) / max_cells))
    xs = np.arange(lo[0] + h / 2, hi[0], h)
    ys = np.arange(lo[1] + h / 2, hi[1], h)
    dist = np.empty(0)
    tree = cKDTree(pts)
    for y0 in range(0, len(ys), 512):  # rows in chunks: memory stays small
        gx, gy = np.meshgrid(xs, ys[y0:y0 + 512])
        d, _ = tree.query(np.column_stack([gx.ravel(), gy.ravel()]),
                          distance_upper_bound=reach)
        dist = np.concatenate([dist, d[np.isfinite(d)]])
    dist.sort()
    inside = radii - h * math.sqrt(0.5) * (1.0 + 1e-9)
    return h * h * np.searchsorted(dist, inside, side="right")


def hole_covering_bound(positions: np.ndarray, range_m: float, drones: int = 1, *,
                        max_radius_m: float | None = None) -> tuple[float, float]:
    """The covering bound over the sensors' own neighbourhood, for fields with holes:
    ``max over d of (A_d - k pi (r + d)^2) / (2 (r + d))`` with ``A_d`` the area of the
    union of the disks of radius ``d`` about the sensors (a lower bound of it,
    :func:`union_area_lower`), over 64 radii up to ``max_radius_m`` (default ``3 r``).
    Every point within ``d`` of a sensor is within ``r + d`` of the path, so each ``d``
    gives a bound (the proof of :func:`covering_bound` with the union in place of the
    region); no region is needed. Returns (bound, the best d), m."""
    r = float(range_m)
    top = 3.0 * r if max_radius_m is None else float(max_radius_m)
    radii = np.linspace(top / 64, top, 64)
    area = union_area_lower(positions, radii, cell_m=r / 32)
    rho = r + radii
    values = (area - drones * math.pi * rho * rho) / (2.0 * rho)
    best = int(np.argmax(values))
    return max(0.0, float(values[best])), float(radii[best])


def emst_lengths(positions: np.ndarray) -> np.ndarray:
    """Edge lengths (m) of the Euclidean minimum spanning tree of the distinct points.

    The Delaunay triangulation contains the EMST, so the minimum spanning tree of its
    edges (:func:`scipy.sparse.csgraph.minimum_spanning_tree`) is the EMST; for collinear
    points (no triangulation) the EMST joins consecutive points along the line.
    Duplicated points are one point (their zero-length edges add nothing).
    """
    pts = _unique(positions)
    n = len(pts)
    if n < 2:
        return np.zeros(0)
    if _collinear(pts):
        direction = pts[-1] - pts[0]
        order = np.argsort(pts @ direction)
        return np.linalg.norm(np.diff(pts[order], axis=0), axis=1)
    try:
        tri = Delaunay(pts)
    except QhullError:  # pragma: no cover - only near-collinear inputs; the complete graph
        i, j = np.triu_indices(n, 1)
    else:
        i, j = _delaunay_edges(tri.simplices, n)
    w = np.linalg.norm(pts[i] - pts[j], axis=1)
    tree = minimum_spanning_tree(coo_matrix((w, (i, j)), shape=(n, n)).tocsr())
    return np.asarray(tree.data, dtype=float)


def spanning_tree_bound(positions: np.ndarray, starts: Sequence[tuple[float, float]],
                        range_m: float) -> float:
    """The spanning-tree lower bound (m) on paths from ``starts`` (one per drone) that
    come within ``range_m`` of every sensor.

    One drone: ``max(0, d(start, S) - r) + sum_e max(0, |e| - 2 r)`` over the EMST's
    edges ``e``. Order the sensors by the time the path first comes within ``r`` of each
    (its service points ``q``): the path is at least ``|start - q_1| + sum |q_j -
    q_{j+1}|``; each ``|q_a - q_b| >= |s_a - s_b| - 2 r`` and ``|start - q_1| >= d(start,
    S) - r``; the visiting order is a Hamiltonian path, a spanning tree, so its weights
    ``max(0, |e| - 2 r)`` (a non-decreasing function of the length) sum to at least the
    EMST's.

    ``k`` drones, the total over their paths: the larger of (a) ``min_j max(0, d(x_j, S) -
    r)`` plus the EMST sum without its ``k - 1`` heaviest terms (each drone's sensors form
    a Hamiltonian path, so the paths are a spanning forest of at most ``k`` trees, and at
    least one drone reaches its first sensor), and (b) the minimum spanning tree of the
    sensors plus one root joined to each sensor by ``min_j max(0, |x_j - s| - r)`` (the
    paths, joined at their starts, are a spanning tree of that graph). For ``k = 1``,
    (b) never exceeds (a), which is the formula above.
    """
    pts = _unique(positions)
    x = np.asarray(starts, dtype=float).reshape(-1, 2)
    k = len(x)
    if len(pts) == 0 or k == 0:
        raise ValueError("spanning_tree_bound needs sensors and at least one start")
    r = float(range_m)
    w = np.sort(np.maximum(0.0, emst_lengths(pts) - 2.0 * r))[::-1]
    first = np.maximum(0.0, cKDTree(pts).query(x)[0] - r)
    forest = math.fsum(w[k - 1:])
    bound_a = float(first.min()) + forest
    if k == 1:
        return bound_a
    return max(bound_a, _rooted_tree(pts, x, r))


def _rooted_tree(pts: np.ndarray, starts: np.ndarray, r: float) -> float:
    """Minimum spanning tree weight of the sensors plus a root joined to each sensor at
    ``min_j max(0, |x_j - s| - r)``, sensor pairs at ``max(0, |e| - 2 r)``; the pairs
    need only the EMST's edges (every other pair has an EMST path of no heavier edges)."""
    n = len(pts)
    if n < 2:
        i = j = np.zeros(0, dtype=int)
    elif _collinear(pts):
        order = np.argsort(pts @ (pts[-1] - pts[0]))
        i, j = order[:-1], order[1:]
    else:
        i, j = _delaunay_edges(Delaunay(pts).simplices, n)
    pair_w = np.maximum(0.0, np.linalg.norm(pts[i] - pts[j], axis=1) - 2.0 * r)
    d = np.sqrt(((pts[:, None, :] - starts[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
    root_w = np.maximum(0.0, d - r)
    # every spanning tree has n edges here: a constant added to each keeps the tree and
    # keeps zero weights from reading as missing edges
    rows = np.concatenate([i, np.full(n, n)])
    cols = np.concatenate([j, np.arange(n)])
    data = np.concatenate([pair_w, root_w]) + 1.0
    tree = minimum_spanning_tree(coo_matrix((data, (rows, cols)), shape=(n + 1, n + 1)).tocsr())
    return max(0.0, math.fsum(tree.data) - n)


def path_lower_bound(positions: np.ndarray, region: shapely.Geometry,
                     starts: Sequence[tuple[float, float]], range_m: float) -> PathBound:
    """The largest of the covering bounds and the spanning-tree bound on the total length of
    paths from ``starts`` (one per drone) that come within ``range_m`` of every sensor of
    ``positions`` (m); see the module notes and docs/bounds.md."""
    delta = covering_radius(positions, region)
    k = len(starts)
    cover = covering_bound(float(region.area), range_m, delta, k)
    holes, radius = hole_covering_bound(positions, range_m, k)
    tree = spanning_tree_bound(positions, starts, range_m)
    return PathBound(lower_bound_m=max(cover, holes, tree), covering_m=cover,
                     hole_covering_m=holes, hole_radius_m=radius, spanning_tree_m=tree,
                     covering_radius_m=delta, range_m=float(range_m), drones=k)
