"""The geographic frame of a field: WGS84 in, local metres inside, WGS84 out.

The simulator works in a planar frame of metres (x east, y north). A
:class:`LocalFrame` ties that frame to the Earth: it is the azimuthal-equidistant
projection (pyproj, ``+proj=aeqd`` on the WGS84 ellipsoid) centred on an origin
``(lat, lon)``, which is the local point (0, 0). Distances and bearings from the origin
are exact; every other distance is off by a relative amount of about ``(d / R)^2 / 6``
at a distance ``d`` from the origin (``R`` ~ 6371 km). Points farther than
:data:`MAX_FRAME_DISTANCE_M` (100 km) from the origin are refused (:meth:`LocalFrame.
to_local_checked`): within it a distance is off by at most 4.2e-5 of itself (0.04 m per
km; measured with ``pyproj.Geod``, docs/inputs.md), beyond it the error grows fast (at
11,000 km, longitude 100 degrees about an origin at 0,0, 75 %). The test suite checks
that geodesic lengths (``pyproj.Geod``) of a flown path match the planar ones to 1e-3
relative over a 1 km field.

Where the origin comes from
---------------------------
- ``--region-geojson FILE``: the centroid of the region polygon, so the field is centred
  on (0, 0);
- ``--origin LAT,LON``: given (this wins over the region's centroid);
- a GeoJSON deployment with neither: the centroid of its points.

"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sedmag.core.errors import ConfigError

__all__ = ["LocalFrame", "parse_origin", "points_centroid", "MAX_FRAME_DISTANCE_M"]

#: The farthest a point may lie from the frame's origin, m: within it every distance in
#: the local frame is off by at most 4.2e-5 of itself (docs/inputs.md).
MAX_FRAME_DISTANCE_M = 100_000.0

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

        local = CRS.from_proj4(self.local_crs)
        object.__setattr__(self, "_transformer",
                           Transformer.from_crs("EPSG:4326", local, always_xy=True))

    @property
    def origin(self) -> tuple[float, float]:
        """(lat, lon), degrees."""
        return (self.lat, self.lon)

    @property
    def local_crs(self) -> str:
        """The frame as a PROJ string (azimuthal equidistant about the origin, metres)."""
        return (f"+proj=aeqd +lat_0={self.lat!r} +lon_0={self.lon!r} +x_0=0 +y_0=0 "
                f"+datum=WGS84 +units=m +no_defs")

    def to_local(self, lon: Any, lat: Any) -> tuple[np.ndarray, np.ndarray]:
        """Degrees (lon, lat) -> local metres (x, y)."""
        x, y = self._transformer.transform(np.asarray(lon, float), np.asarray(lat, float))
        return np.asarray(x, float), np.asarray(y, float)

    def to_local_checked(self, lon: Any, lat: Any, what: str
                         ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`to_local`, refusing (``ConfigError`` naming ``what`` and the first such
        point) a point farther than :data:`MAX_FRAME_DISTANCE_M` from the origin, where
        the frame would not keep its accuracy."""
        x, y = self.to_local(lon, lat)
        dist = np.atleast_1d(np.hypot(x, y))
        far = ~(dist <= MAX_FRAME_DISTANCE_M)
        if far.any():
            k = int(np.argmax(far))
            lon_k, lat_k = np.atleast_1d(lon)[k], np.atleast_1d(lat)[k]
            raise ConfigError(
                f"{what}: position [{float(lon_k):.9g}, {float(lat_k):.9g}] lies "
                f"{float(dist[k]) / 1e3:.6g} km from the origin "
                f"({self.lat:.9g}, {self.lon:.9g}); the local frame keeps its accuracy only "
                f"within {MAX_FRAME_DISTANCE_M / 1e3:g} km (give an --origin near the field)")
        return x, y

    def to_wgs84(self, x: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
        """Local metres (x, y) -> degrees (lon, lat)."""
        lon, lat = self._transformer.transform(np.asarray(x, float), np.asarray(y, float),
                                               direction="INVERSE")
        return np.asarray(lon, float), np.asarray(lat, float)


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


def points_centroid(lonlat: np.ndarray) -> tuple[float, float]:
    """(lat, lon) of the points' centroid, computed in a local frame about their mean."""
    first = LocalFrame(float(lonlat[:, 1].mean()), float(lonlat[:, 0].mean()))
    x, y = first.to_local(lonlat[:, 0], lonlat[:, 1])
    lon, lat = first.to_wgs84(x.mean(), y.mean())
    return float(lat), float(lon)
