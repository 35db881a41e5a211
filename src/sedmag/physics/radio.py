"""Radio model: IEEE 802.15.4 Annex E path loss (paper eq. 12) with log-normal shadowing.

Shadowing perturbs the *measured* RSS, from which the receiver estimates distance by
inverting the same law. Because the law is logarithmic, the estimate does not depend on
the transmit power (which the beacon carries): it is the true distance times
``10**(-X / (10 n))`` with ``X ~ N(0, sigma)``, a multiplicative error of about 12 % at
sigma = sqrt(3) dB.

Reception (``RadioConfig.reception``): under ``"measured"`` (default) a receiver hears a
transmission whose range is ``R`` iff its measured RSS meets the sensitivity, which is
exactly iff its distance *estimate* is at most ``R`` (:func:`hears`); under ``"disk"``
iff the true distance is. The simulator draws the shadowing only for receivers within
:func:`candidate_range` (beyond it the chance of hearing is below ``Phi(-6)``, 1e-9).

The air-to-ground channel (``RadioConfig.channel = "a2g"``, beacons only;
:func:`measure_a2g`): Al-Hourani, Kandeepan and Lardner (2014). Each (beacon, sensor)
link is in line of sight with probability ``1 / (1 + a exp(-b (theta - a)))`` at
elevation ``theta`` (degrees); its path loss is free space at 2.4 GHz, ``40.2 + 20
log10(d)`` dB, plus ``eta_LoS`` or ``eta_NLoS``, plus shadowing of ``sigma_db`` (line of
sight) or ``nlos_sigma_db``. The sensor, which cannot tell the state, inverts the
line-of-sight law: a link without line of sight reads ``10**((eta_NLoS - eta_LoS) / 20)``
times too far (about 11x in the suburbs) and is usually not heard at all. The drone's
power control sets a beacon's range under that same line-of-sight law.
"""

from __future__ import annotations

import numpy as np

from sedmag.core.config import RadioConfig
from sedmag.core.pathloss import (
    A2G_ENVIRONMENTS,
    FREE_SPACE_1M_DB,
    a2g_los_probability,
    inverse_path_loss,
    path_loss_db,
)

__all__ = [
    "measure_rss_dbm",
    "distance_from_rss",
    "measure_distance",
    "slant_to_ground",
    "ground_to_slant",
    "hears",
    "candidate_range",
    "measure_a2g",
    "RECEPTION_TAIL_SIGMAS",
]

#: Receivers farther than the range plus this many shadowing sigmas of path loss are
#: never drawn: their chance of hearing, ``Phi(-6)``, is about 1e-9.
RECEPTION_TAIL_SIGMAS = 6.0

def measure_rss_dbm(distance_m: np.ndarray, tx_power_dbm: float, radio: RadioConfig,
                    rng: np.random.Generator) -> np.ndarray:
    """Received power (dBm) at true distances ``distance_m`` (m), with shadowing."""
    distance_m = np.asarray(distance_m, dtype=float)
    clean = tx_power_dbm - path_loss_db(distance_m, radio)
    if radio.sigma_db == 0:
        return clean
    return clean + rng.normal(0.0, radio.sigma_db, size=distance_m.shape)


def distance_from_rss(rss_dbm: np.ndarray, tx_power_dbm: float,
                      radio: RadioConfig) -> np.ndarray:
    """Distance estimate (m) from a received power (dBm) and the transmit power (dBm)."""
    return inverse_path_loss(tx_power_dbm - np.asarray(rss_dbm, dtype=float), radio)


def measure_distance(distance_m: np.ndarray, radio: RadioConfig,
                     rng: np.random.Generator) -> np.ndarray:
    """RSS-estimated distances (m) for true distances ``distance_m`` (m).

    One shadowing draw per element, through the full RSS round trip.
    """
    rss = measure_rss_dbm(distance_m, radio.tx_power_dbm, radio, rng)
    return distance_from_rss(rss, radio.tx_power_dbm, radio)


def slant_to_ground(slant_m: np.ndarray | float, altitude_m: float) -> np.ndarray:
    """Ground distance (m) under a drone at ``altitude_m`` (m): ``sqrt(s^2 - h^2)``, >= 0."""
    s = np.asarray(slant_m, dtype=float)
    return np.sqrt(np.maximum(s * s - altitude_m * altitude_m, 0.0))


def ground_to_slant(ground_m: np.ndarray | float, altitude_m: float) -> np.ndarray:
    """Slant distance (m) from a drone at ``altitude_m`` (m) to a point ``ground_m`` away."""
    g = np.asarray(ground_m, dtype=float)
    return np.sqrt(g * g + altitude_m * altitude_m)


def hears(measured_m: np.ndarray, true_m: np.ndarray, range_m: float,
          radio: RadioConfig) -> np.ndarray:
    """Which receivers hear a transmission of slant range ``range_m`` (m).

    ``measured_m`` are the receivers' RSS-estimated slant distances (m), ``true_m`` the
    true ones (m). Under ``"measured"`` reception a receiver hears iff its measured RSS
    is at least the sensitivity, which is iff ``measured_m <= range_m`` (the estimate
    inverts the same path-loss law); under ``"disk"`` iff ``true_m <= range_m``.
    """
    if radio.reception == "disk":
        return np.asarray(true_m) <= range_m
    return np.asarray(measured_m) <= range_m


def candidate_range(range_m: float, radio: RadioConfig) -> float:
    """Largest true slant distance (m) at which a transmission of range ``range_m`` (m)
    can be heard with a chance above ``Phi(-RECEPTION_TAIL_SIGMAS)``: ``range_m`` itself
    for disk reception or no shadowing. Under the air-to-ground channel the beacon's
    reach is set by the line-of-sight law (exponent 2; a link without line of sight
    only reads farther)."""
    if radio.reception == "disk":
        return float(range_m)
    if radio.channel == "a2g":  # the larger of the two states' tails
        _, _, eta_los, eta_nlos = A2G_ENVIRONMENTS[radio.a2g_environment]
        tail_db = max(RECEPTION_TAIL_SIGMAS * radio.sigma_db,
                      RECEPTION_TAIL_SIGMAS * radio.nlos_sigma_db - (eta_nlos - eta_los))
        with np.errstate(over="ignore"):
            return float(range_m * 10.0 ** (max(tail_db, 0.0) / 20.0))
    if radio.sigma_db == 0:
        return float(range_m)
    margin = RECEPTION_TAIL_SIGMAS * radio.sigma_db
    with np.errstate(over="ignore"):  # a huge sigma reaches everyone: inf is the answer
        return float(inverse_path_loss(path_loss_db(range_m, radio) + margin, radio))


def measure_a2g(slant_m: np.ndarray, elevation_deg: np.ndarray, radio: RadioConfig,
                rng: np.random.Generator) -> np.ndarray:
    """RSS-estimated slant distances (m) of beacon links under the air-to-ground channel
    (module notes), for true slant distances ``slant_m`` (m) at elevations
    ``elevation_deg`` (degrees). Draws, in order: one uniform per link (its state), one
    normal per link (its shadowing)."""
    slant = np.maximum(np.asarray(slant_m, dtype=float), 1e-9)
    _, _, eta_los, eta_nlos = A2G_ENVIRONMENTS[radio.a2g_environment]
    los = rng.random(slant.shape) < a2g_los_probability(elevation_deg, radio.a2g_environment)
    sigma = np.where(los, radio.sigma_db, radio.nlos_sigma_db)
    loss = FREE_SPACE_1M_DB + 20.0 * np.log10(slant) + np.where(los, eta_los, eta_nlos) \
        + sigma * rng.standard_normal(slant.shape)
    return 10.0 ** ((loss - FREE_SPACE_1M_DB - eta_los) / 20.0)
