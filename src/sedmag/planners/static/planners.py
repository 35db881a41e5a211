"""The static planners as the registry builds them: each flies one route family over its
sector, with the options of :class:`_StaticPlanner` checked on construction.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import shapely

from sedmag.core.validation import Interval, Limit, OneOf, check_fields
from sedmag.physics.radio import ground_to_slant
from sedmag.planners.static.beacons import (
    BEACON_MODES,
    beacon_schedule,
    fly_route,
    route_options,
    zpower_ranges,
)
from sedmag.planners.static.circles import circles_route
from sedmag.planners.static.curves import hilbert_route, zcurve_route
from sedmag.planners.static.lmat import lmat_route
from sedmag.planners.static.scans import double_scan_route, scan_route
from sedmag.protocol import MissionBrief, PlanGenerator

__all__ = ["ZcurvePlanner", "ScanPlanner", "DoubleScanPlanner", "HilbertPlanner",
           "CirclesPlanner", "LmatPlanner"]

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
        res, beacon_range = route_options(brief, self.resolution_m, self.beacon_range_m)
        route = self.route(brief, res)
        return fly_route(brief, route, res, self.beacons, beacon_range, {})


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
        res, floor = route_options(brief, self.resolution_m, self.beacon_range_m)
        route = self.route(brief, res)
        stops, is_beacon = beacon_schedule(route, res, self.beacons)
        if self.power_control:
            ranges = zpower_ranges(stops[is_beacon], brief.drone_config.altitude_m, floor,
                                   brief.max_range_m)
        else:
            ranges = np.full(int(is_beacon.sum()), floor)
        return fly_route(brief, route, res, self.beacons, ranges,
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
        res, beacon_range = route_options(brief, self.resolution_m, self.beacon_range_m)
        if self.beacon_range_m is None:
            beacon_range = min(float(ground_to_slant(res, brief.drone_config.altitude_m)),
                               brief.max_range_m)
        return fly_route(brief, self.route(brief, res), res, self.beacons, beacon_range, {})
