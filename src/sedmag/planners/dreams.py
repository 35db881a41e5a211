"""DREAMS: deterministic dynamic beacon mobility scheduling (Li, Mitton, Simplot-Ryl,
Simplot-Ryl, IEEE TPDS 23(8), 2012), as the SEDMAG paper's single-drone baseline.

The drone knows nothing of the field in advance.

1. **First sensor**: beacon where the drone stands; while nobody answers, fly a leg of
   ``leg_m`` (default: the ground footprint of the sensor range, so consecutive
   footprints touch) in a uniformly random direction that keeps the drone in its sector,
   and beacon at the leg's end. The first sensor is the one reporting the smallest
   distance; the drone reaches it by distance-based movement (WSA).
2. **Depth-first traversal on the fly**: at the visited sensor ``u`` (the drone flies to
   its believed position) the drone learns ``u``'s neighbour list with RSS link lengths
   (``tables.neighbours(u)``, ``tables.link_lengths(u)``) and goes to the *nearest
   unvisited* neighbour ``v``: it beacons at ``u`` so that ``v`` reports ``d0``, then
   runs the distance-based movement of :func:`sedmag.planners.wsa.wsa_search` (fly
   ``d0`` in a random direction, beacon, fly to one of the two circle intersections,
   beacon, and to the other if ``v`` says it is wrong). When ``u`` has no unvisited
   neighbour the traversal backtracks to ``u``'s parent; the drone flies straight to the
   believed position of the nearest ancestor that still has an unvisited neighbour
   (ancestors without work are not re-flown), and does not return to the root at the end.
   There is no global optimization of the order and no graph reduction.
3. **Final sweep** (as in :mod:`sedmag.planners.sedmag`): every sensor still unlocalized
   is searched from a reached neighbour if it was never reached, else the drone beacons
   at the corners of a small triangle about its believed position; rounds repeat while
   they make progress. A connected deployment thus ends 100 % localized.

Options from the paper, off by default:

* ``node_elimination``: a neighbour that already localized itself from overheard beacons
  is not searched: it counts as visited at its own estimate (the drone flies there only
  if the traversal has to continue from it).
* ``local_mst``: traverse the local-minimum-spanning-tree topology (Li, Hou, Sha,
  INFOCOM 2003) instead of the full graph: each sensor builds the MST of its 1-hop
  neighbourhood (itself, its neighbours and their mutual links) and keeps the links to
  its MST neighbours; a link survives if both ends keep it. That graph contains the
  global MST, so it stays connected, with fewer and shorter links.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import shapely
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import minimum_spanning_tree

from sedmag.core.validation import Interval, Limit, check_fields
from sedmag.planners.visits import FINAL_SWEEP_LIMITS, SensorVisits
from sedmag.planners.wsa import wsa_search
from sedmag.protocol import Action, BeaconHeard, MissionBrief, Observation, PlanGenerator

__all__ = ["DreamsPlanner", "local_mst_links"]


def local_mst_links(links: csr_matrix) -> csr_matrix:
    """The local-MST topology of a weighted neighbour graph (Li, Hou, Sha 2003).

    Parameters
    ----------
    links : symmetric (N, N) CSR matrix of link lengths, m.

    Returns
    -------
    Symmetric CSR matrix holding the links ``u-v`` such that ``v`` is adjacent to ``u``
    in the MST of ``u``'s closed neighbourhood and vice versa (weights kept, m).

    Notes
    -----
    Every edge of the global MST is in the MST of any subgraph that contains it (cycle
    property), so the result contains the global MST and is connected when ``links`` is.
    Ties are broken by scipy's MST; RSS-estimated lengths are almost surely distinct.
    """
    links = csr_matrix(links)
    n = links.shape[0]
    kept: set[tuple[int, int]] = set()
    for u in range(n):
        nbrs = links.indices[links.indptr[u]:links.indptr[u + 1]]
        if nbrs.size == 0:
            continue
        local = np.concatenate([[u], nbrs])
        tree = minimum_spanning_tree(links[local][:, local]).tocoo()
        for a, b in zip(tree.row.tolist(), tree.col.tolist(), strict=True):
            if a == 0 or b == 0:
                kept.add((u, int(local[b if a == 0 else a])))
    both = sorted((u, v) for u, v in kept if (v, u) in kept)
    rows = np.array([u for u, _ in both], dtype=np.int64)
    cols = np.array([v for _, v in both], dtype=np.int64)
    data = np.asarray(links[rows, cols]).ravel() if rows.size else np.zeros(0)
    return csr_matrix((data, (rows, cols)), shape=(n, n))


@dataclass(frozen=True)
class DreamsPlanner:
    """The DREAMS baseline (see the module docstring).

    Parameters
    ----------
    leg_m : length of a random-direction leg while searching for the first sensor, m.
        ``None``: the ground footprint of the sensor range (12.55 m at h = 1 m).
    node_elimination : do not search sensors that localized from overheard beacons.
    local_mst : traverse the local-MST topology instead of the full neighbour graph.
    max_legs : give up the first-sensor search after this many legs.
    reuse_tol_m : reuse the last beacon as the launch beacon at ``u`` when it was sent
        within this distance of ``u``'s believed position, m.
    sweep_rounds : rounds of the final sweep.
    sweep_radius_m : radius of the triangle of beacons about a sensor still unlocalized
        in the final sweep, m.
    """

    name: str = "dreams"
    leg_m: float | None = None
    node_elimination: bool = False
    local_mst: bool = False
    max_legs: int = 1000
    reuse_tol_m: float = 0.5
    sweep_rounds: int = 20
    sweep_radius_m: float = 2.0

    limits: ClassVar[dict[str, Limit]] = {
        "leg_m": Interval(0, 10_000, closed="right", unit="m"),
        "max_legs": Interval(0, 1_000_000),
        **FINAL_SWEEP_LIMITS,
    }

    def __post_init__(self) -> None:
        check_fields(self, owner=f"planner {self.name!r}")

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        """Fly one drone's DREAMS mission (see the module docstring). The paper flies
        DREAMS with one drone; with several, each traverses its own cell of the
        ground-station split (:mod:`sedmag.planners.sectors`), as SEDMAG's drones do."""
        return _Dreams(self, brief, rng).run()


class _Dreams(SensorVisits):
    """One drone's running DREAMS mission: what it has learned so far."""

    options: DreamsPlanner

    def __init__(self, options: DreamsPlanner, brief: MissionBrief,
                 rng: np.random.Generator) -> None:
        super().__init__(options, brief, rng)
        self.sector = shapely.Polygon(brief.sector)
        self.graph: csr_matrix
        self.eliminated = 0

    # --- the graph the traversal follows ---------------------------------------------

    def _neighbours(self, u: int) -> tuple[np.ndarray, np.ndarray]:
        g = self.graph
        sl = slice(g.indptr[u], g.indptr[u + 1])
        return g.indices[sl], g.data[sl]

    def run(self) -> PlanGenerator:
        yield from self.hello()
        n = self.tables.size
        self.graph = local_mst_links(self.tables.links) if self.options.local_mst \
            else self.tables.links
        heard, legs = yield from self.first_contact()
        root = yield from self.claim(heard, np.ones(n, dtype=bool))
        if root is None or heard is None:
            return {"found_sensor": False, "search_legs": legs, **self.split_facts()}
        d0 = heard.distance_of(root)
        assert d0 is not None  # a drone's root is one of its first contact's repliers
        self._record((yield from wsa_search(self.drone, root, heard.position, d0, self.rng)),
                     root)
        self.searches += 1
        visited = np.ones(n, dtype=bool)  # other drones' sensors count as visited
        visited[self.mine] = False
        visited[root] = True
        backtracks = yield from self.traverse(root, visited)
        swept = yield from self.final_sweep()
        return {
            "root": int(self.tables.ids[root]),
            "search_legs": legs,
            "searches": self.searches,
            "eliminated": self.eliminated,
            "backtracks": backtracks,
            "traversal_links": int(self.graph.nnz // 2),
            "final_sweep_visits": swept,
            **self.split_facts(),
        }

    # --- phase 1: random legs ----------------------------------------------------------

    def first_contact(self) -> Generator[Action, Observation, tuple[BeaconHeard | None, int]]:
        """Beacon, then random-direction legs with a beacon at each end, until heard."""
        drone = self.drone
        search_range = drone.brief.sensor_range_m
        heard = yield from drone.beacon(search_range)
        leg = self.options.leg_m
        if leg is None:
            leg = math.sqrt(max(search_range**2 - drone.altitude_m**2, 1e-6))
        legs = 0
        while not heard.sensors.size and legs < self.options.max_legs:
            yield from drone.move(self._leg_end(leg))
            legs += 1
            heard = yield from drone.beacon(search_range)
        return (heard if heard.sensors.size else None), legs

    def _leg_end(self, leg: float) -> tuple[float, float]:
        """End of a leg of ``leg`` m in a random direction that stays in the sector
        (after 32 rejected directions, a leg towards the sector's interior point)."""
        x, y = self.drone.position
        for _ in range(32):
            a = float(self.rng.uniform(0.0, 2.0 * math.pi))
            end = (x + leg * math.cos(a), y + leg * math.sin(a))
            if self.sector.covers(shapely.Point(end)):
                return end
        c = self.sector.point_on_surface()
        dist = math.hypot(c.x - x, c.y - y)
        step = min(leg, dist) / max(dist, 1e-9)
        return (x + (c.x - x) * step, y + (c.y - y) * step)

    # --- phase 2: depth-first traversal ------------------------------------------------

    def traverse(self, root: int, visited: np.ndarray) -> Generator[Action, Observation, int]:
        """Depth-first traversal from ``root``, nearest unvisited neighbour first."""
        stack = [root]
        backtracks = 0
        while stack:
            u = stack[-1]
            if np.isnan(self.belief[u, 0]):  # its search failed: the sweep retries it
                stack.pop()
                continue
            nbrs, lengths = self._neighbours(u)
            todo = ~visited[nbrs]
            if self.options.node_elimination and todo.any():
                skipped = yield from self._eliminate(nbrs[todo], lengths[todo], visited)
                stack[-1:-1] = skipped  # expanded once u is done, flown to only if needed
                todo = ~visited[nbrs]
            if not todo.any():
                stack.pop()
                backtracks += 1
                continue
            k = int(np.argmin(np.where(todo, lengths, np.inf)))
            v, link = int(nbrs[k]), float(lengths[k])
            visited[v] = True
            found = yield from self.search_from(u, v, link)
            if found:
                stack.append(v)
        return backtracks

    def _eliminate(self, candidates: np.ndarray, lengths: np.ndarray,
                   visited: np.ndarray) -> Generator[Action, Observation, list[int]]:
        """Node elimination: candidates that already localized count as visited, at their
        own estimates; returns them farthest link first (the nearest is expanded first)."""
        order = np.argsort(-lengths, kind="stable")
        report = yield from self.drone.estimates(candidates[order])
        skipped = []
        for s, ok, pos in zip(report.indices.tolist(), report.localized, report.positions,
                              strict=True):
            if ok:
                visited[s] = True
                self.belief[s] = pos
                self.eliminated += 1
                skipped.append(s)
        return skipped
