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
from dataclasses import dataclass

import numpy as np

__all__ = ["ENERGY_MODELS", "RotaryWing", "paper_energy_j", "rotary_wing_energy_j",
           "leg_lengths", "check_energy_model"]

#: Names accepted by ``DroneConfig.energy_model`` / ``--energy-model``.
ENERGY_MODELS = ("paper", "rotary-wing")

_G = 9.80665  # standard gravity, m/s^2

# Gauss-Legendre nodes on [0, 1] for the acceleration phases (P is smooth in V).
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X, _GL_W = (_GL_X + 1.0) / 2.0, _GL_W / 2.0


@dataclass(frozen=True)
class RotaryWing:
    """Rotary-wing propulsion parameters (Zeng, Xu and Zhang 2019, Table I).

    Attributes
    ----------
    blade_profile_w : P0, blade profile power in hover, W (79.86).
    induced_w : Pi, induced power in hover, W (88.63).
    tip_speed_mps : U_tip, rotor blade tip speed, m/s (120).
    induced_velocity_mps : v0, mean rotor induced velocity in hover, m/s (4.03).
    fuselage_drag_ratio : d0 (0.6).
    air_density_kg_m3 : rho, kg/m^3 (1.225).
    rotor_solidity : s (0.05).
    rotor_disc_area_m2 : A, m^2 (0.503).
    weight_n : W, aircraft weight, N (20); gives the mass for the kinetic energy.
    accel_mps2 : optional acceleration, m/s^2; ``None``: legs are flown at cruise speed
        from end to end (the paper's constant-speed assumption).
    """

    blade_profile_w: float = 79.86
    induced_w: float = 88.63
    tip_speed_mps: float = 120.0
    induced_velocity_mps: float = 4.03
    fuselage_drag_ratio: float = 0.6
    air_density_kg_m3: float = 1.225
    rotor_solidity: float = 0.05
    rotor_disc_area_m2: float = 0.503
    weight_n: float = 20.0
    accel_mps2: float | None = None

    def __post_init__(self) -> None:
        from sedmag.errors import ConfigError

        for name in ("blade_profile_w", "induced_w", "fuselage_drag_ratio",
                     "air_density_kg_m3", "rotor_solidity", "rotor_disc_area_m2"):
            if not getattr(self, name) >= 0:
                raise ConfigError(f"RotaryWing.{name}={getattr(self, name)} must be >= 0")
        for name in ("tip_speed_mps", "induced_velocity_mps", "weight_n"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"RotaryWing.{name}={getattr(self, name)} must be > 0")
        if self.accel_mps2 is not None and not self.accel_mps2 > 0:
            raise ConfigError(f"accel_mps2={self.accel_mps2} must be > 0 m/s^2 (or None)")

    def power_w(self, speed_mps: float | np.ndarray) -> np.ndarray:
        """Propulsion power P(V), W, at horizontal speed ``speed_mps`` (m/s)."""
        v = np.asarray(speed_mps, dtype=float)
        v0 = self.induced_velocity_mps
        blade = self.blade_profile_w * (1.0 + 3.0 * v**2 / self.tip_speed_mps**2)
        induced = self.induced_w * np.sqrt(np.sqrt(1.0 + v**4 / (4.0 * v0**4))
                                           - v**2 / (2.0 * v0**2))
        parasite = (0.5 * self.fuselage_drag_ratio * self.air_density_kg_m3
                    * self.rotor_solidity * self.rotor_disc_area_m2 * v**3)
        return np.asarray(blade + induced + parasite)

    @property
    def hover_power_w(self) -> float:
        """P(0) = P0 + Pi, W."""
        return float(self.power_w(0.0))

    @property
    def mass_kg(self) -> float:
        """W / g, kg."""
        return self.weight_n / _G

    def leg_energy_j(self, lengths_m: np.ndarray, speed_mps: float) -> float:
        """Energy (J) to fly straight legs of ``lengths_m`` (m) at cruise ``speed_mps``."""
        lengths = np.asarray(lengths_m, dtype=float)
        lengths = lengths[lengths > 0]
        v = speed_mps
        if self.accel_mps2 is None:
            return float(lengths.sum() / v * self.power_w(v))
        a = self.accel_mps2
        ramp = v * v / a  # distance of speeding up plus slowing down to and from v
        peak = np.where(lengths >= ramp, v, np.sqrt(a * lengths))
        # time-integral of P over one ramp 0 -> peak at constant a: (peak/a) * mean P
        ramp_j = (peak / a) * (self.power_w(np.outer(peak, _GL_X)) @ _GL_W)
        cruise_j = np.maximum(lengths - ramp, 0.0) / v * self.power_w(v)
        kinetic_j = 0.5 * self.mass_kg * peak**2
        return float((2.0 * ramp_j + cruise_j + kinetic_j).sum())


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
    """Raise :class:`~sedmag.errors.ConfigError` unless ``name`` is an energy model."""
    if name not in ENERGY_MODELS:
        from sedmag.errors import ConfigError

        raise ConfigError(f"energy_model={name!r} is unknown; use "
                          f"{' or '.join(repr(m) for m in ENERGY_MODELS)}")
