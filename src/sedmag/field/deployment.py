"""A sensor field: :class:`Deployment` holds *true* positions. Only the world (the
simulator) reads it; planners never receive one (see :mod:`sedmag.world`). Also the
field's graph checks: the unit-disk links at the sensor range and connectivity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from sedmag.core.config import MAX_LINKS
from sedmag.core.errors import DeploymentError

__all__ = ["Deployment", "checked_deployment", "unit_disk_graph", "is_connected"]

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


def unit_disk_graph(positions: np.ndarray, range_m: float, *,
                    tree: cKDTree | None = None) -> csr_matrix:
    """Symmetric CSR adjacency (weights = true distances, m) of sensors within ``range_m``.

    Built with a KD-tree (``query_pairs``): O(N log N), no N x N matrix. ``tree``: a
    KD-tree of ``positions`` already built (e.g. by :func:`link_count`).
    """
    n = positions.shape[0]
    tree = cKDTree(positions) if tree is None else tree
    pairs = tree.query_pairs(range_m, output_type="ndarray")
    if pairs.size == 0:
        return csr_matrix((n, n))
    i, j = pairs[:, 0], pairs[:, 1]
    w = np.maximum(np.linalg.norm(positions[i] - positions[j], axis=1), 1e-9)
    m = coo_matrix((np.concatenate([w, w]), (np.concatenate([i, j]), np.concatenate([j, i]))),
                   shape=(n, n))
    return m.tocsr()


def link_count(tree: cKDTree, range_m: float) -> int:
    """Links (unordered pairs within ``range_m``) among the points of ``tree``, counted
    without building them."""
    return int(tree.count_neighbors(tree, range_m) - tree.n) // 2


def is_connected(graph: csr_matrix) -> bool:
    """Whether the undirected graph has a single connected component."""
    if graph.shape[0] <= 1:
        return True
    count, _ = connected_components(graph, directed=False)
    return count == 1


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
    tree = cKDTree(positions)
    links = link_count(tree, range_m)
    if links > MAX_LINKS:
        raise DeploymentError(f"{path}: the sensors have {links} neighbour links at range "
                              f"{range_m:.2f} m; at most {MAX_LINKS} are supported")
    graph = unit_disk_graph(positions, range_m, tree=tree)
    if not is_connected(graph):
        count, _ = connected_components(graph, directed=False)
        raise DeploymentError(
            f"{path}: the sensor graph at range {range_m:.2f} m has {count} components; "
            f"SEDMAG needs a connected deployment")
    return Deployment(ids_arr, positions, region)
