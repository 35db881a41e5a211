"""GeoJSON input: a region polygon and Point deployments in WGS84 (RFC 7946: positions are
``[longitude, latitude]`` in degrees), read into the local frame of
:mod:`sedmag.field.frame`.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from sedmag.core.config import MAX_SENSORS
from sedmag.core.errors import ConfigError, DeploymentError
from sedmag.core.inputs import read_input_text
from sedmag.field.deployment import Deployment
from sedmag.field.frame import LocalFrame

__all__ = ["GeoRegion", "read_region_geojson", "read_points_geojson", "load_deployment_geojson",
           "MAX_DEPTH", "MAX_POSITIONS"]

#: The deepest nesting of arrays and objects read: a GeoJSON MultiPolygon inside a
#: FeatureCollection is 7 deep, so 64 leaves room for nested properties. Checked on the
#: raw bytes before parsing (a JSON parser recurses: 100,000 levels overflowed it).
MAX_DEPTH = 64

#: The most positions (innermost coordinate arrays) in one GeoJSON input: one per sensor
#: of a deployment (:data:`~sedmag.core.config.MAX_SENSORS`), or per vertex of a region.
#: Counted on the raw bytes before parsing, so an oversized file is refused at once.
MAX_POSITIONS = MAX_SENSORS

#: A sensor id given as a string: a decimal integer (no '_', '+' or spaces), as in text files.
_ID = re.compile(r"-?[0-9]+")
_INT64 = 2**63


@dataclass(frozen=True)
class GeoRegion:
    """A region read from GeoJSON: its local frame and its vertices in it (m)."""

    frame: LocalFrame
    vertices: tuple[tuple[float, float], ...]


class _BigInt(str):
    """A JSON integer of more than 20 digits, kept as its text (no 64-bit id or finite
    coordinate has that many; Python refuses to convert more than 4,300 digits)."""


def _parse_int(text: str) -> int | _BigInt:
    return int(text) if len(text.lstrip("-")) <= 20 else _BigInt(text)


def _prescan(data: bytes, path: str | Path) -> None:
    """Refuse nesting deeper than :data:`MAX_DEPTH` and more than :data:`MAX_POSITIONS`
    positions, from the brackets outside strings, before the JSON parser sees the file
    (vectorized: under a second for 64 MiB)."""
    unescaped = data.replace(b"\\\\", b"").replace(b'\\"', b"")  # no quote is escaped now
    codes = np.frombuffer(unescaped, dtype=np.uint8)
    in_string = np.bitwise_xor.accumulate(codes == ord('"'))
    brackets = codes[((codes == ord("[")) | (codes == ord("]")) | (codes == ord("{"))
                      | (codes == ord("}"))) & ~in_string]
    if not len(brackets):
        return
    opens = (brackets == ord("[")) | (brackets == ord("{"))
    depth = int(np.cumsum(np.where(opens, 1, -1), dtype=np.int64).max())
    if depth > MAX_DEPTH:
        raise DeploymentError(f"{path}: nested {depth} levels deep; a GeoJSON input is at "
                              f"most {MAX_DEPTH} deep (sedmag.field.geojson.MAX_DEPTH)")
    # a position is an array that holds no array or object: "[" then "]" among brackets
    positions = int(np.count_nonzero((brackets[:-1] == ord("[")) & (brackets[1:] == ord("]"))))
    if positions > MAX_POSITIONS:
        raise DeploymentError(f"{path}: more than {MAX_POSITIONS} positions ({positions} "
                              f"coordinate arrays); a GeoJSON input holds at most "
                              f"{MAX_POSITIONS} (sedmag.field.geojson.MAX_POSITIONS, one "
                              f"per sensor)")


def _read_json(path: str | Path, what: str) -> Any:
    """The parsed JSON of input ``path`` (:func:`sedmag.core.inputs.read_input_text`:
    a regular file within the input size cap), after :func:`_prescan`."""
    text = read_input_text(path, what, error=DeploymentError)
    _prescan(text.encode("utf-8"), path)
    try:
        return json.loads(text, parse_int=_parse_int)
    except (json.JSONDecodeError, RecursionError, ValueError) as exc:
        raise DeploymentError(f"{path}: not valid JSON ({exc})") from None


def _features(doc: Any, path: str | Path) -> list[Any]:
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


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _lonlat(coords: Any, path: str | Path) -> tuple[float, float]:
    if not (isinstance(coords, list) and len(coords) in (2, 3)
            and all(_is_number(c) for c in coords)):
        raise DeploymentError(f"{path}: bad position {str(coords)[:60]}; expected "
                              f"[lon, lat] (numbers, degrees)")
    lon, lat = float(coords[0]), float(coords[1])
    if not (math.isfinite(lon) and math.isfinite(lat) and -180 <= lon <= 180
            and -90 <= lat <= 90):
        raise DeploymentError(f"{path}: position {str(coords)[:60]} is not [lon, lat] in "
                              f"degrees")
    return lon, lat


def _projected(frame: LocalFrame, lon: Any, lat: Any, path: str | Path
               ) -> tuple[np.ndarray, np.ndarray]:
    try:
        return frame.to_local_checked(lon, lat, str(path))
    except ConfigError as exc:
        raise DeploymentError(str(exc)) from None


def _one_polygon(feats: list[Any], path: str | Path) -> Any:
    """The rings of the one Polygon (or MultiPolygon of one polygon) among ``feats``."""
    geoms = [f["geometry"] for f in feats if isinstance(f, dict)
             and isinstance(f.get("geometry"), dict)
             and f["geometry"].get("type") in ("Polygon", "MultiPolygon")]
    if len(geoms) != 1:
        raise DeploymentError(f"{path}: expected exactly one Polygon, found "
                              + (f"{len(geoms)} polygon geometries" if geoms else "none"))
    coords = geoms[0].get("coordinates")
    if geoms[0]["type"] == "MultiPolygon":
        if not isinstance(coords, list) or len(coords) != 1:
            count = len(coords) if isinstance(coords, list) else 0
            raise DeploymentError(f"{path}: expected exactly one Polygon, found a "
                                  f"MultiPolygon of {count} polygons")
        coords = coords[0]
    return coords


#: A region whose area is below this fraction of its perimeter squared is taken for
#: zero area (collinear vertices): a 1 km x 1 m strip has 2.5e-4, three collinear points
#: 1 km apart projected through the frame about 1e-8.
_MIN_AREA_RATIO = 1e-6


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
    rings = _one_polygon(_features(_read_json(path, "region file"), path), path)
    if not isinstance(rings, list) or not rings or not isinstance(rings[0], list):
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
    x, y = _projected(frame, lon, lat, path)
    verts = tuple((float(a), float(b)) for a, b in zip(x, y, strict=True))
    poly = shapely.Polygon(verts)
    if not poly.is_valid or poly.area <= 0:
        raise DeploymentError(f"{path}: the polygon is not valid (self-intersecting or "
                              f"of zero area)")
    if poly.area <= _MIN_AREA_RATIO * poly.length ** 2:
        raise DeploymentError(f"{path}: the polygon has (almost) zero area "
                              f"({poly.area:.3g} m^2 for a perimeter of {poly.length:.6g} m): "
                              f"its vertices are (nearly) collinear")
    return GeoRegion(frame, verts)


def _sensor_id(ident: Any, k: int, path: str | Path) -> int:
    """A feature's id: a JSON integer, or a string of a decimal integer (``"1_000"``,
    ``"+1"``, ``" 1"`` are refused, as in text files), that fits 64 bits."""
    if isinstance(ident, str):
        if not _ID.fullmatch(ident):
            raise DeploymentError(f"{path}: feature {k}: id {ident[:30]!r} is not a decimal "
                                  f"integer")
        if len(ident.lstrip("-")) > 20:
            raise DeploymentError(f"{path}: feature {k}: id {ident[:30]}... does not fit a "
                                  f"64-bit integer")
        ident = int(ident)
    if isinstance(ident, bool) or not isinstance(ident, int):
        raise DeploymentError(f"{path}: feature {k} has no integer 'id' property")
    if not -_INT64 <= ident < _INT64:
        raise DeploymentError(f"{path}: feature {k}: id {str(ident)[:30]} does not fit a "
                              f"64-bit integer")
    return ident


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
        props = f.get("properties")
        if props is None:
            props = {}
        if not isinstance(props, dict):
            raise DeploymentError(f"{path}: feature {k}: 'properties' must be an object")
        ids.append(_sensor_id(props.get("id", f.get("id")), k, path))
        pts.append(_lonlat(geom.get("coordinates"), path))
    if not ids:
        raise DeploymentError(f"{path}: no sensors (expected Point features with an 'id')")
    if len(set(ids)) != len(ids):
        raise DeploymentError(f"{path}: duplicate sensor ids")
    return np.asarray(ids, dtype=np.int64), np.asarray(pts, dtype=float)


def load_deployment_geojson(path: str | Path, range_m: float, *,
                            origin: tuple[float, float],
                            region: shapely.Polygon | None = None) -> Deployment:
    """A deployment from GeoJSON points (:func:`read_points_geojson`), in the local frame
    about ``origin`` (lat, lon; :func:`points_centroid` gives the points' own centre),
    with the same checks as text files (:func:`sedmag.field.deployment.checked_deployment`)."""
    from sedmag.field.deployment import checked_deployment

    ids, lonlat = read_points_geojson(path)
    frame = LocalFrame(*origin)
    x, y = _projected(frame, lonlat[:, 0], lonlat[:, 1], path)
    return checked_deployment(ids, np.column_stack([x, y]), range_m, region=region,
                              source=str(path))
