"""A sensor's own check of its fix, before it counts as localized.

A fix from few, far or badly placed beacons can fit its measurements well and still be
tens of metres off (issue 25: at 80 % beacon loss, 57 of 240 sensors more than a radio
range off). The sensor can tell from what it holds, with the radio's noise model
(:mod:`sedmag.physics.radio`): a measured slant distance is the true one times
``exp(-e)``, ``e ~ N(0, sigma_log^2)``, ``sigma_log = sigma_db ln 10 / (10 n)``
(``n = 2`` for the air-to-ground line-of-sight law); a drone's GNSS error of
``sigma_g`` per axis adds about ``(sigma_g / d)^2`` to the variance of a beacon at slant
distance ``d``. At its fix ``p`` the sensor computes

* the **normalized residuals** of its beacons, ``(log d_i(p) - log s_i) / sigma_i``.
  Their sum of squares is chi-square with ``m - 2`` degrees of freedom (``m`` beacons,
  2 unknowns) when the fix is right; the test fails above the quantile of
  :data:`FALSE_ALARM` (:func:`chi2_threshold`).
* the **predicted error** of the fix: the largest semi-axis (1 sigma) of the inverse
  Fisher information of its beacons at ``p`` (the Cramer-Rao bound's ellipse,
  :mod:`sedmag.physics.bounds`, evaluated where the sensor believes it is). The test
  fails when it exceeds :data:`MAX_SIGMA_FRACTION` of the sensor range: such a fix is
  too uncertain to be counted, whatever its residuals (far beacons, near-collinear
  waypoints: the residuals of a wrong fix are then as small as those of the right one).

* the **other basin**: waypoints close to a line admit a second, mirror-image fit that
  is locally as precise (seen: Zcurve fixes 10-12 m off with a predicted error of
  1 m). The sensor refits from its fix's mirror images across the lines through pairs
  of its nearest waypoints, and from points on the measured circle around its nearest
  waypoint (a fix that can slide along an arc around one close waypoint: seen, an
  SSEDMAG-reduced fix 10 m off with a predicted error of 2 m) (:func:`mirror_fit`),
  keeping points and fits more than
  :data:`AMBIGUITY_SIGMAS` predicted standard deviations from the fix (where the fix's
  own basin would cost 25 more). When the best of them passes the residual test and
  costs at most the 1-dof quantile of :data:`FALSE_ALARM` more than the fix (a
  likelihood ratio the data cannot resolve), and the cost rises by :data:`RIDGE` between
  the two (a separate basin, not a point up the slope of the fix's own), the test fails.
* its **neighbour table**: a Hello link exists only between sensors within the radio
  range ``r`` of each other, so each neighbour that already holds a fix ``p_j`` must be
  within ``r`` of ``p``, up to :data:`LINK_SIGMAS` standard deviations of the two fixes'
  errors (:func:`link_excess`). (The link *lengths* are not tested: a neighbour's first
  fix from three beacons is often several metres off, with its predicted error, and a
  residual test on them rejected most right fixes on the tuning seeds.)

A fix that fails any of them stays unaccepted: the sensor is not localized, keeps listening,
and tries again with its next beacon (:class:`sedmag.world.truth.World`).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from scipy.stats import chi2

from sedmag.core.config import RadioConfig

__all__ = ["AMBIGUITY_SIGMAS", "FALSE_ALARM", "LINK_SIGMAS", "MAX_SIGMA_FRACTION", "RIDGE",
           "beacon_variances", "chi2_threshold", "fix_statistics", "link_excess",
           "log_range_sigma", "mirror_fit"]

#: Chance that the residual test rejects a right fix (a chi-square quantile per test).
FALSE_ALARM = 1e-3
#: The largest predicted 1-sigma error (semi-axis) of an accepted fix, as a fraction of
#: the sensor range: a fix's error is beyond half the range with probability at most
#: FALSE_ALARM, ``exp(-(r/2)^2 / (2 sigma^2))`` for an error ellipse whose major semi-axis
#: is ``sigma`` (the circular one of that semi-axis bounds it): ``sigma <= r / 7.43``.
#: (Three sigmas, ``r / 6``, let 1.1 % of such fixes be more than ``r/2`` off: seen,
#: 658 of 88,366 fixes accepted on the tuning grid, seeds 4000-4019.)
MAX_SIGMA_FRACTION = 0.5 / math.sqrt(2.0 * math.log(1.0 / FALSE_ALARM))
#: How far (predicted standard deviations) a second fit must be from the fix to be
#: another basin rather than the fix's own.
AMBIGUITY_SIGMAS = 5.0
#: How many standard deviations beyond the radio range a linked neighbour's fix may be.
LINK_SIGMAS = 3.0
#: How far (in units of the normalized cost, a chi-square) the cost must rise between a
#: fix and another fit for the two to be separate basins (:func:`mirror_fit`).
RIDGE = 1.0
#: Points sampled on the segment between them to find that rise.
_RIDGE_SAMPLES = 16
#: Points tried on the measured circle of a sensor's nearest waypoint (:func:`mirror_fit`).
_RING = 12
#: Floor of a log-range standard deviation (no shadowing: the solver's rounding).
_SIGMA_FLOOR = 1e-6


def log_range_sigma(radio: RadioConfig, *, beacon: bool = True) -> float:
    """Standard deviation of ``log`` of a measured distance under the noise model: a
    beacon's (``beacon``; the air-to-ground channel's line-of-sight law has exponent 2)
    or a Hello link's one estimate (the paper's law)."""
    exponent = 2.0 if beacon and radio.channel == "a2g" else radio.exponent
    return max(radio.sigma_db * math.log(10.0) / (10.0 * exponent), _SIGMA_FLOOR)


def beacon_variances(slant_m: np.ndarray, radio: RadioConfig, gnss_sigma_m: float) -> np.ndarray:
    """Variance of each beacon's log-range residual: shadowing plus the drone's GNSS
    error seen along the beacon's direction, ``(sigma_g / s)^2`` at measured slant
    distance ``s`` (m)."""
    s = np.maximum(np.asarray(slant_m, dtype=float), 1e-6)
    return log_range_sigma(radio) ** 2 + (gnss_sigma_m / s) ** 2


def chi2_threshold(dof: np.ndarray, false_alarm: float = FALSE_ALARM) -> np.ndarray:
    """The chi-square quantile ``1 - false_alarm`` for each number of degrees of freedom
    (``inf`` for 0: nothing to test)."""
    dof = np.asarray(dof)
    out = np.full(dof.shape, np.inf)
    some = dof > 0
    out[some] = chi2.isf(false_alarm, dof[some])
    return out


@numba.njit(cache=True, nogil=True)
def _statistics_kernel(offsets: np.ndarray, wx: np.ndarray, wy: np.ndarray, s: np.ndarray,
                       var: np.ndarray, px: np.ndarray, py: np.ndarray,
                       h2: float) -> tuple[np.ndarray, np.ndarray]:
    n = offsets.shape[0] - 1
    stat = np.zeros(n)
    major = np.full(n, np.inf)
    for k in range(n):
        fxx = 0.0
        fxy = 0.0
        fyy = 0.0
        total = 0.0
        for i in range(offsets[k], offsets[k + 1]):
            dx, dy = px[k] - wx[i], py[k] - wy[i]
            d2 = max(dx * dx + dy * dy + h2, 1e-12)
            r = 0.5 * math.log(d2) - math.log(max(s[i], 1e-6))
            total += r * r / var[i]
            jx, jy = dx / d2, dy / d2
            fxx += jx * jx / var[i]
            fxy += jx * jy / var[i]
            fyy += jy * jy / var[i]
        stat[k] = total
        det = fxx * fyy - fxy * fxy
        if det > 1e-12 * max(fxx * fyy, 1e-300):
            # the covariance is F^-1; its largest eigenvalue is 1 / F's smallest
            half = 0.5 * (fxx + fyy)
            root = math.sqrt(max(0.25 * (fxx - fyy) ** 2 + fxy * fxy, 0.0))
            smallest = half - root
            if smallest > 0:
                major[k] = 1.0 / smallest
    return stat, major


def fix_statistics(offsets: np.ndarray, waypoints: np.ndarray, slant_m: np.ndarray,
                   variances: np.ndarray, fixes: np.ndarray,
                   altitude_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Per sensor, at its fix: the sum of its squared normalized beacon residuals, and
    the variance (m^2) of its predicted error along the ellipse's major axis (``inf``
    where the beacons do not fix a position).

    Parameters
    ----------
    offsets : (S + 1,) int64; sensor ``i``'s beacons are rows ``offsets[i]:offsets[i + 1]``.
    waypoints : (R, 2) the beacons' ground positions, m.
    slant_m : (R,) measured slant distances, m.
    variances : (R,) each residual's variance (:func:`beacon_variances`).
    fixes : (S, 2) the sensors' fixes, m.
    altitude_m : the drone's altitude, m.
    """
    offsets = np.ascontiguousarray(offsets, dtype=np.int64)
    w = np.ascontiguousarray(waypoints, dtype=np.float64).reshape(-1, 2)
    p = np.ascontiguousarray(fixes, dtype=np.float64).reshape(-1, 2)
    return _statistics_kernel(offsets, np.ascontiguousarray(w[:, 0]),
                              np.ascontiguousarray(w[:, 1]),
                              np.ascontiguousarray(slant_m, dtype=np.float64),
                              np.ascontiguousarray(variances, dtype=np.float64),
                              np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1]),
                              float(altitude_m) ** 2)


@numba.njit(cache=True, nogil=True)
def _weighted_cost(px: float, py: float, wx: np.ndarray, wy: np.ndarray, log_s: np.ndarray,
                   var: np.ndarray, h2: float, out: np.ndarray) -> float:
    """Sum of squared normalized log-range residuals at ``(px, py)``; into ``out`` the
    Gauss-Newton sums ``(a, b, c, gx, gy)`` there."""
    total = a = b = c = gx = gy = 0.0
    for i in range(wx.shape[0]):
        dx, dy = px - wx[i], py - wy[i]
        d2 = max(dx * dx + dy * dy + h2, 1e-12)
        r = 0.5 * math.log(d2) - log_s[i]
        jx, jy = dx / d2, dy / d2
        total += r * r / var[i]
        a += jx * jx / var[i]
        b += jx * jy / var[i]
        c += jy * jy / var[i]
        gx += jx * r / var[i]
        gy += jy * r / var[i]
    out[0], out[1], out[2], out[3], out[4] = a, b, c, gx, gy
    return total


@numba.njit(cache=True, nogil=True)
def _refit_on_side(qx: float, qy: float, lx: float, ly: float, nx: float, ny: float,
                   wx: np.ndarray, wy: np.ndarray, log_s: np.ndarray, var: np.ndarray,
                   h2: float, iterations: int, sums: np.ndarray,
                   trial: np.ndarray) -> tuple[float, float, float]:
    """Levenberg-Marquardt from ``(qx, qy)`` that never crosses the line through
    ``(lx, ly)`` with unit normal ``(nx, ny)``; returns the point and its statistic."""
    off = (qx - lx) * nx + (qy - ly) * ny
    cost = _weighted_cost(qx, qy, wx, wy, log_s, var, h2, sums)
    mu = 1e-3
    for _ in range(iterations):
        a, b, c = sums[0], sums[1], sums[2]
        damp = mu * (0.5 * (a + c) + 1e-6)
        a += damp
        c += damp
        det = a * c - b * b
        if not det > 0:
            break
        sx = -(c * sums[3] - b * sums[4]) / det
        sy = -(a * sums[4] - b * sums[3]) / det
        if max(abs(sx), abs(sy)) < 1e-9:
            break
        if ((qx + sx - lx) * nx + (qy + sy - ly) * ny) * off <= 0:
            mu *= 10.0  # a step across the line is the other basin's: refused
            continue
        new = _weighted_cost(qx + sx, qy + sy, wx, wy, log_s, var, h2, trial)
        if new < cost:
            qx, qy, cost = qx + sx, qy + sy, new
            sums[:] = trial
            mu *= 0.3
        else:
            mu *= 10.0
    return qx, qy, cost


@numba.njit(cache=True, nogil=True)
def _separated(px: float, py: float, qx: float, qy: float, fix_cost: float, cost: float,
               wx: np.ndarray, wy: np.ndarray, log_s: np.ndarray, var: np.ndarray,
               h2: float, sums: np.ndarray) -> bool:
    """Whether the cost rises by :data:`RIDGE` above both ends somewhere on the segment
    from the fix ``(px, py)`` to ``(qx, qy)``: a second basin, not a point up the slope
    of the fix's own (beacons a metre from the sensor make the Fisher information at the
    fix far sharper than the basin, so "many predicted deviations away" alone is no
    second basin)."""
    top = max(fix_cost, cost) + RIDGE
    for t in range(1, _RIDGE_SAMPLES):
        f = t / _RIDGE_SAMPLES
        if _weighted_cost(px + f * (qx - px), py + f * (qy - py), wx, wy, log_s, var, h2,
                          sums) > top:
            return True
    return False


@numba.njit(cache=True, nogil=True)
def _mirror_kernel(offsets: np.ndarray, wx_all: np.ndarray, wy_all: np.ndarray,
                   s_all: np.ndarray, var_all: np.ndarray, px: np.ndarray, py: np.ndarray,
                   away: np.ndarray, h2: float, nearest: int,
                   iterations: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = offsets.shape[0] - 1
    ax = np.full(n, np.nan)
    ay = np.full(n, np.nan)
    stat = np.full(n, np.inf)
    sums = np.empty(5)
    trial = np.empty(5)
    for k in range(n):
        lo, hi = offsets[k], offsets[k + 1]
        m = hi - lo
        wx, wy, var = wx_all[lo:hi], wy_all[lo:hi], var_all[lo:hi]
        s = s_all[lo:hi]
        log_s = np.log(np.maximum(s, 1e-6))
        order = np.argsort(s, kind="mergesort")
        fix_cost = _weighted_cost(px[k], py[k], wx, wy, log_s, var, h2, sums)
        top = min(m, nearest)
        for u in range(top):
            for v in range(u + 1, top):
                i, j = order[u], order[v]
                dx, dy = wx[j] - wx[i], wy[j] - wy[i]
                length = math.hypot(dx, dy)
                if length < 1e-6:
                    continue
                nx, ny = -dy / length, dx / length
                off = (px[k] - wx[i]) * nx + (py[k] - wy[i]) * ny
                if abs(off) < 1e-9:
                    continue
                qx, qy, cost = _refit_on_side(px[k] - 2.0 * off * nx, py[k] - 2.0 * off * ny,
                                              wx[i], wy[i], nx, ny, wx, wy, log_s, var, h2,
                                              iterations, sums, trial)
                if cost < stat[k] and math.hypot(qx - px[k], qy - py[k]) > away[k] and _separated(
                        px[k], py[k], qx, qy, fix_cost, cost, wx, wy, log_s, var, h2, trial):
                    ax[k], ay[k], stat[k] = qx, qy, cost
        # points on the measured circle of the nearest waypoint, and where they lead:
        # a fit that far along an arc around one close waypoint is not pinned down
        c0 = order[0]
        radius = math.sqrt(max(s[c0] * s[c0] - h2, 0.0))
        for q in range(_RING):
            angle = 2.0 * math.pi * q / _RING
            qx, qy = wx[c0] + radius * math.cos(angle), wy[c0] + radius * math.sin(angle)
            cost = _weighted_cost(qx, qy, wx, wy, log_s, var, h2, sums)
            if cost < stat[k] and math.hypot(qx - px[k], qy - py[k]) > away[k] and _separated(
                        px[k], py[k], qx, qy, fix_cost, cost, wx, wy, log_s, var, h2, trial):
                ax[k], ay[k], stat[k] = qx, qy, cost
            qx, qy, cost = _refit_on_side(qx, qy, qx, qy - 1e9, 0.0, 1.0, wx, wy, log_s, var,
                                          h2, iterations, sums, trial)
            if cost < stat[k] and math.hypot(qx - px[k], qy - py[k]) > away[k] and _separated(
                        px[k], py[k], qx, qy, fix_cost, cost, wx, wy, log_s, var, h2, trial):
                ax[k], ay[k], stat[k] = qx, qy, cost
    return ax, ay, stat


def mirror_fit(offsets: np.ndarray, waypoints: np.ndarray, slant_m: np.ndarray,
               variances: np.ndarray, fixes: np.ndarray, altitude_m: float,
               away_m: np.ndarray, *, nearest: int = 6,
               iterations: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """The best other basin of each sensor's fit, at least ``away_m`` (S,) m from its
    fix: for each line through two of its ``nearest`` waypoints (by measured range),
    Levenberg-Marquardt on the normalized residuals from the fix's mirror image across
    that line, never crossing it (the flip ambiguity of waypoints near a line); and
    each of ``_RING`` points on the measured circle around the nearest waypoint, and
    the unconstrained fit from it (a fix free to slide along that circle); of these,
    only those behind a rise of :data:`RIDGE` on the segment from the fix. Returns
    the (S, 2) alternatives, m (NaN: none), and their statistics (as
    :func:`fix_statistics`'s first; ``inf``: none)."""
    offsets = np.ascontiguousarray(offsets, dtype=np.int64)
    w = np.ascontiguousarray(waypoints, dtype=np.float64).reshape(-1, 2)
    p = np.ascontiguousarray(fixes, dtype=np.float64).reshape(-1, 2)
    ax, ay, stat = _mirror_kernel(offsets, np.ascontiguousarray(w[:, 0]),
                                  np.ascontiguousarray(w[:, 1]),
                                  np.ascontiguousarray(slant_m, dtype=np.float64),
                                  np.ascontiguousarray(variances, dtype=np.float64),
                                  np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1]),
                                  np.ascontiguousarray(away_m, dtype=np.float64),
                                  float(altitude_m) ** 2, int(nearest), int(iterations))
    return np.column_stack([ax, ay]), stat


def link_excess(fixes: np.ndarray, neighbour_fixes: np.ndarray, fix_var: np.ndarray,
                neighbour_var: np.ndarray, range_m: float) -> np.ndarray:
    """How far beyond the radio range two linked sensors' fixes are, in standard
    deviations of their separation: ``(|p - p_j| - r) / sqrt(var + var_j)`` per row
    (``fixes`` and ``neighbour_fixes`` (K, 2), m; the fixes' error variances (K,), m^2;
    ``range_m`` the sensor range r, m). A Hello link exists only within the range, so a
    link whose excess is above :data:`LINK_SIGMAS` says one of the two fixes is wrong."""
    sep = np.hypot(*(np.asarray(fixes) - np.asarray(neighbour_fixes)).T)
    spread = np.sqrt(np.maximum(np.asarray(fix_var) + np.asarray(neighbour_var), 1e-12))
    return np.asarray((sep - range_m) / spread)
