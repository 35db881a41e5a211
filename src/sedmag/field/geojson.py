"""GeoJSON input: a region polygon and Point deployments in WGS84 (RFC 7946: positions are
``[longitude, latitude]`` in degrees), read into the local frame of
:mod:`sedmag.field.frame`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from sedmag.core.errors import DeploymentError
from sedmag.field.deployment import Deployment
from sedmag.field.frame import LocalFrame

__all__ = ["GeoRegion", "read_region_geojson", "read_points_geojson", "load_deployment_geojson"]

@dataclass(frozen=True)
class GeoRegion:
    """A region read from GeoJSON: its local frame and its vertices in it (m)."""

    frame: LocalFrame
    vertices: tuple[tuple[float, float], ...]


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


def load_deployment_geojson(path: str | Path, range_m: float, *,
                            origin: tuple[float, float],
                            region: shapely.Polygon | None = None) -> Deployment:
    """A deployment from GeoJSON points (:func:`read_points_geojson`), in the local frame
    about ``origin`` (lat, lon; :func:`points_centroid` gives the points' own centre),
    with the same checks as text files (:func:`sedmag.field.deployment.checked_deployment`)."""
    from sedmag.field.deployment import checked_deployment

    ids, lonlat = read_points_geojson(path)
    frame = LocalFrame(*origin)
    x, y = frame.to_local(lonlat[:, 0], lonlat[:, 1])
    return checked_deployment(ids, np.column_stack([x, y]), range_m, region=region,
                              source=str(path))
