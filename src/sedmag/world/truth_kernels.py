"""Compiled (numba) form of one beacon of :class:`sedmag.world.truth.World`: who can hear
it (the ball query of :mod:`sedmag.physics.grid`), each candidate's shadowed RSS distance
(:func:`sedmag.physics.radio.measure_distance`), who hears it
(:func:`sedmag.physics.radio.hears`), the recording of each reception in the world's
reception chains and the ready test of every hearer
(:func:`sedmag.physics.localization.can_localize_one`), in one call (issue 22, item 3).

The numpy form in :meth:`World._beacon_numpy` stays the reference (and the path of the
air-to-ground channel and of faults); the kernel does the same operations in the same
order on the same float64 values, so its results are bit-identical: the path-loss law's
``log10`` and ``10 ** x`` are the C library's in both (numpy's own SIMD loops of these
two functions exist only for AVX-512 machines; ``tests/test_truth_kernels.py`` compares
the two forms bit for bit on whatever machine runs it). The shadowing draws come in from
the world's generator, drawn ahead in blocks of standard normals
(:meth:`World._normals`): the ``k``-th draw of a mission is the same number as before,
``0.0 + sigma * z`` being exactly what ``Generator.normal(0.0, sigma)`` computes.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from sedmag.physics.grid import ball_indices
from sedmag.physics.localization import can_localize_one

__all__ = ["BEACON_OK", "BEACON_MORE_DRAWS", "BEACON_MORE_ROOM", "beacon_kernel"]

#: Status of :func:`beacon_kernel`: done; it needs more normals in ``z`` (nothing changed);
#: it needs more room in the reception arrays (nothing changed).
BEACON_OK, BEACON_MORE_DRAWS, BEACON_MORE_ROOM = 0, 1, 2

#: Indices of ``radio`` (float64 parameters of :func:`beacon_kernel`).
R_H, R_RANGE, R_PL_REF, R_TEN_N, R_REF, R_SIGMA, R_TX, R_LOSS_AT_REF, R_TOL, R_TEN = range(10)
#: Indices of ``flags`` (int64 parameters).
F_TWO_SLOPE, F_DISK, F_MIN_BEACONS = range(3)

_FREE_SPACE_1M_DB = 40.2  # as sedmag.core.pathloss.FREE_SPACE_1M_DB (tests check it)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def beacon_kernel(grid: tuple, sx: float, sy: float, reach: float, px: float, py: float,
                  radio: np.ndarray, flags: np.ndarray, z: np.ndarray, counters: np.ndarray,
                  rx_w: np.ndarray, rx_s: np.ndarray, rx_next: np.ndarray,
                  rx_head: np.ndarray, rx_tail: np.ndarray, rx_per_sensor: np.ndarray,
                  localized: np.ndarray, stale: np.ndarray) -> tuple:
    """One beacon sent from ``(sx, sy)`` (m, where the drone truly is) carrying ``(px,
    py)`` (m), its candidates those within ``reach`` (m, ground) of ``(sx, sy)``.

    ``grid`` is :meth:`BallGrid.arrays`; ``counters`` holds ``[receptions recorded,
    normals of z used, candidates of this beacon]`` and is advanced. Returns ``(status,
    hearers, ground distances (m), ready)``: the hearers ascending, each one's measured
    ground distance, and the hearers not yet localized that now hold enough distinct,
    non-collinear waypoints. Previously localized hearers are marked ``stale``; the
    caller marks the ready ones localized (and stale). With a status other than
    :data:`BEACON_OK` nothing changed and the three arrays are empty.
    """
    xs, ys = grid[0], grid[1]
    near = ball_indices(grid, sx, sy, reach)
    k = near.shape[0]
    h, range_m, sigma = radio[R_H], radio[R_RANGE], radio[R_SIGMA]
    rx_count, used = counters[0], counters[1]
    nothing = np.empty(0, dtype=np.int64)
    counters[2] = k
    if sigma > 0 and used + k > z.shape[0]:
        return BEACON_MORE_DRAWS, nothing, np.empty(0), nothing
    if rx_count + k > rx_s.shape[0]:
        return BEACON_MORE_ROOM, nothing, np.empty(0), nothing
    pl_ref, ten_n, ref, tx = radio[R_PL_REF], radio[R_TEN_N], radio[R_REF], radio[R_TX]
    loss_at_ref, ten = radio[R_LOSS_AT_REF], radio[R_TEN]
    two_slope, disk = flags[F_TWO_SLOPE] != 0, flags[F_DISK] != 0
    h2 = h * h
    hearers = np.empty(k, dtype=np.int64)
    ground = np.empty(k)
    m = 0
    for j in range(k):
        i = near[j]
        dx = xs[i] - sx
        dy = ys[i] - sy
        true_slant = math.sqrt((dx * dx + dy * dy) + h2)
        # path_loss_db, then measure_rss_dbm, then distance_from_rss (inverse_path_loss)
        d = max(true_slant, 1e-9)
        loss = pl_ref + ten_n * math.log10(d / ref)
        if two_slope and d <= ref:
            loss = _FREE_SPACE_1M_DB + 20.0 * math.log10(d)
        rss = tx - loss
        if sigma > 0:
            rss = rss + (0.0 + sigma * z[used + j])
        back = tx - rss
        if two_slope and back <= loss_at_ref:
            measured = ten ** ((back - _FREE_SPACE_1M_DB) / 20.0)
        else:
            measured = ref * ten ** ((back - pl_ref) / ten_n)
        if (true_slant if disk else measured) <= range_m:
            hearers[m] = i
            ground[m] = math.sqrt(max(measured * measured - h2, 0.0))
            # record: the reception rx_count + m, appended to sensor i's chain
            rx = rx_count + m
            rx_w[rx, 0] = px
            rx_w[rx, 1] = py
            rx_s[rx] = measured
            rx_next[rx] = -1
            last = rx_tail[i]
            if last >= 0:
                rx_next[last] = rx
            else:
                rx_head[i] = rx
            rx_tail[i] = rx
            rx_per_sensor[i] += 1
            m += 1
    counters[0] = rx_count + m
    if sigma > 0:
        counters[1] = used + k
    # the ready test of each hearer over its whole chain, in the order received
    min_beacons, tol = flags[F_MIN_BEACONS], radio[R_TOL]
    ready = np.empty(m, dtype=np.int64)
    r = 0
    longest = 0
    for j in range(m):
        longest = max(longest, rx_per_sensor[hearers[j]])
    wx = np.empty(longest)
    wy = np.empty(longest)
    for j in range(m):
        i = hearers[j]
        if localized[i]:
            stale[i] = True
            continue
        count = rx_per_sensor[i]
        if count < min_beacons:
            continue
        rx = rx_head[i]
        for q in range(count):
            wx[q] = rx_w[rx, 0]
            wy[q] = rx_w[rx, 1]
            rx = rx_next[rx]
        if can_localize_one(wx, wy, 0, count, min_beacons, tol):
            ready[r] = i
            r += 1
    return BEACON_OK, hearers[:m].copy(), ground[:m].copy(), ready[:r].copy()
