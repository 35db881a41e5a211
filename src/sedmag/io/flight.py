"""Flight files for drone tooling: MAVLink waypoint files (``QGC WPL 110``),
QGroundControl ``.plan`` JSON, and KML for Google Earth.

Every writer turns a mission's trace (:attr:`MissionResult.trace`, one row per action)
into geographic coordinates through a :class:`~sedmag.field.frame.LocalFrame`. For the
static planners (``zcurve``, ``scan``, ...) the trace *is* the route to fly: the file is
the mission. For the dynamic planners (``sedmag``, ``ssedmag``, ``dreams``...) the route
depends on what the sensors answer in flight, so the file is the *flown* trace of this
simulated mission, for replay and review, not a plan to upload and expect the same.

Mission items (the same in WPL and ``.plan``)
---------------------------------------------
- item 0 (WPL) / ``plannedHomePosition`` (``.plan``): home, the drone's take-off point,
  ``MAV_FRAME_GLOBAL`` at altitude 0 (the ground elevation is not known to sedmag);
- ``MAV_CMD_NAV_TAKEOFF`` (22) at the take-off point to the mission altitude;
- each ``move`` row: ``MAV_CMD_NAV_WAYPOINT`` (16), hold time 0;
- each ``beacon`` row, a **beacon point**: ``MAV_CMD_NAV_LOITER_TIME`` (19) at the same
  position with param1 = the hover time at a beacon (``DroneConfig.beacon_hover_s``,
  default the beacon airtime ``t_b``, 0.64 ms), so a ground station shows where the drone
  stops and broadcasts. Several beacons at one point (a power ramp) are several items.
- every position item uses ``MAV_FRAME_GLOBAL_RELATIVE_ALT`` (3): altitude in metres
  above home, the scenario's ``altitude_m``.
The mission ends at the last point (add a return or landing item in your ground
station as the site requires). Coordinates are written with 9 decimals (about 0.1 mm):
pymavlink's own writer keeps 6, about 0.1 m. With several drones, WPL and ``.plan`` are
single-vehicle formats: one file per drone, ``NAME.droneK.EXT`` (see
:func:`per_drone_paths`); KML holds every drone.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sedmag.field.frame import LocalFrame
from sedmag.io.geo import drone_paths
from sedmag.world.results import MissionResult

__all__ = ["MissionItem", "mission_items", "wpl_text", "qgc_plan_text", "kml_text",
           "per_drone_paths", "CMD_WAYPOINT", "CMD_LOITER_TIME", "CMD_TAKEOFF"]

CMD_WAYPOINT = 16  # MAV_CMD_NAV_WAYPOINT
CMD_LOITER_TIME = 19  # MAV_CMD_NAV_LOITER_TIME
CMD_TAKEOFF = 22  # MAV_CMD_NAV_TAKEOFF
FRAME_GLOBAL = 0  # MAV_FRAME_GLOBAL (altitude above mean sea level)
FRAME_RELATIVE_ALT = 3  # MAV_FRAME_GLOBAL_RELATIVE_ALT (altitude above home)
MAV_AUTOPILOT_GENERIC = 0
MAV_TYPE_QUADROTOR = 2


@dataclass(frozen=True)
class MissionItem:
    """One MAVLink mission item (``MISSION_ITEM``, float degrees).

    Attributes
    ----------
    command, frame : MAV_CMD and MAV_FRAME numbers.
    params : param1..param4.
    lat, lon : degrees WGS84.
    alt : metres (in ``frame``).
    x, y : the same point in the local frame, m.
    """

    command: int
    frame: int
    params: tuple[float, float, float, float]
    lat: float
    lon: float
    alt: float
    x: float
    y: float


def _hover_s(result: MissionResult, hold_s: float | None) -> float:
    if hold_s is not None:
        return hold_s
    return float(result.scenario.get("beacon_hover_s", 0.0))


def mission_items(result: MissionResult, frame: LocalFrame, drone: int = 0, *,
                  hold_s: float | None = None) -> tuple[MissionItem, list[MissionItem]]:
    """(home, items) of one drone's mission (see module notes).

    Parameters
    ----------
    hold_s : loiter time at beacon points, s (default: the scenario's hover time).
    """
    rows = drone_paths(result)[drone]  # row 0 is the take-off point (a move)
    altitude = float(result.scenario.get("altitude_m", 0.0))
    hold = _hover_s(result, hold_s)
    xy = np.array([(r[0], r[1]) for r in rows])
    lon, lat = frame.to_wgs84(xy[:, 0], xy[:, 1])
    home = MissionItem(CMD_WAYPOINT, FRAME_GLOBAL, (0.0, 0.0, 0.0, 0.0), float(lat[0]),
                       float(lon[0]), 0.0, float(xy[0, 0]), float(xy[0, 1]))
    items = [MissionItem(CMD_TAKEOFF, FRAME_RELATIVE_ALT, (0.0, 0.0, 0.0, 0.0),
                         float(lat[0]), float(lon[0]), altitude, float(xy[0, 0]),
                         float(xy[0, 1]))]
    for k in range(1, len(rows)):
        beacon = rows[k][2] == "beacon"
        items.append(MissionItem(CMD_LOITER_TIME if beacon else CMD_WAYPOINT,
                                 FRAME_RELATIVE_ALT, (hold if beacon else 0.0, 0.0, 0.0, 0.0),
                                 float(lat[k]), float(lon[k]), altitude, float(xy[k, 0]),
                                 float(xy[k, 1])))
    return home, items


def _g(v: float) -> str:
    return f"{v:.9f}".rstrip("0").rstrip(".") if v != int(v) else str(int(v))


def wpl_text(result: MissionResult, frame: LocalFrame, drone: int = 0, *,
             hold_s: float | None = None) -> str:
    """One drone's mission as a ``QGC WPL 110`` file (tab-separated; 9 decimals)."""
    home, items = mission_items(result, frame, drone, hold_s=hold_s)
    lines = ["QGC WPL 110"]
    for seq, it in enumerate([home, *items]):
        fields = [str(seq), "1" if seq == 0 else "0", str(it.frame), str(it.command),
                  *(_g(p) for p in it.params), f"{it.lat:.9f}", f"{it.lon:.9f}",
                  _g(round(it.alt, 6)), "1"]
        lines.append("\t".join(fields))
    return "\n".join(lines) + "\n"


def qgc_plan_text(result: MissionResult, frame: LocalFrame, drone: int = 0, *,
                  hold_s: float | None = None, speed_mps: float | None = None) -> str:
    """One drone's mission as a QGroundControl ``.plan`` file (JSON, plan version 1,
    mission version 2): the items, the region as an inclusion geofence polygon, the home
    position, no rally points."""
    home, items = mission_items(result, frame, drone, hold_s=hold_s)
    speed = speed_mps if speed_mps is not None else float(result.scenario.get("speed_mps", 2.0))
    region = np.array(result.region)
    rlon, rlat = frame.to_wgs84(region[:, 0], region[:, 1])
    mission_items_json: list[dict[str, Any]] = []
    for k, it in enumerate(items, start=1):
        mission_items_json.append({
            "AMSLAltAboveTerrain": None,
            "Altitude": it.alt,
            "AltitudeMode": 1,  # relative to home
            "autoContinue": True,
            "command": it.command,
            "doJumpId": k,
            "frame": it.frame,
            "params": [*it.params, round(it.lat, 9), round(it.lon, 9), it.alt],
            "type": "SimpleItem",
        })
    plan = {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "sedmag",
        "mission": {
            "version": 2,
            "firmwareType": MAV_AUTOPILOT_GENERIC,
            "vehicleType": MAV_TYPE_QUADROTOR,
            "globalPlanAltitudeMode": 1,
            "cruiseSpeed": speed,
            "hoverSpeed": speed,
            "plannedHomePosition": [round(home.lat, 9), round(home.lon, 9), 0],
            "items": mission_items_json,
        },
        "geoFence": {
            "version": 2,
            "circles": [],
            "polygons": [{"version": 1, "inclusion": True,
                          "polygon": [[round(float(a), 9), round(float(b), 9)]
                                      for a, b in zip(rlat, rlon, strict=True)]}],
        },
        "rallyPoints": {"version": 2, "points": []},
    }
    return json.dumps(plan, indent=2, allow_nan=False) + "\n"


def kml_text(result: MissionResult, frame: LocalFrame) -> str:
    """The mission as KML 2.2 (written with fastkml, valid against the OGC schema): the
    region, each drone's path (altitude relative to the ground), its beacon points, and
    the sensors' estimated positions. (simplekml was tried first: its files put elements
    out of the schema's order and use ids that are not valid ``xs:ID``.)"""
    import pygeoif.geometry as pg
    from fastkml import Document, Folder, Placemark, geometry, kml
    from fastkml.enums import AltitudeMode
    from fastkml.styles import LineStyle, PolyStyle, Style

    rel = AltitudeMode.relative_to_ground
    altitude = float(result.scenario.get("altitude_m", 0.0))

    def deg(x: np.ndarray, y: np.ndarray) -> list[tuple[float, float]]:
        lon, lat = frame.to_wgs84(x, y)
        return [(round(float(a), 9), round(float(b), 9)) for a, b in zip(lon, lat, strict=True)]

    region = np.array(result.region)
    features: list[Any] = [Placemark(
        name="region", kml_geometry=geometry.Polygon(
            geometry=pg.Polygon(deg(region[:, 0], region[:, 1]))),
        styles=[Style(styles=[LineStyle(color="ff555555", width=2), PolyStyle(fill=False)])])]
    for drone, rows in sorted(drone_paths(result).items()):
        xy = np.array([(r[0], r[1]) for r in rows])
        pts = [(a, b, altitude) for a, b in deg(xy[:, 0], xy[:, 1])]
        if len(pts) == 1:
            pts = pts * 2  # a LineString needs two positions; the drone never moved
        path = Placemark(name=f"drone {drone} path",
                         kml_geometry=geometry.LineString(geometry=pg.LineString(pts),
                                                          altitude_mode=rel),
                         styles=[Style(styles=[LineStyle(color="ffb47700", width=2)])])
        beacons: list[Any] = []
        order = 0
        for (_, _, event, target), p in zip(rows, pts, strict=False):
            if event == "beacon":
                order += 1
                beacons.append(Placemark(
                    name=f"B{order}",
                    description=f"beacon {order} of drone {drone}"
                    + ("" if target is None else f", seeking sensor {target}"),
                    kml_geometry=geometry.Point(geometry=pg.Point(*p), altitude_mode=rel)))
        features.append(Folder(name=f"drone {drone}", features=[
            path, Folder(name=f"drone {drone} beacon points", features=beacons)]))
    ok = result.localized
    est = result.estimates[ok]
    errors = result.errors_m[ok]
    sensors = [Placemark(name=str(int(i)),
                         description=f"sensor {int(i)}: error {e:.3f} m, {int(b)} beacons heard",
                         kml_geometry=geometry.Point(geometry=pg.Point(*p)))
               for i, e, b, p in zip(result.ids[ok], errors, result.beacons_received[ok],
                                     deg(est[:, 0], est[:, 1]), strict=True)]
    features.append(Folder(name="sensor estimates", features=sensors))
    doc = Document(name=f"sedmag {result.planner} seed {result.seed}", features=features)
    return str(kml.KML(features=[doc]).to_string(prettyprint=True))


def per_drone_paths(path: str | Path, drones: int) -> list[Path]:
    """Output names for a single-vehicle format: ``path`` itself for one drone, else
    ``stem.droneK.suffix`` beside it, K = 0 .. drones - 1."""
    p = Path(path)
    if drones == 1:
        return [p]
    return [p.with_name(f"{p.stem}.drone{k}{p.suffix}") for k in range(drones)]
