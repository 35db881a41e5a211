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
- each **beacon point**: the waypoint where the drone stops, with param1 = the hold
  time, the hover time at a beacon (``DroneConfig.beacon_hover_s``, default the beacon
  airtime ``t_b``, 0.64 ms) times the beacons sent there (a power ramp sends several).
  A ``beacon`` row at the point of the item before it adds its hover time to that
  waypoint, so a beacon costs no item of its own. With ``beacon_as_loiter`` each beacon
  is a separate ``MAV_CMD_NAV_LOITER_TIME`` (19) item instead (param1 = one hover time),
  as in sedmag 0.2: twice the items, for ground stations that show loiters only;
- every position item uses ``MAV_FRAME_GLOBAL_RELATIVE_ALT`` (3): altitude in metres
  above home, the scenario's ``altitude_m``.
The mission ends at the last point (add a return or landing item in your ground
station as the site requires). Coordinates are written with 9 decimals (about 0.1 mm):
pymavlink's own writer keeps 6, about 0.1 m.

Files
-----
WPL and ``.plan`` are single-vehicle formats: one file per drone, ``NAME.droneK.EXT``
(:func:`per_drone_paths`), each with its own home (the drone's take-off point); KML
holds every drone. Autopilots store a few hundred to about 2,000 items, so a mission of
more than ``max_items`` items (:data:`DEFAULT_MAX_ITEMS`) is split into **legs**
(:func:`split_legs`): the first leg keeps the file's name, the next are ``NAME.leg2.EXT``,
``NAME.leg3.EXT``, ... (:func:`leg_paths`), each at most ``max_items`` items and each
after the first starting with a take-off item at the last point of the leg before it
(after a battery change the drone climbs again there); home stays the first take-off
point.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from sedmag.core.errors import ConfigError
from sedmag.field.frame import LocalFrame
from sedmag.io.geo import drone_paths

if TYPE_CHECKING:
    from sedmag.world.results import MissionResult

__all__ = ["MissionItem", "mission_items", "split_legs", "leg_paths", "flight_files", "geofence",
           "wpl_text", "qgc_plan_text", "kml_text", "per_drone_paths", "DEFAULT_MAX_ITEMS",
           "CMD_WAYPOINT", "CMD_LOITER_TIME", "CMD_TAKEOFF"]

CMD_WAYPOINT = 16  # MAV_CMD_NAV_WAYPOINT
CMD_LOITER_TIME = 19  # MAV_CMD_NAV_LOITER_TIME
CMD_TAKEOFF = 22  # MAV_CMD_NAV_TAKEOFF
FRAME_GLOBAL = 0  # MAV_FRAME_GLOBAL (altitude above mean sea level)
FRAME_RELATIVE_ALT = 3  # MAV_FRAME_GLOBAL_RELATIVE_ALT (altitude above home)
MAV_AUTOPILOT_GENERIC = 0
MAV_TYPE_QUADROTOR = 2

#: The most mission items per flight file (home not counted): many autopilots store a
#: few hundred to about 2,000 (``--max-items``).
DEFAULT_MAX_ITEMS = 2000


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
                  hold_s: float | None = None, beacon_as_loiter: bool = False
                  ) -> tuple[MissionItem, list[MissionItem]]:
    """(home, items) of one drone's whole mission (see module notes).

    Parameters
    ----------
    hold_s : hover time per beacon, s (default: the scenario's hover time).
    beacon_as_loiter : each beacon a separate loiter item, not a waypoint's hold time.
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
        last = items[-1]
        if beacon and not beacon_as_loiter and last.command == CMD_WAYPOINT \
                and (last.x, last.y) == (float(xy[k, 0]), float(xy[k, 1])):
            items[-1] = replace(last, params=(last.params[0] + hold, 0.0, 0.0, 0.0))
            continue
        command = CMD_LOITER_TIME if beacon and beacon_as_loiter else CMD_WAYPOINT
        items.append(MissionItem(command, FRAME_RELATIVE_ALT,
                                 (hold if beacon else 0.0, 0.0, 0.0, 0.0),
                                 float(lat[k]), float(lon[k]), altitude, float(xy[k, 0]),
                                 float(xy[k, 1])))
    return home, items


def split_legs(items: list[MissionItem], max_items: int | None) -> list[list[MissionItem]]:
    """``items`` as legs of at most ``max_items`` items each (``None``: one leg); every
    leg after the first starts with a take-off item at the last point of the one before.

    Raises
    ------
    ConfigError
        If ``max_items`` is below 2 (a later leg needs its take-off and one item).
    """
    if max_items is None or len(items) <= max_items:
        return [items]
    if max_items < 2:
        raise ConfigError(f"max_items={max_items}: a leg needs at least 2 items (its "
                          f"take-off and a waypoint)")
    legs = [items[:max_items]]
    rest = items[max_items:]
    while rest:
        end = legs[-1][-1]
        start = MissionItem(CMD_TAKEOFF, FRAME_RELATIVE_ALT, (0.0, 0.0, 0.0, 0.0), end.lat,
                            end.lon, end.alt, end.x, end.y)
        legs.append([start, *rest[:max_items - 1]])
        rest = rest[max_items - 1:]
    return legs


def geofence(result: MissionResult) -> shapely.Polygon:
    """The ``.plan`` inclusion geofence, local metres: the region grown by the mission's
    fence margin (:func:`sedmag.world.flight.fence_polygon`), or the region itself."""
    from sedmag.world.flight import fence_polygon  # loads the compiled kernels: on first use

    region = shapely.Polygon(result.region)
    if result.fence is None:
        return region
    return fence_polygon(region, float(result.fence["margin_m"]))


def leg_paths(path: str | Path, legs: int) -> list[Path]:
    """File names of ``legs`` legs: ``path`` itself, then ``stem.legK.suffix``, K = 2 ..."""
    p = Path(path)
    return [p] + [p.with_name(f"{p.stem}.leg{k}{p.suffix}") for k in range(2, legs + 1)]


def _wpl(home: MissionItem, items: list[MissionItem]) -> str:
    lines = ["QGC WPL 110"]
    for seq, it in enumerate([home, *items]):
        fields = [str(seq), "1" if seq == 0 else "0", str(it.frame), str(it.command),
                  *(_g(p) for p in it.params), f"{it.lat:.9f}", f"{it.lon:.9f}",
                  _g(round(it.alt, 6)), "1"]
        lines.append("\t".join(fields))
    return "\n".join(lines) + "\n"


def flight_files(result: MissionResult, frame: LocalFrame, path: str | Path, kind: str, *,
                 max_items: int | None = DEFAULT_MAX_ITEMS, beacon_as_loiter: bool = False
                 ) -> list[tuple[Path, str]]:
    """Every file of a ``kind`` (``"wpl"`` or ``"qgc_plan"``) output named ``path``: one
    per drone (:func:`per_drone_paths`), each split into legs of at most ``max_items``
    items (:func:`leg_paths`); ``(path, text)`` pairs in drone, then leg order."""
    if kind not in ("wpl", "qgc_plan"):
        raise ConfigError(f"flight file kind {kind!r}: 'wpl' or 'qgc_plan'")
    out: list[tuple[Path, str]] = []
    for drone, name in enumerate(per_drone_paths(path, result.drones)):
        home, items = mission_items(result, frame, drone, beacon_as_loiter=beacon_as_loiter)
        legs = split_legs(items, max_items)
        for leg, leg_name in zip(legs, leg_paths(name, len(legs)), strict=True):
            text = _wpl(home, leg) if kind == "wpl" else _plan(result, frame, home, leg)
            out.append((leg_name, text))
    return out


def _g(v: float) -> str:
    return f"{v:.9f}".rstrip("0").rstrip(".") if v != int(v) else str(int(v))


def wpl_text(result: MissionResult, frame: LocalFrame, drone: int = 0, *,
             hold_s: float | None = None, beacon_as_loiter: bool = False) -> str:
    """One drone's whole mission as a ``QGC WPL 110`` file (tab-separated; 9 decimals)."""
    return _wpl(*mission_items(result, frame, drone, hold_s=hold_s,
                               beacon_as_loiter=beacon_as_loiter))


def qgc_plan_text(result: MissionResult, frame: LocalFrame, drone: int = 0, *,
                  hold_s: float | None = None, speed_mps: float | None = None,
                  beacon_as_loiter: bool = False) -> str:
    """One drone's whole mission as a QGroundControl ``.plan`` file (JSON, plan version 1,
    mission version 2): the items, the region as an inclusion geofence polygon, the home
    position, no rally points."""
    home, items = mission_items(result, frame, drone, hold_s=hold_s,
                                beacon_as_loiter=beacon_as_loiter)
    return _plan(result, frame, home, items, speed_mps=speed_mps)


def _plan(result: MissionResult, frame: LocalFrame, home: MissionItem,
          items: list[MissionItem], *, speed_mps: float | None = None) -> str:
    speed = speed_mps if speed_mps is not None else float(result.scenario.get("speed_mps", 2.0))
    region = np.array(geofence(result).exterior.coords)[:-1]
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
