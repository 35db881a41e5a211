"""Where a static route beacons and at what power: at its vertices or every
``resolution`` m, and Z-power's rule (the least power whose range reaches the previous
and the next beacon point); and the flight of a route through the protocol.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import shapely

from sedmag.core.errors import ConfigError
from sedmag.physics.radio import ground_to_slant
from sedmag.planners.base import DroneControl
from sedmag.planners.static.geometry import check_resolution, dedupe, route_length
from sedmag.protocol import MissionBrief, PlanGenerator

__all__ = ["BEACON_MODES", "beacon_schedule", "zpower_ranges", "MAX_ROUTE_POINTS"]

#: Where a static planner beacons: at the route's vertices, or every ``resolution`` m.
BEACON_MODES = ("vertices", "spacing")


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
    route = dedupe(np.asarray(route, dtype=float))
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


def fly_route(brief: MissionBrief, route: np.ndarray, resolution_m: float, mode: str,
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


def route_options(brief: MissionBrief, resolution_m: float | None,
             beacon_range_m: float | None) -> tuple[float, float]:
    res = brief.sensor_range_m if resolution_m is None else resolution_m
    check_resolution(res)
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
