"""Drone energy models: the paper's (eq. 13) and a rotary-wing propulsion model.

``paper`` (the default, SPEC section 2)
    ``E = L * e_tp + N_B * e_b``: 0.1 J per metre flown and 0.001 J per beacon.

``rotary-wing`` (Zeng, Xu and Zhang, "Energy Minimization for Wireless Communication
With Rotary-Wing UAV", IEEE Trans. Wireless Commun. 18(4):2329-2345, 2019, eq. 12 and
Table I)
    Propulsion power at horizontal speed ``V`` (m/s), W::

        P(V) = P0 (1 + 3 V^2 / U_tip^2)                               blade profile
             + Pi (sqrt(1 + V^4 / (4 v0^4)) - V^2 / (2 v0^2))^(1/2)    induced
             + 1/2 d0 rho s A V^3                                      parasite

    with ``P0 = delta/8 rho s A Omega^3 R^3`` = 79.86 W and
    ``Pi = (1 + k) W^(3/2) / sqrt(2 rho A)`` = 88.63 W from the paper's Table I
    (W = 20 N, rho = 1.225 kg/m^3, R = 0.4 m, A = 0.503 m^2, Omega = 300 rad/s,
    U_tip = 120 m/s, s = 0.05, d0 = 0.6, k = 0.1, v0 = 4.03 m/s, delta = 0.012).
    Hover power ``P(0) = P0 + Pi`` = 168.49 W; the paper's maximum-endurance and
    maximum-range speeds are about 10.2 m/s and 18.3 m/s (tested).

    A mission's energy is the sum over the drone's straight legs of ``P(v) * L / v``
    (cruise at the configured speed ``v``) plus ``N_B * t_hover * P(0)`` (hovering while
    each beacon goes out; ``t_hover`` defaults to the beacon airtime ``t_b``). With an
    acceleration ``a`` (optional), every leg starts and ends at rest (the drone stops at
    each waypoint): it speeds up at ``a`` to ``v`` (or to ``sqrt(a L)`` on a short leg),
    cruises, and slows down at ``a``; the power is integrated over that speed profile and
    the kinetic energy ``m V_peak^2 / 2`` (``m = W / g``) is charged once per leg
    (braking is not recovered). Latency stays the paper's eq. 3 in every model.

Both energies are computed for every mission, from the flown trace; the metric
``energy_j`` is the one of the chosen model (``DroneConfig.energy_model``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sedmag.core.config import ENERGY_MODELS, RotaryWing
from sedmag.core.errors import ConfigError

__all__ = ["paper_energy_j", "rotary_wing_energy_j", "leg_lengths", "check_energy_model"]

def paper_energy_j(path_length_m: float, beacons: int, *, move_energy_j_per_m: float,
                   beacon_energy_j: float) -> float:
    """The paper's eq. 13: ``L * e_tp + N_B * e_b``, J."""
    return path_length_m * move_energy_j_per_m + beacons * beacon_energy_j


def rotary_wing_energy_j(lengths_m: Sequence[float] | np.ndarray, beacons: int, *,
                         speed_mps: float, hover_s: float, model: RotaryWing) -> float:
    """Rotary-wing energy of one drone, J: legs of ``lengths_m`` (m) at ``speed_mps``
    plus ``beacons * hover_s`` seconds of hovering (see module notes)."""
    if speed_mps <= 0 or hover_s < 0 or beacons < 0:
        raise ValueError("speed must be > 0, hover time and beacons >= 0")
    return (model.leg_energy_j(np.asarray(lengths_m, dtype=float), speed_mps)
            + beacons * hover_s * model.hover_power_w)


def leg_lengths(xy: np.ndarray) -> np.ndarray:
    """Lengths (m) of the straight legs between consecutive points of an (n, 2) path."""
    if len(xy) < 2:
        return np.zeros(0)
    return np.linalg.norm(np.diff(np.asarray(xy, dtype=float), axis=0), axis=1)


def check_energy_model(name: str) -> None:
    """Raise :class:`~sedmag.core.errors.ConfigError` unless ``name`` is an energy model."""
    if name not in ENERGY_MODELS:
        raise ConfigError(f"energy_model={name!r} is unknown; use "
                          f"{' or '.join(repr(m) for m in ENERGY_MODELS)}")
