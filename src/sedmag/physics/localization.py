"""Trilateration on slant ranges, batched over sensors, and the collinearity test.

A sensor on the ground at unknown ``p = (x, y)`` holds beacons from waypoints ``w_i``
(ground projections of the drone, m) at known altitude ``h`` (m), each with a measured
slant distance ``s_i`` (m). Solving on slant ranges with ``h`` known avoids the
ill-conditioned slant-to-ground conversion near nadir.

Solver
------
1. Linear start: weighted least squares on ``-2 w_i . p + |p|^2 = s_i^2 - h^2 - |w_i|^2``
   with ``|p|^2`` as a third unknown (rows weighted by ``1 / s_i^2``).
2. Levenberg-Marquardt on log-range residuals ``r_i = log d_i(p) - log s_i`` with
   ``d_i(p) = sqrt(|p - w_i|^2 + h^2)``. Log-normal shadowing makes the measured distance
   the true one times a log-normal factor, so this is the maximum-likelihood fit (closer
   beacons, which are more precise in metres, weigh more).
3. The refinement runs a few iterations from each of eight starts (the linear solution,
   its mirror image across the waypoints' best-fit line, and the six waypoints with the
   smallest measured ranges), then continues from the lowest-cost one: with few or far
   beacons the cost has several basins, and the linear start can lie in a wrong one
   (seen: 15 m errors from a single start, 11 m from three).

The solver is a compiled kernel (numba, :func:`trilaterate_ragged`) that walks ragged
beacon lists (one offset per sensor into flat arrays) sensor by sensor: no padding to the
longest list and no copy of the data per start, so memory is the beacons themselves and
a single sensor costs microseconds instead of numpy's per-call overhead (about 1 ms).
:func:`trilaterate` keeps the padded ``(S, M)`` interface on top of it. The vectorized
numpy solver it replaced stays as :func:`_trilaterate_reference`: tests check that the
two agree within 1e-6 m on the beacons of real missions. (They are not bit-identical:
the reference stops iterating when every sensor of the batch has converged, the kernel
when this sensor has, and sums run in a different order; both differ by rounding, far
below a micrometre.) ``scipy.optimize.least_squares`` is the per-sensor reference of the
objective in tests.

Collinearity test
-----------------
A sensor may localize once it holds beacons from at least ``k`` *distinct* waypoints
(two waypoints closer than ``tol`` are one) that are *not collinear*: the RMS distance of
its waypoints from their best-fit line (the square root of the smaller eigenvalue of
their 2 x 2 scatter matrix) is at least ``tol``. Three waypoints on a line admit two
mirror-image solutions; the test rejects them and anything too close to them.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["pad_ragged", "can_localize", "can_localize_ragged", "trilaterate",
           "trilaterate_ragged", "line_spread", "ragged_offsets"]

_MIN_DISTANCE_M = 1e-6
_SCOUT_ITERATIONS = 4  # iterations from each start before the best basin is kept
_WAYPOINT_STARTS = 6  # the nearest waypoints (by measured range) used as starts
_STEP_TOL_M = 1e-9  # refinement stops once every proposed step is shorter than this


def pad_ragged(counts: np.ndarray, *columns: np.ndarray) -> tuple[np.ndarray, ...]:
    """Pad concatenated per-sensor rows into ``(S, M)`` arrays plus a mask.

    Parameters
    ----------
    counts : (S,) rows per sensor; the columns hold the sensors' rows one after another.
    columns : arrays of shape (sum(counts), ...) to pad.

    Returns
    -------
    (mask, *padded) with mask of shape (S, M), M = max(counts), and each padded column
    of shape (S, M, ...) (zeros where the mask is False).
    """
    counts = np.asarray(counts, dtype=np.int64)
    s = counts.shape[0]
    m = int(counts.max()) if s else 0
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]]) if s else counts
    slot = np.arange(int(counts.sum())) - np.repeat(starts, counts)
    row = np.repeat(np.arange(s), counts)
    mask = np.zeros((s, m), dtype=bool)
    mask[row, slot] = True
    out = [mask]
    for col in columns:
        padded = np.zeros((s, m) + col.shape[1:], dtype=col.dtype)
        padded[row, slot] = col
        out.append(padded)
    return tuple(out)


def line_spread(waypoints: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """RMS distance (m) of each sensor's waypoints from their best-fit line, shape (S,)."""
    w = mask.astype(float)[..., None]
    n = np.maximum(mask.sum(axis=1), 1)[:, None]
    mean = (waypoints * w).sum(axis=1) / n
    c = (waypoints - mean[:, None, :]) * w
    sxx = (c[..., 0] ** 2).sum(axis=1) / n[:, 0]
    syy = (c[..., 1] ** 2).sum(axis=1) / n[:, 0]
    sxy = (c[..., 0] * c[..., 1]).sum(axis=1) / n[:, 0]
    half_trace = 0.5 * (sxx + syy)
    root = np.sqrt(np.maximum(0.25 * (sxx - syy) ** 2 + sxy**2, 0.0))
    return np.sqrt(np.maximum(half_trace - root, 0.0))


def can_localize(waypoints: np.ndarray, mask: np.ndarray, min_beacons: int,
                 tol_m: float) -> np.ndarray:
    """Which sensors hold >= ``min_beacons`` distinct, non-collinear waypoints.

    Parameters
    ----------
    waypoints : (S, M, 2) beacon positions, m.
    mask : (S, M) which entries are real.
    min_beacons : k, distinct waypoints required (>= 3).
    tol_m : distinctness and collinearity tolerance, m (see module notes).
    """
    if waypoints.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    diff = waypoints[:, :, None, :] - waypoints[:, None, :, :]
    close = (np.einsum("smnk,smnk->smn", diff, diff) < tol_m * tol_m)
    close &= mask[:, :, None] & mask[:, None, :]
    earlier = np.tril(np.ones(close.shape[1:], dtype=bool), k=-1)
    duplicate = (close & earlier[None]).any(axis=2)
    distinct = (mask & ~duplicate).sum(axis=1)
    return (distinct >= min_beacons) & (line_spread(waypoints, mask) >= tol_m)


def _linear_start(w: np.ndarray, s: np.ndarray, mask: np.ndarray, h: float) -> np.ndarray:
    """Weighted linear least squares in (x, y, R = |p|^2), rows weighted by 1 / s^2.

    ``-2 w_i . p + R = s_i^2 - h^2 - |w_i|^2`` is linear in (x, y, R). Its error grows like
    ``d_i^2`` under multiplicative ranging noise, hence the weights. The constraint
    ``R = |p|^2`` is dropped; the nonlinear refinement restores it.
    """
    weight = mask / np.maximum(s, _MIN_DISTANCE_M) ** 2
    a = np.concatenate([-2.0 * w, np.ones(w.shape[:2] + (1,))], axis=2)
    b = s * s - h * h - (w**2).sum(axis=2)
    ata = np.einsum("smi,sm,smj->sij", a, weight, a)
    ridge = 1e-9 * np.trace(ata, axis1=1, axis2=2) + 1e-12  # degenerate (collinear) input
    ata = ata + ridge[:, None, None] * np.eye(3)
    atb = np.einsum("smi,sm,sm->si", a, weight, b)
    return np.linalg.solve(ata, atb[..., None])[..., :2, 0]


def _mirror(p: np.ndarray, w: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``p`` reflected across the best-fit line of the waypoints (the flip ambiguity)."""
    wt = mask.astype(float)[..., None]
    mean = (w * wt).sum(axis=1) / np.maximum(mask.sum(axis=1), 1)[:, None]
    c = (w - mean[:, None, :]) * wt
    cov = np.einsum("smi,smj->sij", c, c)
    _, vecs = np.linalg.eigh(cov)
    normal = vecs[:, :, 0]  # eigenvector of the smaller eigenvalue: the line's normal
    off = ((p - mean) * normal).sum(axis=1, keepdims=True)
    return p - 2.0 * off * normal


def ragged_offsets(counts: np.ndarray) -> np.ndarray:
    """``(S + 1,)`` int64 offsets of ``S`` consecutive ragged lists of ``counts`` rows."""
    out = np.zeros(len(counts) + 1, dtype=np.int64)
    np.cumsum(counts, out=out[1:])
    return out


def trilaterate(waypoints: np.ndarray, slant_m: np.ndarray, mask: np.ndarray,
                altitude_m: float, *, iterations: int = 20) -> np.ndarray:
    """Estimate ground positions (m) from slant ranges, batched; shape (S, 2).

    The padded interface of :func:`trilaterate_ragged` (same kernel, same results).

    Parameters
    ----------
    waypoints : (S, M, 2) beacon positions (drone ground projections), m.
    slant_m : (S, M) measured slant distances, m.
    mask : (S, M) which entries are real beacons.
    altitude_m : the drone's altitude h, m.
    iterations : Levenberg-Marquardt iterations after the linear start.
    """
    mask = np.asarray(mask, dtype=bool)
    offsets = ragged_offsets(mask.sum(axis=1))
    return trilaterate_ragged(offsets, np.asarray(waypoints, dtype=float)[mask],
                              np.asarray(slant_m, dtype=float)[mask], altitude_m,
                              iterations=iterations)


def trilaterate_ragged(offsets: np.ndarray, waypoints: np.ndarray, slant_m: np.ndarray,
                       altitude_m: float, *, iterations: int = 20) -> np.ndarray:
    """Estimate ground positions (m) from ragged beacon lists; shape (S, 2).

    Parameters
    ----------
    offsets : (S + 1,) int64; sensor ``i`` holds rows ``offsets[i]:offsets[i + 1]``.
    waypoints : (R, 2) beacon positions (drone ground projections), m.
    slant_m : (R,) measured slant distances, m.
    altitude_m : the drone's altitude h, m.
    iterations : Levenberg-Marquardt iterations after the multi-start scout.

    Returns
    -------
    (S, 2) estimates, m; NaN for a sensor without beacons. The method is the module's
    (linear start, eight scouted starts, LM on log-range residuals), run per sensor.
    """
    offsets = np.ascontiguousarray(offsets, dtype=np.int64)
    if offsets.shape[0] <= 1:
        return np.zeros((0, 2))
    w = np.ascontiguousarray(waypoints, dtype=np.float64).reshape(-1, 2)
    s = np.ascontiguousarray(slant_m, dtype=np.float64).reshape(-1)
    return _trilaterate_kernel(offsets, w[:, 0].copy(), w[:, 1].copy(), s,
                               float(altitude_m), int(iterations))


def _trilaterate_reference(waypoints: np.ndarray, slant_m: np.ndarray, mask: np.ndarray,
                           altitude_m: float, *, iterations: int = 20) -> np.ndarray:
    """The vectorized numpy solver the kernel replaced (reference for tests); shape (S, 2).

    Parameters
    ----------
    waypoints : (S, M, 2) beacon positions (drone ground projections), m.
    slant_m : (S, M) measured slant distances, m.
    mask : (S, M) which entries are real beacons.
    altitude_m : the drone's altitude h, m.
    iterations : Levenberg-Marquardt iterations after the linear start.
    """
    if waypoints.shape[0] == 0:
        return np.zeros((0, 2))
    h = float(altitude_m)
    s = np.maximum(np.where(mask, slant_m, 1.0), _MIN_DISTANCE_M)
    linear = _linear_start(waypoints, s, mask, h)
    # the _WAYPOINT_STARTS nearest waypoints by measured range (the nearest repeated where
    # a sensor holds fewer)
    by_range = np.argsort(np.where(mask, s, np.inf), axis=1, kind="stable")
    by_range = by_range[:, :_WAYPOINT_STARTS]
    real = np.take_along_axis(mask, by_range, axis=1)
    by_range = np.where(real, by_range, by_range[:, :1])
    rows = np.arange(s.shape[0])[:, None]
    starts = (linear, _mirror(linear, waypoints, mask),
              *np.moveaxis(waypoints[rows, by_range], 1, 0))
    k = len(starts)
    # All starts in one batch (the sensors' data stacked k times), a few iterations each;
    # then only the best basin is refined to convergence.
    p, cost = _refine(np.concatenate(starts), np.tile(waypoints, (k, 1, 1)), np.tile(s, (k, 1)),
                      np.tile(mask, (k, 1)), h, _SCOUT_ITERATIONS)
    best = np.argmin(cost.reshape(k, -1), axis=0)
    p = p.reshape(k, -1, 2)[best, np.arange(s.shape[0])]
    return _refine(p, waypoints, s, mask, h, iterations)[0]


def _refine(p: np.ndarray, waypoints: np.ndarray, s: np.ndarray, mask: np.ndarray, h: float,
            iterations: int) -> tuple[np.ndarray, np.ndarray]:
    """Levenberg-Marquardt on log-range residuals from ``p``; returns (p, cost).

    The 2 x 2 normal equations are solved in closed form. Iteration stops early once
    every proposed step is shorter than ``_STEP_TOL_M``.
    """
    weight = mask.astype(float)
    log_s = np.log(s)
    wx, wy = waypoints[..., 0], waypoints[..., 1]

    def residuals(q: np.ndarray) -> tuple[np.ndarray, ...]:
        dx, dy = q[:, 0:1] - wx, q[:, 1:2] - wy
        d2 = np.maximum(dx * dx + dy * dy + h * h, _MIN_DISTANCE_M**2)
        return (0.5 * np.log(d2) - log_s) * weight, dx, dy, d2

    r, dx, dy, d2 = residuals(p)
    cost = (r * r).sum(axis=1)
    mu = np.full(p.shape[0], 1e-3)
    for _ in range(iterations):
        jx, jy = dx / d2 * weight, dy / d2 * weight
        a, b, c = (jx * jx).sum(axis=1), (jx * jy).sum(axis=1), (jy * jy).sum(axis=1)
        gx, gy = (jx * r).sum(axis=1), (jy * r).sum(axis=1)
        damp = mu * (0.5 * (a + c) + 1e-6)
        a, c = a + damp, c + damp
        det = a * c - b * b
        step = np.stack([-(c * gx - b * gy) / det, -(a * gy - b * gx) / det], axis=1)
        trial = p + step
        r_t, dx_t, dy_t, d2_t = residuals(trial)
        cost_t = (r_t * r_t).sum(axis=1)
        better = cost_t < cost
        if np.abs(step).max() < _STEP_TOL_M:
            break
        p = np.where(better[:, None], trial, p)
        keep = better[:, None]
        r, dx, dy, d2 = (np.where(keep, new, old) for new, old in
                         ((r_t, r), (dx_t, dx), (dy_t, dy), (d2_t, d2)))
        cost = np.where(better, cost_t, cost)
        mu = np.where(better, mu * 0.3, mu * 10.0)
    return p, cost


# ----------------------------------------------------------------- compiled kernels (numba)
# Each mirrors one numpy function above, for one sensor at a time: _lm_kernel is _refine,
# _linear_kernel is _linear_start, _mirror_kernel is _mirror, _spread_kernel is
# line_spread. error_model="numpy": a zero determinant gives inf/nan as in numpy (the step
# is then rejected), not an exception.

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _cost_sums(px: float, py: float, wx: np.ndarray, wy: np.ndarray, log_s: np.ndarray,
               h2: float, out: np.ndarray) -> float:
    """Cost at ``(px, py)`` (sum of squared log-range residuals), and into ``out`` the
    normal-equation sums ``(a, b, c, gx, gy)`` there, in one pass: each sum is
    accumulated in the same order and with the same operations as :func:`_lm_steps` did
    in a pass of its own, so the values are bit-identical."""
    total = 0.0
    a = 0.0
    b = 0.0
    c = 0.0
    gx = 0.0
    gy = 0.0
    for i in range(wx.shape[0]):
        dx, dy = px - wx[i], py - wy[i]
        d2 = max(dx * dx + dy * dy + h2, _MIN_DISTANCE_M ** 2)
        r = 0.5 * math.log(d2) - log_s[i]
        total += r * r
        jx, jy = dx / d2, dy / d2
        a += jx * jx
        b += jx * jy
        c += jy * jy
        gx += jx * r
        gy += jy * r
    out[0], out[1], out[2], out[3], out[4] = a, b, c, gx, gy
    return total


@_jit
def _lm_steps(px: np.ndarray, py: np.ndarray, cost: np.ndarray, mu: np.ndarray,
              sums: np.ndarray, wx: np.ndarray, wy: np.ndarray, log_s: np.ndarray,
              h2: float, iterations: int) -> None:
    """Levenberg-Marquardt from each start ``(px[j], py[j])`` in place, as ``_refine`` on
    the starts of one sensor: iteration stops once every start's step is below tol.

    ``sums[j]`` holds the normal-equation sums at start ``j`` (from :func:`_cost_sums`)
    and is kept up to date: a rejected step leaves the point, hence its sums, unchanged,
    and an accepted one takes the sums computed with the trial's cost. (The kernel
    before this computed them in a pass of its own each iteration; same values.)"""
    k = px.shape[0]
    tx = np.empty(k)
    ty = np.empty(k)
    trial_sums = np.empty(5)
    for _ in range(iterations):
        largest = 0.0
        for j in range(k):
            a, b, c, gx, gy = sums[j, 0], sums[j, 1], sums[j, 2], sums[j, 3], sums[j, 4]
            damp = mu[j] * (0.5 * (a + c) + 1e-6)
            a += damp
            c += damp
            det = a * c - b * b
            sx = -(c * gx - b * gy) / det
            sy = -(a * gy - b * gx) / det
            tx[j] = sx
            ty[j] = sy
            step = max(abs(sx), abs(sy))
            if not step <= largest:  # NaN propagates, as numpy's max does
                largest = step
        if largest < _STEP_TOL_M:
            break
        for j in range(k):
            qx, qy = px[j] + tx[j], py[j] + ty[j]
            trial = _cost_sums(qx, qy, wx, wy, log_s, h2, trial_sums)
            if trial < cost[j]:
                px[j], py[j], cost[j] = qx, qy, trial
                sums[j, :] = trial_sums
                mu[j] *= 0.3
            else:
                mu[j] *= 10.0


@_jit
def _linear_kernel(wx: np.ndarray, wy: np.ndarray, s: np.ndarray, h: float) -> tuple:
    ata = np.zeros((3, 3))
    atb = np.zeros(3)
    row = np.empty(3)
    for i in range(wx.shape[0]):
        weight = 1.0 / max(s[i], _MIN_DISTANCE_M) ** 2
        row[0], row[1], row[2] = -2.0 * wx[i], -2.0 * wy[i], 1.0
        rhs = s[i] * s[i] - h * h - (wx[i] * wx[i] + wy[i] * wy[i])
        for u in range(3):
            atb[u] += row[u] * weight * rhs
            for v in range(3):
                ata[u, v] += row[u] * weight * row[v]
    ridge = 1e-9 * (ata[0, 0] + ata[1, 1] + ata[2, 2]) + 1e-12
    for u in range(3):
        ata[u, u] += ridge
    x = np.linalg.solve(ata, atb)
    return x[0], x[1]


@_jit
def _mirror_kernel(px: float, py: float, wx: np.ndarray, wy: np.ndarray) -> tuple:
    m = wx.shape[0]
    mx = 0.0
    my = 0.0
    for i in range(m):
        mx += wx[i]
        my += wy[i]
    mx /= m
    my /= m
    cov = np.zeros((2, 2))
    for i in range(m):
        cx, cy = wx[i] - mx, wy[i] - my
        cov[0, 0] += cx * cx
        cov[0, 1] += cx * cy
        cov[1, 1] += cy * cy
    cov[1, 0] = cov[0, 1]
    _, vecs = np.linalg.eigh(cov)
    nx, ny = vecs[0, 0], vecs[1, 0]
    off = (px - mx) * nx + (py - my) * ny
    return px - 2.0 * off * nx, py - 2.0 * off * ny


@_jit
def _trilaterate_kernel(offsets: np.ndarray, wx_all: np.ndarray, wy_all: np.ndarray,
                        s_all: np.ndarray, h: float, iterations: int) -> np.ndarray:
    n = offsets.shape[0] - 1
    out = np.full((n, 2), np.nan)
    h2 = h * h
    k = 2 + _WAYPOINT_STARTS
    px = np.empty(k)
    py = np.empty(k)
    cost = np.empty(k)
    mu = np.empty(k)
    sums = np.empty((k, 5))
    for sensor in range(n):
        lo, hi = offsets[sensor], offsets[sensor + 1]
        m = hi - lo
        if m == 0:
            continue
        wx, wy = wx_all[lo:hi], wy_all[lo:hi]
        s = np.maximum(s_all[lo:hi], _MIN_DISTANCE_M)
        log_s = np.log(s)
        lx, ly = _linear_kernel(wx, wy, s, h)
        px[0], py[0] = lx, ly
        px[1], py[1] = _mirror_kernel(lx, ly, wx, wy)
        by_range = np.argsort(s, kind="mergesort")  # stable, as the reference's
        for j in range(_WAYPOINT_STARTS):
            pick = by_range[j] if j < m else by_range[0]
            px[2 + j], py[2 + j] = wx[pick], wy[pick]
        for j in range(k):
            cost[j] = _cost_sums(px[j], py[j], wx, wy, log_s, h2, sums[j])
            mu[j] = 1e-3
        _lm_steps(px, py, cost, mu, sums, wx, wy, log_s, h2, _SCOUT_ITERATIONS)
        best = np.argmin(cost)
        bx, by, bc = px[best:best + 1].copy(), py[best:best + 1].copy(), cost[best:best + 1].copy()
        _lm_steps(bx, by, bc, np.full(1, 1e-3), sums[best:best + 1].copy(), wx, wy, log_s,
                  h2, iterations)
        out[sensor, 0], out[sensor, 1] = bx[0], by[0]
    return out


@_jit
def can_localize_one(wx_all: np.ndarray, wy_all: np.ndarray, lo: int, hi: int,
                     min_beacons: int, tol_m: float) -> bool:
    """:func:`can_localize` of one sensor whose waypoints are rows ``lo:hi`` of
    ``wx_all, wy_all`` (the body of :func:`can_localize_ragged`'s kernel, also called
    by the simulator's per-beacon kernel, :mod:`sedmag.world.truth_kernels`)."""
    m = hi - lo
    if m < min_beacons:
        return False
    tol2 = tol_m * tol_m
    distinct = 0
    for i in range(lo, hi):
        duplicate = False
        for j in range(lo, i):
            dx, dy = wx_all[i] - wx_all[j], wy_all[i] - wy_all[j]
            if dx * dx + dy * dy < tol2:
                duplicate = True
                break
        if not duplicate:
            distinct += 1
    if distinct < min_beacons:
        return False
    mx = 0.0
    my = 0.0
    for i in range(lo, hi):
        mx += wx_all[i]
        my += wy_all[i]
    mx /= m
    my /= m
    sxx = 0.0
    syy = 0.0
    sxy = 0.0
    for i in range(lo, hi):
        cx, cy = wx_all[i] - mx, wy_all[i] - my
        sxx += cx * cx
        syy += cy * cy
        sxy += cx * cy
    sxx /= m
    syy /= m
    sxy /= m
    half_trace = 0.5 * (sxx + syy)
    root = math.sqrt(max(0.25 * (sxx - syy) ** 2 + sxy * sxy, 0.0))
    return math.sqrt(max(half_trace - root, 0.0)) >= tol_m


@_jit
def _can_localize_kernel(offsets: np.ndarray, wx_all: np.ndarray, wy_all: np.ndarray,
                         min_beacons: int, tol_m: float) -> np.ndarray:
    n = offsets.shape[0] - 1
    out = np.zeros(n, dtype=np.bool_)
    for sensor in range(n):
        out[sensor] = can_localize_one(wx_all, wy_all, offsets[sensor], offsets[sensor + 1],
                                       min_beacons, tol_m)
    return out


def can_localize_ragged(offsets: np.ndarray, waypoints: np.ndarray, min_beacons: int,
                        tol_m: float) -> np.ndarray:
    """:func:`can_localize` on ragged lists (see :func:`trilaterate_ragged`); shape (S,).

    Parameters
    ----------
    offsets : (S + 1,) int64 row offsets of the sensors' lists.
    waypoints : (R, 2) beacon positions, m.
    min_beacons : k, distinct waypoints required (>= 3).
    tol_m : distinctness and collinearity tolerance, m.
    """
    offsets = np.ascontiguousarray(offsets, dtype=np.int64)
    if offsets.shape[0] <= 1:
        return np.zeros(0, dtype=bool)
    w = np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)
    return _can_localize_kernel(offsets, np.ascontiguousarray(w[:, 0]),
                                np.ascontiguousarray(w[:, 1]), int(min_beacons),
                                float(tol_m))
