"""The field of a mission: loaded from a file or a shipped name, or drawn by a generator.

:func:`build_deployment` is the one place a :class:`~sedmag.core.config.Scenario` becomes a
:class:`~sedmag.field.deployment.Deployment`; the world calls it and nothing else reads
deployment files.
"""

from __future__ import annotations

import numpy as np

from sedmag.core.config import DEFAULT_REGION, Scenario, check_drone_sensors
from sedmag.core.errors import ConfigError
from sedmag.field.deployment import Deployment
from sedmag.field.files import load_deployment
from sedmag.field.generators import generate_deployment
from sedmag.field.regions import make_region
from sedmag.field.shipped import resolve_deployment

__all__ = ["build_deployment"]


def build_deployment(scenario: Scenario, rng: np.random.Generator) -> Deployment:
    """The scenario's deployment: loaded from its file, or drawn with ``rng``."""
    r = scenario.radio.sensor_range_m
    region = None if scenario.region is None else make_region(scenario.region)
    if scenario.deployment_file is not None:
        path = resolve_deployment(scenario.deployment_file)
        if path.lower().endswith((".geojson", ".json")):
            from sedmag.field.geojson import load_deployment_geojson

            if scenario.origin is None:
                raise ConfigError(f"{path}: a GeoJSON deployment needs the local frame's "
                                  f"origin (Scenario.origin or --origin LAT,LON); "
                                  f"sedmag.field.frame.points_centroid gives the points' "
                                  f"centre")
            loaded = load_deployment_geojson(path, r, origin=scenario.origin, region=region)
        else:
            loaded = load_deployment(path, r, region=region)
        check_drone_sensors(scenario.drones, loaded.size)
        return loaded
    region = region or make_region(DEFAULT_REGION)
    n = scenario.sensors
    if scenario.density_per_m2 is not None:
        n = max(1, round(scenario.density_per_m2 * region.area))
    return generate_deployment(n, region, scenario.layout, r, rng,
                               max_resamples=scenario.max_resamples)
