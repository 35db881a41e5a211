"""Geographic coordinates: WGS84 in, local metres inside, WGS84 out.

The simulator works in a planar frame of metres (x east, y north). A
:class:`LocalFrame` ties that frame to the Earth: it is the azimuthal-equidistant
projection (pyproj, ``+proj=aeqd`` on the WGS84 ellipsoid) centred on an origin
``(lat, lon)``, which is the local point (0, 0). Distances and bearings from the origin
are exact; across a field of a few kilometres every other distance is off by a relative
amount of order ``(d / R)^2`` (``R`` ~ 6371 km), far below a metre. The test suite
checks that geodesic lengths (``pyproj.Geod``) of a flown path match the planar ones to
1e-3 relative over a 1 km field.

Where the origin comes from
---------------------------
- ``--region-geojson FILE``: the centroid of the region polygon, so the field is centred
  on (0, 0);
- ``--origin LAT,LON``: given (this wins over the region's centroid);
- a GeoJSON deployment with neither: the centroid of its points.

GeoJSON (RFC 7946) positions are ``[longitude, latitude]`` in degrees; we write 9
decimals (about 0.1 mm). Altitude is not put into GeoJSON positions (RFC 7946 reads a
third number as height above the ellipsoid); the drone's altitude above the take-off
ground is a property instead.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from sedmag.core.errors import ConfigError, DeploymentError
from sedmag.deployment import Deployment
from sedmag.results import MissionResult

__all__ = [
    "LocalFrame",
    "GeoRegion",
    "parse_origin",
    "read_region_geojson",
    "read_points_geojson",
    "points_centroid",
    "estimates_geojson",
    "path_geojson",
    "drone_paths",
    "geodesic_length_m",
    "load_deployment_geojson",
]

#: Decimal places of degrees written to GeoJSON (1e-9 deg ~ 0.1 mm).
GEOJSON_DECIMALS = 9


@dataclass(frozen=True)
class LocalFrame:
    """Azimuthal-equidistant frame (m, x east, y north) about ``origin``.

    Attributes
    ----------
    lat, lon : the origin, degrees WGS84; local (0, 0).
    """

    lat: float
    lon: float
    _transformer: Any = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.lat) and -90.0 <= self.lat <= 90.0):
            raise ConfigError(f"origin latitude {self.lat} must lie in [-90, 90] degrees")
        if not (math.isfinite(self.lon) and -180.0 <= self.lon <= 180.0):
            raise ConfigError(f"origin longitude {self.lon} must lie in [-180, 180] degrees")
        from pyproj import CRS, Transformer

        local = CRS.from_proj4(f"+proj=aeqd +lat_0={self.lat!r} +lon_0={self.lon!r} "
                               f"+x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs")
        object.__setattr__(self, "_transformer",
                           Transformer.from_crs("EPSG:4326", local, always_xy=True))

    @property
    def origin(self) -> tuple[float, float]:
        """(lat, lon), degrees."""
        return (self.lat, self.lon)

    def to_local(self, lon: Any, lat: Any) -> tuple[np.ndarray, np.ndarray]:
        """Degrees (lon, lat) -> local metres (x, y)."""
        x, y = self._transformer.transform(np.asarray(lon, float), np.asarray(lat, float))
        return np.asarray(x, float), np.asarray(y, float)

    def to_wgs84(self, x: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
        """Local metres (x, y) -> degrees (lon, lat)."""
        lon, lat = self._transformer.transform(np.asarray(x, float), np.asarray(y, float),
                                               direction="INVERSE")
        return np.asarray(lon, float), np.asarray(lat, float)


@dataclass(frozen=True)
class GeoRegion:
    """A region read from GeoJSON: its local frame and its vertices in it (m)."""

    frame: LocalFrame
    vertices: tuple[tuple[float, float], ...]


def parse_origin(text: str) -> tuple[float, float]:
    """``"LAT,LON"`` (degrees) -> (lat, lon), or a :class:`ConfigError` saying the form."""
    try:
        lat_s, lon_s = text.split(",")
        lat, lon = float(lat_s), float(lon_s)
    except ValueError:
        raise ConfigError(f"origin {text!r}: expected LAT,LON in degrees, "
                          f"e.g. 48.8584,2.2945") from None
    LocalFrame(lat, lon)  # validates the ranges
    return lat, lon


def _read_json(path: str | Path, what: str) -> Any:
    try:
        return json.loads(Path(path).read_text())
    except OSError as exc:
        raise DeploymentError(f"cannot read {what} {path}: {exc.strerror}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DeploymentError(f"{path}: not valid JSON ({exc})") from None


def _features(doc: Any, path: str | Path) -> list[dict[str, Any]]:
    """The features of a FeatureCollection, a Feature, or a bare geometry."""
    if not isinstance(doc, dict) or "type" not in doc:
        raise DeploymentError(f"{path}: not a GeoJSON object (no 'type')")
    if doc["type"] == "FeatureCollection":
        feats = doc.get("features")
        if not isinstance(feats, list):
            raise DeploymentError(f"{path}: FeatureCollection without a 'features' list")
        return feats
    if doc["type"] == "Feature":
        return [doc]
    return [{"type": "Feature", "geometry": doc, "properties": {}}]


def _lonlat(coords: Any, path: str | Path) -> tuple[float, float]:
    try:
        lon, lat = float(coords[0]), float(coords[1])
    except (TypeError, ValueError, IndexError):
        raise DeploymentError(f"{path}: bad position {coords!r}; expected [lon, lat]") from None
    if not (math.isfinite(lon) and math.isfinite(lat) and -180 <= lon <= 180
            and -90 <= lat <= 90):
        raise DeploymentError(f"{path}: position {coords!r} is not [lon, lat] in degrees")
    return lon, lat


def read_region_geojson(path: str | Path, *,
                        origin: tuple[float, float] | None = None) -> GeoRegion:
    """Read a WGS84 polygon (one Polygon, as a FeatureCollection, Feature or geometry).

    The frame's origin is ``origin`` (lat, lon) when given, else the polygon's centroid
    (computed in the local frame about the vertices' mean, then moved there).

    Raises
    ------
    DeploymentError
        For a missing or malformed file, no polygon or more than one, holes, or an
        invalid polygon.
    """
    feats = _features(_read_json(path, "region file"), path)
    polys: list[Any] = [f.get("geometry") for f in feats
             if isinstance(f, dict) and isinstance(f.get("geometry"), dict)
             and f["geometry"].get("type") in ("Polygon", "MultiPolygon")]
    if len(polys) != 1 or polys[0]["type"] != "Polygon":
        raise DeploymentError(f"{path}: expected exactly one Polygon, found "
                              f"{len(polys)} polygon geometries")
    rings = polys[0].get("coordinates")
    if not isinstance(rings, list) or not rings:
        raise DeploymentError(f"{path}: Polygon without coordinates")
    if len(rings) > 1:
        raise DeploymentError(f"{path}: polygons with holes are not supported")
    ring = [_lonlat(c, path) for c in rings[0]]
    if len(ring) >= 2 and ring[0] == ring[-1]:
        ring = ring[:-1]
    if len(ring) < 3:
        raise DeploymentError(f"{path}: a polygon needs at least 3 vertices")
    lon = np.array([p[0] for p in ring])
    lat = np.array([p[1] for p in ring])
    if origin is None:
        first = LocalFrame(float(lat.mean()), float(lon.mean()))
        c = shapely.Polygon(np.column_stack(first.to_local(lon, lat))).centroid
        clon, clat = first.to_wgs84(c.x, c.y)
        origin = (float(clat), float(clon))
    frame = LocalFrame(*origin)
    x, y = frame.to_local(lon, lat)
    verts = tuple((float(a), float(b)) for a, b in zip(x, y, strict=True))
    poly = shapely.Polygon(verts)
    if not poly.is_valid or poly.area <= 0:
        raise DeploymentError(f"{path}: the polygon is not valid (self-intersecting or "
                              f"of zero area)")
    return GeoRegion(frame, verts)


def read_points_geojson(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Sensor points from GeoJSON: Point features with an integer ``id`` property.

    Returns
    -------
    ids : (N,) int64.
    lonlat : (N, 2) degrees, [lon, lat] per sensor.

    Raises
    ------
    DeploymentError
        For a malformed file, a feature that is not a Point, or a missing, non-integer
        or duplicate id.
    """
    feats = _features(_read_json(path, "deployment file"), path)
    ids: list[int] = []
    pts: list[tuple[float, float]] = []
    for k, f in enumerate(feats):
        geom = f.get("geometry") if isinstance(f, dict) else None
        if not isinstance(geom, dict) or geom.get("type") != "Point":
            raise DeploymentError(f"{path}: feature {k} is not a Point")
        props = f.get("properties") or {}
        ident = props.get("id", f.get("id"))
        if isinstance(ident, bool) or not isinstance(ident, int | str):
            raise DeploymentError(f"{path}: feature {k} has no integer 'id' property")
        try:
            ids.append(int(ident))
        except ValueError:
            raise DeploymentError(f"{path}: feature {k}: id {ident!r} is not an "
                                  f"integer") from None
        pts.append(_lonlat(geom.get("coordinates"), path))
    if not ids:
        raise DeploymentError(f"{path}: no sensors (expected Point features with an 'id')")
    if len(set(ids)) != len(ids):
        raise DeploymentError(f"{path}: duplicate sensor ids")
    return np.asarray(ids, dtype=np.int64), np.asarray(pts, dtype=float)


def points_centroid(lonlat: np.ndarray) -> tuple[float, float]:
    """(lat, lon) of the points' centroid, computed in a local frame about their mean."""
    first = LocalFrame(float(lonlat[:, 1].mean()), float(lonlat[:, 0].mean()))
    x, y = first.to_local(lonlat[:, 0], lonlat[:, 1])
    lon, lat = first.to_wgs84(x.mean(), y.mean())
    return float(lat), float(lon)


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


def load_deployment_geojson(path: str | Path, range_m: float, *,
                            origin: tuple[float, float],
                            region: shapely.Polygon | None = None) -> Deployment:
    """A deployment from GeoJSON points (:func:`read_points_geojson`), in the local frame
    about ``origin`` (lat, lon; :func:`points_centroid` gives the points' own centre),
    with the same checks as text files (:func:`sedmag.deployment.checked_deployment`)."""
    from sedmag.deployment import checked_deployment

    ids, lonlat = read_points_geojson(path)
    frame = LocalFrame(*origin)
    x, y = frame.to_local(lonlat[:, 0], lonlat[:, 1])
    return checked_deployment(ids, np.column_stack([x, y]), range_m, region=region,
                              source=str(path))
