"""The drone's beacon log and what follows from it alone: the two candidate positions of
a sensor that heard two beacons (paper Fig. 2), least-squares fixes from three or more
with both mirror solutions, and the drone handle that logs every beacon's replies.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import Any

import numpy as np

from sedmag.planners.base import DroneControl
from sedmag.protocol import (
    Beacon,
    BeaconHeard,
    MissionBrief,
    Observation,
)

__all__ = ["circle_candidates", "log_fixes", "LoggingDrone"]


def circle_candidates(p1: tuple[float, float], d1: float, p2: tuple[float, float],
                      d2: float) -> tuple[np.ndarray, np.ndarray]:
    """The two intersections (m) of circles about ``p1`` and ``p2`` with radii ``d1``,
    ``d2`` (m): the possible positions of a sensor that heard beacons at both (Fig. 2).

    Circles that miss each other (noise) give their nearest points, as a double root.
    """
    a_pt = np.asarray(p1, dtype=float)
    b_pt = np.asarray(p2, dtype=float)
    gap = float(np.linalg.norm(b_pt - a_pt))
    if gap < 1e-12:
        return a_pt.copy(), a_pt.copy()
    u = (b_pt - a_pt) / gap
    along = (d1 * d1 - d2 * d2 + gap * gap) / (2.0 * gap)
    h2 = d1 * d1 - along * along
    if h2 < 0.0:
        along = min(max(along, -d1), d1) if d1 + d2 >= gap else d1 + (gap - d1 - d2) / 2.0
        h2 = 0.0
    base = a_pt + along * u
    off = math.sqrt(h2) * np.array([-u[1], u[0]])
    return base + off, base - off


def log_fixes(log: list[tuple[float, float, float]], min_gap_m: float) -> list[np.ndarray]:
    """Least-squares positions (m) of a sensor from logged beacons ``(x, y, d)`` (m) at 3
    or more distinct waypoints, started on both sides of the waypoints' principal line,
    so that beacons from (nearly) one line give both mirror fixes; fixes closer than
    ``min_gap_m`` (m) are one. A fix that does not fit the distances (RMS residual over
    a quarter of their median) or lies farther than twice the largest distance from the
    waypoints is dropped. Empty for fewer than 3 distinct waypoints."""
    if len(log) < 3:
        return []
    arr = np.asarray(log, dtype=float)
    pts, dist = arr[:, :2], arr[:, 2]
    if np.unique(np.round(pts, 3), axis=0).shape[0] < 3:
        return []
    centre = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - centre)
    normal = vt[-1]
    reach = float(np.median(dist))
    fixes: list[np.ndarray] = []
    for side in (1.0, -1.0):
        guess = centre + side * reach * normal
        for _ in range(30):  # Gauss-Newton on the range residuals
            diff = guess - pts
            rng_ = np.maximum(np.linalg.norm(diff, axis=1), 1e-9)
            jac = diff / rng_[:, None]
            step, *_ = np.linalg.lstsq(jac, dist - rng_, rcond=None)
            guess = guess + step
            if float(np.linalg.norm(step)) < 1e-6:
                break
        residual = np.linalg.norm(guess - pts, axis=1) - dist
        fits = bool(np.all(np.isfinite(guess))
                    and float(np.sqrt(np.mean(residual ** 2))) <= 0.25 * max(reach, 1.0)
                    and float(np.linalg.norm(guess - centre)) <= 2.0 * float(dist.max()))
        if fits and all(float(np.linalg.norm(guess - f)) >= min_gap_m for f in fixes):
            fixes.append(guess)
    return fixes


class LoggingDrone(DroneControl):
    """A drone handle that hands every beacon's replies to ``on_beacon``."""

    def __init__(self, brief: MissionBrief, on_beacon: Any) -> None:
        super().__init__(brief)
        self._on_beacon = on_beacon

    def beacon(self, range_m: float, target: int | None = None, *,
               probe: bool = False) -> Generator[Beacon, Observation, BeaconHeard]:
        heard = yield from super().beacon(range_m, target, probe=probe)
        self._on_beacon(heard)
        return heard
