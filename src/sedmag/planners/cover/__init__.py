"""COVER: a planner that maps the network before it flies, then covers it.

1. **Map** (:mod:`~sedmag.planners.cover.mapping`): landmark MDS over the Hello tables'
   shortest-path distances and edge-restricted stress majorization (SMACOF), per
   connected component of the drone's cell.
2. **Opening flight**: beacons at the corners of growing triangles about the start until
   at least ``min_anchors`` sensors localized; their estimates anchor the map (a
   similarity fit, then the map is re-relaxed with them pinned). Each sensor's margin
   is its link residual plus ``map_drift`` times its graph distance to an anchor.
3. **Placement** (:mod:`~sedmag.planners.cover.placement`): a greedy set-multicover of
   grid candidates: every mapped sensor gets ``k`` points within the cover radius (less
   its margin) from spread bearings; then the bound (CRLB) of every mapped sensor from
   all the planned beacons (points and beacons every ``leg_spacing_m`` along the legs)
   is predicted, and each sensor above ``crlb_target_m`` gets a point beside it on its
   worst-fixed axis.
4. **Tour**: LKH-3 (elkai) open path from the drone's position; the drone beacons every
   ``leg_spacing_m`` along it.
5. **Repair**: sensors unlocalized, with a bound (from the beacons they hold, at their
   estimate) above ``repair_factor * crlb_target_m``, or whose estimate contradicts
   their neighbour table, get a new multicover of radius ``repair_radius_m`` on the map
   re-relaxed over the good estimates (and the fixes cover solves from the beacon lists
   of unlocalized sensors whose own consistency test rejected theirs), flown the same
   way; ``repair_rounds`` rounds.
6. **WSA fallback**: SEDMAG's final sweep (:meth:`SensorVisits.final_sweep`) for any
   sensor still unlocalized, so a connected field ends 100 % localized.

Several drones split the sensors through the ground station
(:mod:`sedmag.planners.sectors`) and each maps and covers its own cell. See docs/cover.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from sedmag.core.validation import Interval, Limit, check_fields
from sedmag.planners.cover.run import CoverDrone
from sedmag.planners.visits import FINAL_SWEEP_LIMITS
from sedmag.protocol import MissionBrief, PlanGenerator

__all__ = ["CoverPlanner"]


@dataclass(frozen=True)
class CoverPlanner:
    """The cover planner (see the module docstring).

    Parameters
    ----------
    k : covering points each sensor is planned to get.
    cover_radius_m : ground radius within which a point covers a sensor, m (``None``:
        the sensor range).
    grid_factor : candidate grid spacing as a fraction of the cover radius.
    spread : least smaller eigenvalue of a sensor's bearing scatter.
    leg_spacing_m : beacon spacing along the tour's legs, m.
    beacon_reach_m : ground distance every beacon reaches, m (``None``: the sensor range).
    crlb_target_m : target position bound, m (``None``: no bound rule).
    crlb_offset_m : distance of an added point from its sensor's mapped position, m.
    map_iterations : stress-majorization iterations per map update.
    map_drift : margin growth per metre of graph distance from an anchor.
    min_anchors : localized sensors the opening flight waits for.
    opening_radius_m, opening_rings : the opening flight's triangles have radii
        ``opening_radius_m`` times 1, 2, ..., ``opening_rings``, m.
    check_every : least route points flown between two checks for sensors the rest of
        the route will not reach (0: repair only after the tour).
    repair_rounds, repair_radius_m, repair_factor, consistency_m : the repair (see the
        module docstring).
    reuse_tol_m, sweep_rounds, sweep_radius_m : the WSA fallback's (as SEDMAG's).
    """

    name: str = "cover"
    k: int = 3
    cover_radius_m: float | None = None
    grid_factor: float = 0.5
    spread: float = 0.3
    leg_spacing_m: float = 0.5
    beacon_reach_m: float | None = None
    crlb_target_m: float | None = 0.3
    crlb_offset_m: float = 1.5
    map_iterations: int = 40
    map_drift: float = 0.0
    min_anchors: int = 6
    opening_radius_m: float = 3.0
    opening_rings: int = 3
    check_every: int = 0
    repair_rounds: int = 3
    repair_radius_m: float = 9.0
    repair_factor: float = 2.0
    consistency_m: float = 2.0
    reuse_tol_m: float = 0.5
    sweep_rounds: int = 20
    sweep_radius_m: float = 2.0

    limits: ClassVar[dict[str, Limit]] = {
        "k": Interval(1, 100),
        "cover_radius_m": Interval(0, 1e4, closed="right", unit="m"),
        "grid_factor": Interval(0, 10, closed="right"),
        "spread": Interval(0, 100),
        "leg_spacing_m": Interval(0, 1e4, closed="right", unit="m"),
        "beacon_reach_m": Interval(0, 1e4, closed="right", unit="m"),
        "crlb_target_m": Interval(0, 1e4, closed="right", unit="m"),
        "crlb_offset_m": Interval(0, 100, unit="m"),
        "map_iterations": Interval(0, 10_000),
        "map_drift": Interval(0, 10),
        "min_anchors": Interval(3, 10_000),
        "opening_radius_m": Interval(0, 1e4, closed="right", unit="m"),
        "opening_rings": Interval(1, 100),
        "check_every": Interval(0, 10**6),
        "repair_rounds": Interval(0, 100),
        "repair_radius_m": Interval(0, 1e4, closed="right", unit="m"),
        "repair_factor": Interval(0, 100, closed="right"),
        "consistency_m": Interval(0, 1e4, unit="m"),
        **FINAL_SWEEP_LIMITS,
    }

    def __post_init__(self) -> None:
        check_fields(self, owner=f"planner {self.name!r}")

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        """Fly one drone's cover mission; with several drones each serves its own cell."""
        return CoverDrone(self, brief, rng).run()
