"""A drone in flight: its running totals, the execution of each action (moves, beacons,
requests) against the world, and the autopilot's rules: the geofence, the battery check
and the flight home (:mod:`sedmag.world.faults`), a failure cut mid-move, hovering at the
ground station.

The geofence (``Scenario.fence_margin_m``) is the region grown by the margin (mitred
corners, as a ground station draws it: :func:`fence_polygon`). The autopilot keeps every
move inside it: a ``MoveTo`` whose target lies outside flies to the nearest point of the
fence instead (:func:`keep_inside`), and the planner learns where the drone is from the
``Arrived`` observation. For a region that is not convex a straight move between two
points inside can still cut a corner outside; such moves are counted, not rerouted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
import shapely.ops

from sedmag.core.config import DroneConfig, Scenario
from sedmag.core.errors import ProtocolViolation
from sedmag.physics.energy import paper_energy_j
from sedmag.protocol import (
    Arrived,
    Beacon,
    Hello,
    MoveTo,
    Observation,
    RequestBeacons,
    RequestEstimates,
)
from sedmag.world.results import TraceRow
from sedmag.world.truth import World


@dataclass
class DroneState:
    """One drone's running totals (mutable: this is the simulation's state)."""

    position: tuple[float, float]
    path_m: float = 0.0
    beacons: int = 0
    clock_s: float = 0.0
    wait_s: float = 0.0
    step: int = 0
    ended: str | None = None  # None: flying; "done", "failed" or "battery"
    ended_at_s: float | None = None
    fence_clips: int = 0  # moves pulled back to the geofence
    fence_cuts: int = 0  # moves whose straight segment leaves a non-convex fence


def fence_polygon(region: shapely.Polygon, margin_m: float) -> shapely.Polygon:
    """The geofence: ``region`` grown by ``margin_m`` (m) with mitred corners."""
    if margin_m <= 0:
        return region
    return region.buffer(margin_m, join_style="mitre", mitre_limit=2.0)


@dataclass(frozen=True)
class Fence:
    """The geofence of a mission, and the same grown by 1 micrometre, for tests of points
    on its boundary (a target pulled back to the fence is on it, up to rounding)."""

    polygon: shapely.Polygon
    loose: shapely.Polygon

    @classmethod
    def around(cls, region: shapely.Polygon, margin_m: float | None) -> Fence | None:
        """The fence of ``region`` grown by ``margin_m`` (m); ``None`` without a margin."""
        if margin_m is None:
            return None
        polygon = fence_polygon(region, margin_m)
        loose = polygon.buffer(1e-6)
        shapely.prepare(polygon)
        shapely.prepare(loose)
        return cls(polygon, loose)


def keep_inside(action: Any, fence: Fence, drone: DroneState) -> Any:
    """``action`` with a ``MoveTo`` target outside ``fence`` pulled back to the fence's
    nearest point (counted in ``drone.fence_clips``); every other action as it is."""
    if not isinstance(action, MoveTo) or not (math.isfinite(action.x)
                                               and math.isfinite(action.y)):
        return action
    target = shapely.Point(action.x, action.y)
    if not fence.loose.covers(target):
        near = shapely.ops.nearest_points(fence.polygon, target)[0]
        action = MoveTo(float(near.x), float(near.y), target=action.target)
        drone.fence_clips += 1
    if not fence.loose.covers(shapely.LineString([drone.position, (action.x, action.y)])):
        drone.fence_cuts += 1
    return action


def hover(drone: DroneState, wait_s: float) -> None:
    """The drone hovers ``wait_s`` (s, clipped at 0) waiting for the ground station."""
    wait = max(wait_s, 0.0)
    drone.clock_s += wait
    drone.wait_s += wait


def energy_spent_j(drone: DroneState, cfg: DroneConfig) -> float:
    """Energy the drone has spent so far under the paper's model (eq. 13), J."""
    return paper_energy_j(drone.path_m, drone.beacons, move_energy_j_per_m=cfg.move_energy_j_per_m,
                          beacon_energy_j=cfg.beacon_energy_j)


def affordable(drone: DroneState, action: Any, home: tuple[float, float], cfg: DroneConfig,
                budget_j: float) -> bool:
    """The autopilot's battery check (:mod:`sedmag.world.faults`): after ``action`` the drone
    could still fly straight home within ``budget_j`` (J). Only moves and beacons cost."""
    after = drone.position
    cost = 0.0
    if isinstance(action, MoveTo):
        if not (math.isfinite(action.x) and math.isfinite(action.y)):
            return True  # execute refuses it with the planner's error
        after = (float(action.x), float(action.y))
        cost = math.dist(drone.position, after) * cfg.move_energy_j_per_m
    elif isinstance(action, Beacon):
        cost = cfg.beacon_energy_j
    else:
        return True
    need = energy_spent_j(drone, cfg) + cost + math.dist(after, home) * cfg.move_energy_j_per_m
    return need <= budget_j * (1 + 1e-12)


def fly_home(drone: DroneState, index: int, home: tuple[float, float], cfg: DroneConfig,
              trace: list[TraceRow]) -> None:
    """Fly straight back to the take-off point ``home`` (m), traced as a move."""
    dist = math.dist(drone.position, home)
    if dist == 0.0:
        return
    drone.position = (float(home[0]), float(home[1]))
    drone.path_m += dist
    drone.clock_s += dist / cfg.speed_mps
    drone.step += 1
    trace.append(TraceRow(index, drone.step, *drone.position, "move", None))


def fails_during(drone: DroneState, action: Any, fail_at: float, cfg: DroneConfig, index: int,
                  trace: list[TraceRow], ids: np.ndarray) -> bool:
    """Whether the failing drone stops during ``action``: a move is cut at the point
    reached at ``fail_at`` (s), a beacon that would end after it is not sent."""
    if isinstance(action, MoveTo) and math.isfinite(action.x) and math.isfinite(action.y):
        dist = math.hypot(action.x - drone.position[0], action.y - drone.position[1])
        if drone.clock_s + dist / cfg.speed_mps <= fail_at:
            return False
        done = max(fail_at - drone.clock_s, 0.0) * cfg.speed_mps
        f = done / dist
        x = drone.position[0] + f * (action.x - drone.position[0])
        y = drone.position[1] + f * (action.y - drone.position[1])
        drone.position = (float(x), float(y))
        drone.path_m += done
        drone.clock_s += done / cfg.speed_mps
        drone.step += 1
        trace.append(TraceRow(index, drone.step, *drone.position, "move",
                              _target_id(action.target, ids)))
        return True
    if isinstance(action, Beacon):
        return drone.clock_s + cfg.beacon_airtime_s > fail_at
    return False


def execute(world: World, drone: DroneState, index: int, action: Any, scenario: Scenario,
             trace: list[TraceRow], ids: np.ndarray) -> Observation:
    cfg = scenario.drone
    if isinstance(action, MoveTo):
        if not (math.isfinite(action.x) and math.isfinite(action.y)):
            raise ProtocolViolation(f"MoveTo to a non-finite point ({action.x}, {action.y})")
        dist = math.hypot(action.x - drone.position[0], action.y - drone.position[1])
        drone.position = (float(action.x), float(action.y))
        drone.path_m += dist
        drone.clock_s += dist / cfg.speed_mps
        drone.step += 1
        trace.append(TraceRow(index, drone.step, *drone.position, "move",
                              _target_id(action.target, ids)))
        return Arrived(drone.position)
    if isinstance(action, Beacon):
        limit = scenario.drone_max_range_m
        if not (0 < action.range_m <= limit * (1 + 1e-9)):
            raise ProtocolViolation(f"beacon range {action.range_m} m is outside (0, "
                                    f"{limit:.3f}] m")
        drone.beacons += 1
        drone.clock_s += cfg.beacon_airtime_s
        drone.step += 1
        trace.append(TraceRow(index, drone.step, *drone.position, "beacon",
                              _target_id(action.target, ids)))
        return world.beacon(drone.position, action.range_m, probe=bool(action.probe))
    if isinstance(action, Hello):
        return world.hello()
    if isinstance(action, RequestEstimates):
        return world.report(tuple(action.indices))
    if isinstance(action, RequestBeacons):
        return world.beacon_lists(tuple(action.indices))
    raise ProtocolViolation(f"unknown action {action!r}; planners yield sedmag.protocol actions")


def _target_id(target: int | None, ids: np.ndarray) -> int | None:
    if target is None:
        return None
    if not 0 <= target < ids.shape[0]:
        raise ProtocolViolation(f"action names unknown sensor index {target}")
    return int(ids[target])
