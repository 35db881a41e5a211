"""GeoJSON output: a mission's estimates and flown paths in WGS84.

GeoJSON (RFC 7946) positions are ``[longitude, latitude]`` in degrees; we write 9
decimals (about 0.1 mm). Altitude is not put into GeoJSON positions (RFC 7946 reads a
third number as height above the ellipsoid); the drone's altitude above the take-off
ground is a property instead.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from sedmag.field.frame import LocalFrame

if TYPE_CHECKING:
    from sedmag.world.results import MissionResult

__all__ = ["estimates_geojson", "path_geojson", "drone_paths", "geodesic_length_m",
           "GEOJSON_DECIMALS"]

#: Decimal places of degrees written to GeoJSON (1e-9 deg ~ 0.1 mm).
GEOJSON_DECIMALS = 9


def _pos(lon: float, lat: float) -> list[float]:
    return [round(float(lon), GEOJSON_DECIMALS), round(float(lat), GEOJSON_DECIMALS)]


def _num(v: float) -> float | None:
    return None if not math.isfinite(v) else float(v)


def _dumps(doc: dict[str, Any]) -> str:
    return json.dumps(doc, indent=1, allow_nan=False) + "\n"


def estimates_geojson(result: MissionResult, frame: LocalFrame) -> str:
    """Sensors' estimated positions as a GeoJSON FeatureCollection (WGS84).

    One Point feature per sensor, at its estimate (``geometry: null`` when it did not
    localize), with properties ``id``, ``localized``, ``error_m`` (distance to the truth,
    known in simulation), ``crlb_m`` (its Cramer-Rao bound from the beacons it heard),
    ``beacons_heard``, ``true_lon`` / ``true_lat``, and ``x_m`` / ``y_m`` (the estimate
    in the local frame). Unknown numbers are ``null``.
    """
    est, truth = result.estimates, result.true_positions
    elon, elat = frame.to_wgs84(np.nan_to_num(est[:, 0]), np.nan_to_num(est[:, 1]))
    tlon, tlat = frame.to_wgs84(truth[:, 0], truth[:, 1])
    errors = result.errors_m
    crlb = result.crlb_m if result.crlb_m is not None else np.full(len(errors), np.nan)
    feats = []
    for k in range(len(result.ids)):
        ok = bool(result.localized[k])
        feats.append({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": _pos(elon[k], elat[k])} if ok
            else None,
            "properties": {
                "id": int(result.ids[k]),
                "localized": ok,
                "error_m": _num(errors[k]) if ok else None,
                "crlb_m": _num(crlb[k]) if ok else None,
                "beacons_heard": int(result.beacons_received[k]),
                "true_lon": _pos(tlon[k], tlat[k])[0],
                "true_lat": _pos(tlon[k], tlat[k])[1],
                "x_m": _num(est[k, 0]) if ok else None,
                "y_m": _num(est[k, 1]) if ok else None,
            },
        })
    return _dumps({"type": "FeatureCollection", "features": feats,
                   "properties": {"origin_lat": frame.lat, "origin_lon": frame.lon,
                                  "planner": result.planner, "seed": result.seed}})


def drone_paths(result: MissionResult) -> dict[int, list[tuple[float, float, str, int | None]]]:
    """Each drone's trace rows as ``(x, y, event, target)``, in mission order."""
    out: dict[int, list[tuple[float, float, str, int | None]]] = {}
    for r in result.trace:
        out.setdefault(r.drone, []).append((r.x, r.y, r.event, r.target))
    return out


def geodesic_length_m(lon: np.ndarray, lat: np.ndarray) -> float:
    """Length of a polyline on the WGS84 ellipsoid (pyproj.Geod), m."""
    from pyproj import Geod

    if len(lon) < 2:
        return 0.0
    return float(Geod(ellps="WGS84").line_length(np.asarray(lon), np.asarray(lat)))


def path_geojson(result: MissionResult, frame: LocalFrame) -> str:
    """The flown path as GeoJSON: one LineString per drone (properties ``drone``,
    ``path_length_m`` planar, ``geodesic_length_m`` on the ellipsoid, ``altitude_m``
    above the take-off ground, ``beacon_points``), then one Point per beacon broadcast
    (``drone``, ``order`` of the beacon, ``target`` sensor id or null)."""
    feats: list[dict[str, Any]] = []
    beacons: list[dict[str, Any]] = []
    altitude = float(result.scenario.get("altitude_m", 0.0))
    for drone, rows in sorted(drone_paths(result).items()):
        xy = np.array([(r[0], r[1]) for r in rows])
        lon, lat = frame.to_wgs84(xy[:, 0], xy[:, 1])
        planar = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum())
        coords = [_pos(a, b) for a, b in zip(lon, lat, strict=True)]
        if len(coords) == 1:
            coords = coords * 2  # a LineString needs two positions; the drone never moved
        order = 0
        for (x, y, event, target), a, b in zip(rows, lon, lat, strict=True):
            if event == "beacon":
                order += 1
                beacons.append({"type": "Feature",
                                "geometry": {"type": "Point", "coordinates": _pos(a, b)},
                                "properties": {"drone": drone, "order": order,
                                               "target": target, "x_m": x, "y_m": y}})
        feats.append({"type": "Feature",
                      "geometry": {"type": "LineString", "coordinates": coords},
                      "properties": {"drone": drone, "path_length_m": planar,
                                     "geodesic_length_m": geodesic_length_m(lon, lat),
                                     "altitude_m": altitude,
                                     "altitude_reference": "above take-off ground",
                                     "beacon_points": order}})
    return _dumps({"type": "FeatureCollection", "features": feats + beacons,
                   "properties": {"origin_lat": frame.lat, "origin_lon": frame.lon,
                                  "planner": result.planner, "seed": result.seed}})


#: Names of sedmag 0.2's ``io.geo`` that 0.3 moved into the field layer (they read
#: inputs), kept here for one release.
_MOVED_TO_FIELD = {**dict.fromkeys(("LocalFrame", "parse_origin", "points_centroid"),
                                   "sedmag.field.frame"),
                   **dict.fromkeys(("GeoRegion", "read_region_geojson", "read_points_geojson",
                                    "load_deployment_geojson"), "sedmag.field.geojson")}


def __getattr__(name: str) -> Any:
    home = _MOVED_TO_FIELD.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib
    import warnings

    warnings.warn(f"sedmag.io.geo.{name} is now {home}.{name} (the alias goes in 0.4)",
                  DeprecationWarning, stacklevel=2)
    return getattr(importlib.import_module(home), name)

