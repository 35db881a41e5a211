"""Random sensor fields: the layouts grown, uniform, clustered and hotspot.

Layouts
-------
``uniform``
    Independent uniform points in the region polygon (rejection from its bounding box).
``grown`` (the default)
    A connected growth process: the first sensor is uniform in the region; each next one
    is uniform among the points of the region within sensor range of a sensor already
    placed (rejection sampling). Every field is connected by construction, its density
    is uneven at low counts (the paper deploys "non-uniformly" and assumes a connected
    graph) and tends to uniform as the count grows. A compiled kernel tests the candidates in draw
    order against a grid of the placed points: 100,000 sensors in well under a second.
    (Since issue 13; the process is the same as before, but the same seed gives another
    field than the earlier KD-tree loop, which drew candidates in batches of 16 and kept
    only the first hit of each.) Measured: 0 of 300 uniform fields of
    80 sensors in 100 m x 100 m at range 12.59 m were connected, so uniform fields cannot
    serve the paper's lowest density.
``clustered``
    A Thomas cluster process, the usual model of non-uniform drops: cluster centres are
    uniform in the region, one per ``cluster_size`` sensors (default 20); each sensor is
    a Gaussian offset (standard deviation ``cluster_spread_m``, default 8 m) from a
    centre chosen uniformly at random; offsets that leave the region are redrawn.
``hotspot``
    One dense spot in a sparse field (the paper's case for balancing, Sec. III-C, where
    one drone's sector holds far more sensors than the others): half the sensors
    (``HOTSPOT_SHARE``) are grown inside a disc of radius ``HOTSPOT_RADIUS_FRACTION``
    times the square root of the region's area (0.2: 20 m in 100 m x 100 m, an eighth of
    the area) about a centre uniform in the region, clipped to the region; the others
    are grown over the whole region. The two sets are drawn in that order and shuffled,
    so a sensor's index says nothing of where it lies.

Every generator loop is bounded: the rejection loops give up after a fixed number of
rounds, and the grown layout after a budget of random draws that is set from the
region's size in sensor footprints (refused at once when even that budget would be too
large, e.g. 60 sensors in a 1e6 m x 1e6 m square); each bound is named in its error.

The paper assumes the sensor graph is connected. Generators therefore redraw until the
unit-disk graph at the sensor range is connected, at most ``max_resamples`` times, then
fail with a :class:`~sedmag.core.errors.DeploymentError` that says what to change. The
resulting fields are connected fields, i.e. drawn *conditioned on* connectivity.
"""

from __future__ import annotations

import logging
import math

import numba
import numpy as np
import shapely
from scipy.spatial import cKDTree

from sedmag.core.config import MAX_LINKS
from sedmag.core.errors import DeploymentError
from sedmag.field.deployment import Deployment, is_connected, link_count, unit_disk_graph

__all__ = ["uniform_positions", "clustered_positions", "hotspot_positions", "grown_positions",
           "generate_deployment", "growth_budget", "MAX_GROWTH_DRAWS"]

log = logging.getLogger(__name__)

#: Rounds of a rejection loop (uniform points in a polygon, cluster offsets) before it
#: gives up; one or two rounds suffice for any polygon of positive area.
MAX_REJECTION_ROUNDS = 1000


#: The largest number of random candidates the grown layout may draw (about a minute).
MAX_GROWTH_DRAWS = 20_000_000


#: The hotspot layout's share of sensors in its dense disc.
HOTSPOT_SHARE = 0.5


#: The hotspot disc's radius over the square root of the region's area.
HOTSPOT_RADIUS_FRACTION = 0.2


def uniform_positions(n: int, region: shapely.Polygon, rng: np.random.Generator) -> np.ndarray:
    """``n`` independent uniform points (m) in ``region``, as an (n, 2) array."""
    minx, miny, maxx, maxy = region.bounds
    fill = region.area / ((maxx - minx) * (maxy - miny))
    out = np.empty((0, 2))
    for _ in range(MAX_REJECTION_ROUNDS):
        if out.shape[0] >= n:
            return out[:n]
        batch = int(math.ceil((n - out.shape[0]) / fill * 1.2)) + 8
        pts = rng.uniform((minx, miny), (maxx, maxy), size=(batch, 2))
        out = np.vstack([out, pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])]])
    if out.shape[0] >= n:
        return out[:n]
    raise DeploymentError(f"could not place {n} uniform points in the region in "
                          f"{MAX_REJECTION_ROUNDS} rounds (it fills {fill:.2g} of its "
                          f"bounding box); use a less thin region")


def clustered_positions(n: int, region: shapely.Polygon, rng: np.random.Generator, *,
                        cluster_size: int = 20, cluster_spread_m: float = 8.0) -> np.ndarray:
    """``n`` points (m) of a Thomas cluster process in ``region`` (see module notes)."""
    centres = uniform_positions(max(1, round(n / cluster_size)), region, rng)
    out = np.empty((0, 2))
    for _ in range(MAX_REJECTION_ROUNDS):
        if out.shape[0] >= n:
            return out[:n]
        k = n - out.shape[0]
        pts = centres[rng.integers(0, len(centres), size=k)]
        pts = pts + rng.normal(0.0, cluster_spread_m, size=(k, 2))
        out = np.vstack([out, pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])]])
    if out.shape[0] >= n:
        return out[:n]
    raise DeploymentError(f"clustered layout: placed {out.shape[0]} of {n} sensors in "
                          f"{MAX_REJECTION_ROUNDS} rounds of redrawing offsets that left the "
                          f"region; use a wider region or the uniform layout")


def hotspot_positions(n: int, region: shapely.Polygon, rng: np.random.Generator, *,
                      range_m: float) -> np.ndarray:
    """``n`` points (m) of the hotspot layout (see module notes)."""
    centre = uniform_positions(1, region, rng)[0]
    radius = HOTSPOT_RADIUS_FRACTION * math.sqrt(region.area)
    disc = shapely.Point(centre).buffer(radius, quad_segs=32).intersection(region)
    if disc.geom_type != "Polygon":  # a thin region cut the disc in parts: keep the first
        disc = max(getattr(disc, "geoms", [disc]), key=lambda g: g.area)
    dense = int(round(HOTSPOT_SHARE * n))
    parts = [grown_positions(dense, disc, rng, range_m=range_m)] if dense else []
    if n - dense:
        parts.append(grown_positions(n - dense, region, rng, range_m=range_m))
    return np.vstack(parts)[rng.permutation(n)]


def growth_budget(n: int, area_m2: float, range_m: float) -> int:
    """Random candidates the grown layout may draw for ``n`` sensors (see module notes).

    Placing the ``k``-th sensor takes about ``F / k`` draws while the placed disks do not
    overlap, where ``F = area / (pi r^2)`` is the region's size in sensor footprints, so
    the whole field takes about ``F (1 + ln n)``; the budget is 20 times that, plus 100
    draws per sensor.
    """
    footprints = max(area_m2 / (math.pi * range_m * range_m), 1.0)
    return int(min(20 * footprints * (1 + math.log(max(n, 1))) + 100 * n, 1e18))


def grown_positions(n: int, region: shapely.Polygon, rng: np.random.Generator, *,
                    range_m: float) -> np.ndarray:
    """``n`` points (m) of the connected growth process (see module notes).

    Candidates are drawn uniform in the region in large chunks and tested one after
    another, in draw order, by a compiled kernel against a grid of cells at least one
    range wide holding the points placed so far (:func:`_grow_kernel`): the first candidate
    within range of a placed point is placed, and the next candidates are tested against
    the grown set. That is the process of the module notes exactly (a candidate drawn after
    a placement sees it), with no per-candidate Python work: O(draws + n) in all.
    """
    budget = growth_budget(n, region.area, range_m)
    if budget > MAX_GROWTH_DRAWS:
        raise DeploymentError(
            f"grown layout: a region of {region.area:.3g} m^2 is "
            f"{region.area / (math.pi * range_m**2):.3g} sensor footprints (range "
            f"{range_m:.2f} m); growing {n} sensors there would take about {budget:.2g} "
            f"random draws (limit {MAX_GROWTH_DRAWS:.2g}); use a smaller region or a denser "
            f"field")
    out = np.empty((n, 2))
    out[0] = uniform_positions(1, region, rng)[0]
    minx, miny, maxx, maxy = region.bounds
    # cells at least one range wide, at most about _GROW_MAX_CELLS of them
    cell = max(range_m, math.sqrt((maxx - minx) * (maxy - miny) / _GROW_MAX_CELLS), 1e-9)
    nx = int((maxx - minx) // cell) + 1
    ny = int((maxy - miny) // cell) + 1
    head = np.full(nx * ny, -1, dtype=np.int64)
    nxt = np.full(n, -1, dtype=np.int64)
    origin = np.array([minx, miny])
    placed = _grow_kernel(out, 0, 1, np.empty((0, 2)), head, nxt, origin, cell, nx, ny,
                          range_m * range_m)[0]
    draws = 0
    while placed < n:
        if draws >= budget:
            raise DeploymentError(
                f"grown layout: placed {placed} of {n} sensors in {budget} random draws "
                f"(the bound for this region and range); use a smaller region")
        size = int(min(budget - draws, max(4096, 4 * (n - placed))))
        cands = uniform_positions(size, region, rng)
        placed, used = _grow_kernel(out, placed, n, cands, head, nxt, origin, cell, nx, ny,
                                    range_m * range_m)
        draws += used
    return out


_GROW_MAX_CELLS = 1_000_000  # grid cells of the grown layout's kernel (8 MB of heads)


@numba.njit(cache=True, nogil=True)
def _grow_kernel(out: np.ndarray, placed: int, n: int, cands: np.ndarray, head: np.ndarray,
                 nxt: np.ndarray, origin: np.ndarray, cell: float, nx: int, ny: int,
                 r2: float) -> tuple[int, int]:
    """Test ``cands`` in order; place each within sqrt(r2) of a placed point, until ``n``.

    The grid ``head``/``nxt`` (a linked list of point indices per cell) is updated in
    place; the first call, with no candidates, only files ``out[:n]`` into it (used to
    file the first point). Returns (points placed, candidates consumed).
    """
    if cands.shape[0] == 0:
        for i in range(placed, n):
            cx = int((out[i, 0] - origin[0]) // cell)
            cy = int((out[i, 1] - origin[1]) // cell)
            c = min(max(cy, 0), ny - 1) * nx + min(max(cx, 0), nx - 1)
            nxt[i] = head[c]
            head[c] = i
        return n, 0
    used = 0
    for k in range(cands.shape[0]):
        if placed >= n:
            break
        used += 1
        x, y = cands[k, 0], cands[k, 1]
        cx = min(max(int((x - origin[0]) // cell), 0), nx - 1)
        cy = min(max(int((y - origin[1]) // cell), 0), ny - 1)
        hit = False
        for gy in range(max(cy - 1, 0), min(cy + 2, ny)):
            for gx in range(max(cx - 1, 0), min(cx + 2, nx)):
                j = head[gy * nx + gx]
                while j >= 0:
                    dx, dy = out[j, 0] - x, out[j, 1] - y
                    if dx * dx + dy * dy <= r2:
                        hit = True
                        break
                    j = nxt[j]
                if hit:
                    break
            if hit:
                break
        if hit:
            out[placed, 0], out[placed, 1] = x, y
            c = cy * nx + cx
            nxt[placed] = head[c]
            head[c] = placed
            placed += 1
    return placed, used


def generate_deployment(n: int, region: shapely.Polygon, layout: str, range_m: float,
                        rng: np.random.Generator, *, max_resamples: int = 100) -> Deployment:
    """Draw a connected deployment of ``n`` sensors (see module notes).

    Raises
    ------
    DeploymentError
        If ``n < 1``, or no connected field was drawn in ``max_resamples`` tries.
    """
    if n < 1:
        raise DeploymentError(f"sensors={n}: a deployment needs at least 1 sensor")
    draws = {"grown": lambda k, reg, g: grown_positions(k, reg, g, range_m=range_m),
             "uniform": uniform_positions, "clustered": clustered_positions,
             "hotspot": lambda k, reg, g: hotspot_positions(k, reg, g, range_m=range_m)}
    draw = draws.get(layout)
    if draw is None:
        raise DeploymentError(f"layout={layout!r} is unknown; use one of {', '.join(draws)}")
    for _ in range(max_resamples):
        positions = draw(n, region, rng)
        # counted before the links are built: a clustered or hotspot field has more than
        # the uniform estimate checked before the draw (expected_links)
        tree = cKDTree(positions)
        links = link_count(tree, range_m)
        if links > MAX_LINKS:
            raise DeploymentError(
                f"the {layout} field of {n} sensors has {links} neighbour links at "
                f"range {range_m:.2f} m; at most {MAX_LINKS} are supported: use fewer "
                f"sensors or a larger region")
        graph = unit_disk_graph(positions, range_m, tree=tree)
        if is_connected(graph):
            return Deployment(np.arange(n, dtype=np.int64), positions, region)
        log.debug("the %s field of %d sensors is not connected; drawn again", layout, n)
    density = n / region.area
    raise DeploymentError(
        f"no connected {layout} deployment of {n} sensors (density {density:.4f}/m^2, "
        f"range {range_m:.2f} m) in {max_resamples} tries; use more sensors, a smaller "
        f"region, or the 'grown' layout")
