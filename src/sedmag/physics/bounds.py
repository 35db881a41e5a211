"""Lower bounds, for reporting how close a mission is to the limit (shared/BASELINES.md).

:func:`position_crlb` is the Cramer-Rao bound on position error for RSS ranging under
log-normal shadowing (Patwari et al., IEEE Trans. Signal Processing 51(8), 2003), from
the beacons each sensor actually heard. With path-loss exponent ``n`` and shadowing
``sigma`` (dB), ``b = (10 n / (sigma ln 10))^2`` and, over a sensor's beacons,
``F = b sum_i u_i u_i^T / d_i^4`` with ``u_i`` the ground offset from the waypoint and
``d_i`` the slant distance; then ``E|p_hat - p|^2 >= trace(F^-1)``. The simulator
evaluates it at the true positions, after the mission (evaluation, not planning).

It is computed as ``sqrt(trace(G^-1)) / sqrt(b)`` with ``G = F / b`` the geometry
alone: ``b`` itself overflows for ``sigma`` below about 1e-153 dB (``--sigma 1e-250``
was an ``OverflowError``, issue 20) and ``det F`` for ``sigma`` below about 1e-75,
while the bound is simply proportional to ``sigma``.
"""

from __future__ import annotations

import math

import numpy as np

from sedmag.core.config import RadioConfig

__all__ = ["crlb_scale", "position_crlb", "position_crlb_ragged"]


def crlb_scale(radio: RadioConfig) -> float:
    """``1 / sqrt(b) = sigma ln 10 / (10 n)``, m per unit of ``sqrt(trace(G^-1))``: the
    bound's factor of the radio (finite for every sigma, 0 without shadowing)."""
    return radio.sigma_db * math.log(10.0) / (10.0 * radio.exponent)


def position_crlb(positions: np.ndarray, waypoints: np.ndarray, mask: np.ndarray,
                  altitude_m: float, radio: RadioConfig) -> np.ndarray:
    """Root of the Cramer-Rao bound on each sensor's squared position error, m.

    Parameters
    ----------
    positions : (S, 2) sensor positions, m.
    waypoints : (S, M, 2) the beacons' ground positions, m (padded).
    mask : (S, M) which entries are real beacons.
    altitude_m : drone altitude, m.
    radio : path-loss exponent and shadowing sigma (dB).

    Returns
    -------
    (S,) bound, m: 0 without shadowing; NaN where the beacons cannot fix a position.
    """
    s = positions.shape[0]
    if radio.sigma_db == 0:
        return np.zeros(s)
    u = positions[:, None, :] - waypoints
    d2 = (u * u).sum(axis=2) + altitude_m * altitude_m
    w = np.where(mask, 1.0 / np.maximum(d2, 1e-12) ** 2, 0.0)
    fxx = (w * u[..., 0] ** 2).sum(axis=1)
    fxy = (w * u[..., 0] * u[..., 1]).sum(axis=1)
    fyy = (w * u[..., 1] ** 2).sum(axis=1)
    det = fxx * fyy - fxy * fxy
    ok = det > 1e-12 * np.maximum(fxx * fyy, 1e-300)
    return np.where(ok, np.sqrt((fxx + fyy) / np.where(ok, det, 1.0)) * crlb_scale(radio),
                    np.nan)


def position_crlb_ragged(positions: np.ndarray, offsets: np.ndarray, waypoints: np.ndarray,
                         altitude_m: float, radio: RadioConfig) -> np.ndarray:
    """:func:`position_crlb` on ragged beacon lists (no padding to the longest), m.

    Parameters
    ----------
    positions : (S, 2) sensor positions, m.
    offsets : (S + 1,) int64; sensor ``i``'s beacons are rows ``offsets[i]:offsets[i + 1]``.
    waypoints : (R, 2) the beacons' ground positions, m.
    altitude_m : drone altitude, m.
    radio : path-loss exponent and shadowing sigma (dB).
    """
    s = positions.shape[0]
    if radio.sigma_db == 0:
        return np.zeros(s)
    row = np.repeat(np.arange(s), np.diff(offsets))
    u = positions[row] - waypoints
    d2 = (u * u).sum(axis=1) + altitude_m * altitude_m
    w = 1.0 / np.maximum(d2, 1e-12) ** 2
    fxx = np.bincount(row, weights=w * u[:, 0] ** 2, minlength=s)
    fxy = np.bincount(row, weights=w * u[:, 0] * u[:, 1], minlength=s)
    fyy = np.bincount(row, weights=w * u[:, 1] ** 2, minlength=s)
    det = fxx * fyy - fxy * fxy
    ok = det > 1e-12 * np.maximum(fxx * fyy, 1e-300)
    return np.where(ok, np.sqrt((fxx + fyy) / np.where(ok, det, 1.0)) * crlb_scale(radio),
                    np.nan)
