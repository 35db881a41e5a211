"""The link budget: IEEE 802.15.4 Annex E path loss (paper eq. 12), forward and inverse.

Deterministic and noise-free: the one law that both a radio's configuration (its range,
:attr:`~sedmag.core.config.RadioConfig.sensor_range_m`) and every measured distance of
the random channel (:mod:`sedmag.physics.radio`) are defined by. It lives in the core so
that the configuration can state its ranges without importing the physics above it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from sedmag.core.config import RadioConfig

__all__ = ["FREE_SPACE_1M_DB", "path_loss_db", "inverse_path_loss", "range_for_power",
           "power_for_range", "A2G_ENVIRONMENTS", "a2g_los_probability"]

#: Annex E two-slope form: 40.2 + 20 log10(d) dB up to 8 m.
FREE_SPACE_1M_DB = 40.2


def path_loss_db(distance_m: np.ndarray | float, radio: RadioConfig) -> np.ndarray:
    """Path loss at ``distance_m`` (m), dB: ``58.5 + 33 log10(d / 8)`` (paper eq. 12)."""
    d = np.maximum(np.asarray(distance_m, dtype=float), 1e-9)
    far = radio.pl_ref_db + 10.0 * radio.exponent * np.log10(d / radio.ref_distance_m)
    if not radio.two_slope:
        return far
    near = FREE_SPACE_1M_DB + 20.0 * np.log10(d)
    return np.where(d <= radio.ref_distance_m, near, far)


def inverse_path_loss(loss_db: np.ndarray | float, radio: RadioConfig) -> np.ndarray:
    """Distance (m) at which the path loss equals ``loss_db`` (dB)."""
    loss = np.asarray(loss_db, dtype=float)
    far = radio.ref_distance_m * 10.0 ** ((loss - radio.pl_ref_db) / (10.0 * radio.exponent))
    if not radio.two_slope:
        return far
    near = 10.0 ** ((loss - FREE_SPACE_1M_DB) / 20.0)
    loss_at_ref = FREE_SPACE_1M_DB + 20.0 * np.log10(radio.ref_distance_m)
    return np.where(loss <= loss_at_ref, near, far)


def range_for_power(tx_power_dbm: float, radio: RadioConfig) -> float:
    """Range (m) at which a transmission at ``tx_power_dbm`` meets the sensitivity."""
    return float(inverse_path_loss(tx_power_dbm - radio.sensitivity_dbm, radio))


def power_for_range(range_m: float, radio: RadioConfig) -> float:
    """Least transmit power (dBm) whose range is ``range_m`` (m): power control."""
    return float(radio.sensitivity_dbm + path_loss_db(range_m, radio))


#: Air-to-ground channel parameters of Al-Hourani, Kandeepan and Lardner, "Optimal LAP
#: altitude for maximum coverage", IEEE Wireless Communications Letters 3(6), 2014,
#: Table I: environment -> (a, b, eta_LoS dB, eta_NLoS dB). The probability of line of
#: sight at elevation angle theta (degrees) is 1 / (1 + a exp(-b (theta - a))); a link's
#: mean path loss is free space plus eta of its state.
A2G_ENVIRONMENTS: dict[str, tuple[float, float, float, float]] = {
    "suburban": (4.88, 0.43, 0.1, 21.0),
    "urban": (9.61, 0.16, 1.0, 20.0),
    "dense-urban": (12.08, 0.11, 1.6, 23.0),
    "highrise-urban": (27.23, 0.08, 2.3, 34.0),
}


def a2g_los_probability(elevation_deg: np.ndarray | float, environment: str) -> np.ndarray:
    """Probability of line of sight at ``elevation_deg`` (degrees above the horizon) in
    ``environment`` (:data:`A2G_ENVIRONMENTS`)."""
    a, b, _, _ = A2G_ENVIRONMENTS[environment]
    theta = np.asarray(elevation_deg, dtype=float)
    return 1.0 / (1.0 + a * np.exp(-b * (theta - a)))
