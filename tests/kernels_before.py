"""Compiled kernels as they were before a speed-up, kept as bit-exact references for tests.

``trilaterate_kernel_before`` is ``sedmag.physics.localization._trilaterate_kernel`` at commit
1be6f85 (before the normal-equation sums were carried between iterations, issue 13
round 2): the new kernel must return the same bits on every input.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from sedmag.physics.localization import (
    _MIN_DISTANCE_M,
    _SCOUT_ITERATIONS,
    _STEP_TOL_M,
    _WAYPOINT_STARTS,
)

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _cost(px: float, py: float, wx: np.ndarray, wy: np.ndarray, log_s: np.ndarray,
          h2: float) -> float:
    total = 0.0
    for i in range(wx.shape[0]):
        dx, dy = px - wx[i], py - wy[i]
        d2 = max(dx * dx + dy * dy + h2, _MIN_DISTANCE_M ** 2)
        r = 0.5 * math.log(d2) - log_s[i]
        total += r * r
    return total


@_jit
def _lm_steps(px: np.ndarray, py: np.ndarray, cost: np.ndarray, mu: np.ndarray,
              wx: np.ndarray, wy: np.ndarray, log_s: np.ndarray, h2: float,
              iterations: int) -> None:
    """Levenberg-Marquardt from each start ``(px[j], py[j])`` in place, as ``_refine`` on
    the starts of one sensor: iteration stops once every start's step is below tol."""
    k = px.shape[0]
    m = wx.shape[0]
    tx = np.empty(k)
    ty = np.empty(k)
    for _ in range(iterations):
        largest = 0.0
        for j in range(k):
            a = 0.0
            b = 0.0
            c = 0.0
            gx = 0.0
            gy = 0.0
            for i in range(m):
                dx, dy = px[j] - wx[i], py[j] - wy[i]
                d2 = max(dx * dx + dy * dy + h2, _MIN_DISTANCE_M ** 2)
                r = 0.5 * math.log(d2) - log_s[i]
                jx, jy = dx / d2, dy / d2
                a += jx * jx
                b += jx * jy
                c += jy * jy
                gx += jx * r
                gy += jy * r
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
            trial = _cost(qx, qy, wx, wy, log_s, h2)
            if trial < cost[j]:
                px[j], py[j], cost[j] = qx, qy, trial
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
def trilaterate_kernel_before(offsets: np.ndarray, wx_all: np.ndarray, wy_all: np.ndarray,
                        s_all: np.ndarray, h: float, iterations: int) -> np.ndarray:
    n = offsets.shape[0] - 1
    out = np.full((n, 2), np.nan)
    h2 = h * h
    k = 2 + _WAYPOINT_STARTS
    px = np.empty(k)
    py = np.empty(k)
    cost = np.empty(k)
    mu = np.empty(k)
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
            cost[j] = _cost(px[j], py[j], wx, wy, log_s, h2)
            mu[j] = 1e-3
        _lm_steps(px, py, cost, mu, wx, wy, log_s, h2, _SCOUT_ITERATIONS)
        best = np.argmin(cost)
        bx, by, bc = px[best:best + 1].copy(), py[best:best + 1].copy(), cost[best:best + 1].copy()
        _lm_steps(bx, by, bc, np.full(1, 1e-3), wx, wy, log_s, h2, iterations)
        out[sensor, 0], out[sensor, 1] = bx[0], by[0]
    return out
