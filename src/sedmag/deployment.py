"""Sensor fields: regions, generators (uniform, clustered), file loading, connectivity.

A :class:`Deployment` holds *true* positions. Only the simulator reads it; planners never
receive one (see :mod:`sedmag.simulator`).

Layouts
-------
``uniform``
    Independent uniform points in the region polygon (rejection from its bounding box).
``grown`` (the default)
    A connected growth process: the first sensor is uniform in the region; each next one
    is uniform among the points of the region within sensor range of a sensor already
    placed (rejection sampling). Every field is connected by construction, its density
    is uneven at low counts (the paper deploys "non-uniformly" and assumes a connected
    graph) and tends to uniform as the count grows. Measured: 0 of 300 uniform fields of
    80 sensors in 100 m x 100 m at range 12.59 m were connected, so uniform fields cannot
    serve the paper's lowest density.
``clustered``
    A Thomas cluster process, the usual model of non-uniform drops: cluster centres are
    uniform in the region, one per ``cluster_size`` sensors (default 20); each sensor is
    a Gaussian offset (standard deviation ``cluster_spread_m``, default 8 m) from a
    centre chosen uniformly at random; offsets that leave the region are redrawn.

The paper assumes the sensor graph is connected. Generators therefore redraw until the
unit-disk graph at the sensor range is connected, at most ``max_resamples`` times, then
fail with a :class:`~sedmag.errors.DeploymentError` that says what to change. The
resulting fields are connected fields, i.e. drawn *conditioned on* connectivity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from sedmag.errors import DeploymentError

__all__ = [
    "Deployment",
    "uniform_positions",
    "clustered_positions",
    "grown_positions",
    "load_deployment",
    "checked_deployment",
    "generate_deployment",
    "unit_disk_graph",
    "is_connected",
]


@dataclass(frozen=True, eq=False)
class Deployment:
    """True sensor positions in a region.

    Attributes
    ----------
    ids : (N,) int64, the sensors' identifiers (file ids, or 0..N-1 when generated).
    positions : (N, 2) float64, true ground positions, m.
    region : the monitoring region polygon (shapely), m.
    """

    ids: np.ndarray
    positions: np.ndarray
    region: shapely.Polygon

    def __post_init__(self) -> None:
        self.ids.setflags(write=False)
        self.positions.setflags(write=False)

    @property
    def size(self) -> int:
        """Number of sensors."""
        return int(self.positions.shape[0])


def uniform_positions(n: int, region: shapely.Polygon, rng: np.random.Generator) -> np.ndarray:
    """``n`` independent uniform points (m) in ``region``, as an (n, 2) array."""
    minx, miny, maxx, maxy = region.bounds
    fill = region.area / ((maxx - minx) * (maxy - miny))
    out = np.empty((0, 2))
    while out.shape[0] < n:
        batch = int(math.ceil((n - out.shape[0]) / fill * 1.2)) + 8
        pts = rng.uniform((minx, miny), (maxx, maxy), size=(batch, 2))
        out = np.vstack([out, pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])]])
    return out[:n]


def clustered_positions(n: int, region: shapely.Polygon, rng: np.random.Generator, *,
                        cluster_size: int = 20, cluster_spread_m: float = 8.0) -> np.ndarray:
    """``n`` points (m) of a Thomas cluster process in ``region`` (see module notes)."""
    centres = uniform_positions(max(1, round(n / cluster_size)), region, rng)
    out = np.empty((0, 2))
    while out.shape[0] < n:
        k = n - out.shape[0]
        pts = centres[rng.integers(0, len(centres), size=k)]
        pts = pts + rng.normal(0.0, cluster_spread_m, size=(k, 2))
        out = np.vstack([out, pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])]])
    return out[:n]


def grown_positions(n: int, region: shapely.Polygon, rng: np.random.Generator, *,
                    range_m: float, batch: int = 16) -> np.ndarray:
    """``n`` points (m) of the connected growth process (see module notes).

    A KD-tree over the points placed so far is rebuilt whenever 256 new points have
    arrived; candidates are checked against it and, by brute force, against the newer
    points, so the cost stays O(n log n) in practice.
    """
    out = np.empty((n, 2))
    out[0] = uniform_positions(1, region, rng)[0]
    placed, tree, in_tree = 1, cKDTree(out[:1]), 1
    r2 = range_m * range_m
    while placed < n:
        cands = uniform_positions(batch, region, rng)
        near, _ = tree.query(cands, distance_upper_bound=range_m)
        ok = np.isfinite(near)
        if in_tree < placed:
            recent = out[in_tree:placed]
            d2 = ((cands[:, None, :] - recent[None, :, :]) ** 2).sum(axis=2)
            ok |= (d2 <= r2).any(axis=1)
        hits = np.flatnonzero(ok)
        if hits.size:
            out[placed] = cands[hits[0]]
            placed += 1
            if placed - in_tree >= 256:
                tree, in_tree = cKDTree(out[:placed]), placed
    return out


def unit_disk_graph(positions: np.ndarray, range_m: float) -> csr_matrix:
    """Symmetric CSR adjacency (weights = true distances, m) of sensors within ``range_m``.

    Built with a KD-tree (``query_pairs``): O(N log N), no N x N matrix.
    """
    n = positions.shape[0]
    pairs = cKDTree(positions).query_pairs(range_m, output_type="ndarray")
    if pairs.size == 0:
        return csr_matrix((n, n))
    i, j = pairs[:, 0], pairs[:, 1]
    w = np.maximum(np.linalg.norm(positions[i] - positions[j], axis=1), 1e-9)
    m = coo_matrix((np.concatenate([w, w]), (np.concatenate([i, j]), np.concatenate([j, i]))),
                   shape=(n, n))
    return m.tocsr()


def is_connected(graph: csr_matrix) -> bool:
    """Whether the undirected graph has a single connected component."""
    if graph.shape[0] <= 1:
        return True
    count, _ = connected_components(graph, directed=False)
    return count == 1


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
             "uniform": uniform_positions, "clustered": clustered_positions}
    draw = draws.get(layout)
    if draw is None:
        raise DeploymentError(f"layout={layout!r} is unknown; use one of {', '.join(draws)}")
    for _ in range(max_resamples):
        positions = draw(n, region, rng)
        if is_connected(unit_disk_graph(positions, range_m)):
            return Deployment(np.arange(n, dtype=np.int64), positions, region)
    density = n / region.area
    raise DeploymentError(
        f"no connected {layout} deployment of {n} sensors (density {density:.4f}/m^2, "
        f"range {range_m:.2f} m) in {max_resamples} tries; use more sensors, a smaller "
        f"region, or the 'grown' layout")


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def load_deployment(path: str | Path, range_m: float, *,
                    region: shapely.Polygon | None = None) -> Deployment:
    """Load ``id x y`` rows (whitespace or comma separated, ``#`` comments) from ``path``.

    A first row of three non-numeric names (a CSV header such as ``id,x,y``) is skipped.

    The region defaults to the bounding box of the sensors, padded by one sensor range
    so that static planners and searches have room around the outermost sensors.

    Raises
    ------
    DeploymentError
        For a missing, empty or malformed file, duplicate ids, or a disconnected graph.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise DeploymentError(f"cannot read deployment file {path}: {exc.strerror}") from None
    ids: list[int] = []
    xy: list[tuple[float, float]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].replace(",", " ").strip()
        if not line:
            continue
        fields = line.split()
        if not ids and len(fields) == 3 and not any(_is_number(f) for f in fields):
            continue  # a header row
        try:
            if len(fields) != 3:
                raise ValueError
            ident, x, y = int(fields[0]), float(fields[1]), float(fields[2])
            if not (math.isfinite(x) and math.isfinite(y)):
                raise ValueError
        except ValueError:
            raise DeploymentError(
                f"{path}:{lineno}: expected 'id x y' (integer id, finite metres), "
                f"got {raw.strip()!r}") from None
        ids.append(ident)
        xy.append((x, y))
    if not ids:
        raise DeploymentError(f"{path}: no sensors (expected rows of 'id x y')")
    return checked_deployment(np.asarray(ids, dtype=np.int64), np.asarray(xy, dtype=float),
                              range_m, region=region, source=str(path))


def checked_deployment(ids: np.ndarray, positions: np.ndarray, range_m: float, *,
                       region: shapely.Polygon | None = None,
                       source: str = "deployment") -> Deployment:
    """A :class:`Deployment` from loaded ids and positions (m), after the checks every
    loaded field gets: unique ids, inside the region (default: the bounding box padded by
    one sensor range), a connected graph at ``range_m``.

    Raises
    ------
    DeploymentError
        Naming ``source`` (a file name) and what is wrong.
    """
    path = source
    ids_arr = np.asarray(ids, dtype=np.int64)
    if len(np.unique(ids_arr)) != len(ids_arr):
        raise DeploymentError(f"{path}: duplicate sensor ids")
    positions = np.asarray(positions, dtype=float)
    if region is None:
        lo, hi = positions.min(axis=0) - range_m, positions.max(axis=0) + range_m
        region = shapely.box(lo[0], lo[1], hi[0], hi[1])
    outside = ~shapely.contains_xy(region, positions[:, 0], positions[:, 1])
    if outside.any():
        raise DeploymentError(f"{path}: {int(outside.sum())} sensors lie outside the region")
    graph = unit_disk_graph(positions, range_m)
    if not is_connected(graph):
        count, _ = connected_components(graph, directed=False)
        raise DeploymentError(
            f"{path}: the sensor graph at range {range_m:.2f} m has {count} components; "
            f"SEDMAG needs a connected deployment")
    return Deployment(ids_arr, positions, region)
