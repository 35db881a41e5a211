"""The world's truth: true sensor positions (a grid over them for "who can hear",
:mod:`sedmag.physics.grid`), who hears which beacon, what each sensor measured, and the
sensors' own localization. Only this layer holds true positions; planners see it through
:mod:`sedmag.protocol` observations alone.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from scipy.sparse import coo_matrix, csr_matrix, triu

from sedmag.core.config import Scenario
from sedmag.core.errors import ProtocolViolation
from sedmag.core.pathloss import FREE_SPACE_1M_DB
from sedmag.field.deployment import Deployment, unit_disk_graph
from sedmag.physics.bounds import crlb_scale
from sedmag.physics.consistency import (
    AMBIGUITY_SIGMAS,
    LINK_SIGMAS,
    MAX_SIGMA_FRACTION,
    beacon_variances,
    chi2_threshold,
    fix_statistics,
    link_excess,
    mirror_fit,
)
from sedmag.physics.grid import BallGrid
from sedmag.physics.localization import can_localize_ragged, ragged_offsets, trilaterate_ragged
from sedmag.physics.radio import (
    candidate_range,
    ground_to_slant,
    hears,
    measure_a2g,
    measure_distance,
    slant_to_ground,
)
from sedmag.protocol import (
    BeaconHeard,
    BeaconLists,
    Estimates,
    NeighbourTables,
)
from sedmag.world import truth_kernels as tk
from sedmag.world.faults import FaultState

__all__ = ["RANGE_CLASSES", "World"]

#: Range classes of beacons, for the split of receptions in the metrics (World.beacon).
RANGE_CLASSES = ("base", "probe", "ramp")


class World:
    """True sensor field plus the sensors' radio and localization state.

    Parameters
    ----------
    deployment : true positions (never handed to a planner).
    scenario : radio, drone and localization parameters.
    rng : the radio's generator, the world's own: Hello measurements are drawn here at
        construction, then one shadowing draw per (beacon, candidate hearer) in mission
        order (standard normals drawn ahead in blocks, :meth:`_normals`, under the
        default channel: the same numbers, in the same order, the generator left further
        on).
    faults : dead sensors and beacon loss (:mod:`sedmag.world.faults`); None: none.
    compiled : each beacon in one compiled call (:mod:`sedmag.world.truth_kernels`)
        where it can (the default channel, no faults); False: always the numpy path, the
        reference the tests compare it with (the same results, bit for bit).
    """

    def __init__(self, deployment: Deployment, scenario: Scenario,
                 rng: np.random.Generator, faults: FaultState | None = None, *,
                 compiled: bool = True) -> None:
        self._truth = deployment.positions
        self._grid = BallGrid(self._truth, scenario.radio.sensor_range_m)
        lo, hi = self._truth.min(axis=0), self._truth.max(axis=0)
        self._centre, self._half_diagonal = (lo + hi) / 2.0, float(np.hypot(*(hi - lo))) / 2.0
        self._scenario = scenario
        self._rng = rng
        self._h = scenario.drone.altitude_m
        self._gnss_sigma_m = scenario.drone.gnss_sigma_m
        n = deployment.size
        self.faults = faults
        self.true_links = unit_disk_graph(self._truth, scenario.radio.sensor_range_m)
        self._tables = NeighbourTables(deployment.ids.copy(), self._measure_links())
        # receptions, flat: the k-th holds waypoint _rx_w[k] (m), measured slant _rx_s[k]
        # (m) and the next reception of the same sensor, _rx_next[k] (-1: none); each
        # sensor's first and last are _rx_head / _rx_tail, its count _rx_per_sensor
        self._rx_w = np.empty((1024, 2))
        self._rx_s = np.empty(1024)
        self._rx_next = np.empty(1024, dtype=np.int64)
        self._rx_head = np.full(n, -1, dtype=np.int64)
        self._rx_tail = np.full(n, -1, dtype=np.int64)
        self._rx_per_sensor = np.zeros(n, dtype=np.int64)
        self._rx_count = 0
        self._reach_of: dict[float, float] = {}  # beacon range (m) -> ground reach (m)
        self.localized = np.zeros(n, dtype=bool)
        self.localized_count = 0  # kept with `localized`, for progress reports
        self._estimates = np.full((n, 2), np.nan)
        self._stale = np.zeros(n, dtype=bool)
        self._base_range_m = float(ground_to_slant(scenario.radio.sensor_range_m, self._h))
        self.received_by_range = dict.fromkeys(RANGE_CLASSES, 0)
        # one compiled call per beacon (truth_kernels) under the default channel without
        # faults; the air-to-ground channel and faults take the numpy path
        self._compiled = compiled and scenario.radio.channel != "a2g" and faults is None
        self._grid_arrays = self._grid.arrays()
        self._z = np.empty(0)  # standard normals drawn ahead; _counters[1] of them used
        self._counters = np.zeros(3, dtype=np.int64)  # [receptions, normals used, -]
        self._kernel_radio: dict[float, np.ndarray] = {}  # beacon range -> parameters
        loc = scenario.localization
        self._kernel_flags = np.array([scenario.radio.two_slope,
                                       scenario.radio.reception == "disk",
                                       loc.min_beacons], dtype=np.int64)
        # whether a fix must pass the sensor's consistency test to count
        # (LocalizationConfig.fix_test; "none": every fix of enough beacons counts)
        self._check_fixes = scenario.localization.fix_test == "consistency"
        self.fixes_rejected = 0  # fixes that failed it
        self._fix_var = np.zeros(n)  # predicted error variance of each accepted fix, m^2

    def _measure_links(self) -> csr_matrix:
        """Hello phase: each link's length from the mean of its two RSS estimates."""
        upper = triu(self.true_links, k=1).tocoo()
        radio = self._scenario.radio
        both = measure_distance(np.stack([upper.data, upper.data]), radio, self._rng)
        est = both.mean(axis=0)
        n = self.true_links.shape[0]
        if self.faults is not None and self.faults.dead.any():  # the dead send no Hello
            live = ~(self.faults.dead[upper.row] | self.faults.dead[upper.col])
            upper = coo_matrix((upper.data[live], (upper.row[live], upper.col[live])),
                               shape=upper.shape)
            est = est[live]
        m = coo_matrix((np.concatenate([est, est]),
                        (np.concatenate([upper.row, upper.col]),
                         np.concatenate([upper.col, upper.row]))), shape=(n, n))
        return m.tocsr()

    @property
    def size(self) -> int:
        """Number of sensors."""
        return int(self._truth.shape[0])

    def hello(self) -> NeighbourTables:
        """The neighbour tables (measured once, at construction)."""
        return self._tables

    def beacon(self, position: tuple[float, float], range_m: float, *,
               probe: bool = False) -> BeaconHeard:
        """Broadcast from ground point ``position`` (m) with slant range ``range_m`` (m).

        ``position`` is where the drone believes it is; with a GNSS error
        (``DroneConfig.gnss_sigma_m``) the beacon leaves from that point plus a fresh
        N(0, sigma^2) draw per axis (the radio's generator), while the position it
        carries, that the sensors solve with and the planner sees, stays ``position``.

        Its receptions are counted in :attr:`received_by_range` under its range class:
        ``probe`` for a WSA probe, else ``base`` up to the slant range covering the sensor
        range, else ``ramp`` (any wider beacon: a repeat after silence, a power ramp, a
        full-power search)."""
        sent_from = position  # the true position; the beacon carries the reported one
        if self._gnss_sigma_m > 0:
            if self._compiled:
                z = self._normals(2)
                dx, dy = 0.0 + self._gnss_sigma_m * z[0], 0.0 + self._gnss_sigma_m * z[1]
                self._counters[1] += 2
            else:
                dx, dy = self._rng.normal(0.0, self._gnss_sigma_m, 2)
            sent_from = (position[0] + float(dx), position[1] + float(dy))
        # every sensor lies within `farthest` of the beacon: a wider query finds no more
        farthest = math.dist(sent_from, self._centre) + self._half_diagonal + 1.0
        ground = self._reach_of.get(range_m)
        if ground is None:  # a pure function of the range: computed once per range
            ground = float(slant_to_ground(candidate_range(range_m, self._scenario.radio),
                                           self._h))
            self._reach_of[range_m] = ground
        reach = min(ground, farthest)
        if self._compiled:
            hearers, distances, ready = self._beacon_compiled(sent_from, reach, position,
                                                              range_m)
        else:
            hearers, distances, ready = self._beacon_numpy(sent_from, reach, position,
                                                           range_m)
        kind = "probe" if probe else (
            "base" if range_m <= self._base_range_m * (1 + 1e-9) else "ramp")
        self.received_by_range[kind] += int(hearers.shape[0])
        newly = self._localize_ready(ready) if ready.size else ready
        if newly.size:
            self._stale[newly] = True  # (the hearers localized before are marked too)
        return BeaconHeard((float(position[0]), float(position[1])), hearers, distances,
                           newly)

    def _normals(self, k: int) -> np.ndarray:
        """The next ``k`` (at least) standard normals of the radio's generator, from
        ``self._z[self._counters[1]:]``, drawn ahead in blocks (the unused tail kept)."""
        used = int(self._counters[1])
        if used + k > self._z.shape[0]:
            block = max(k, 4096, self._z.shape[0] // 2)
            self._z = np.concatenate([self._z[used:], self._rng.standard_normal(block)])
            self._counters[1] = used = 0
        return self._z[used:]

    def _beacon_params(self, range_m: float) -> np.ndarray:
        params = self._kernel_radio.get(range_m)
        if params is None:
            radio = self._scenario.radio
            params = np.zeros(10)
            params[[tk.R_H, tk.R_RANGE, tk.R_PL_REF, tk.R_REF, tk.R_SIGMA, tk.R_TX,
                    tk.R_TOL, tk.R_TEN]] = (
                self._h, range_m, radio.pl_ref_db, radio.ref_distance_m, radio.sigma_db,
                radio.tx_power_dbm, self._scenario.localization.collinearity_tol_m, 10.0)
            params[tk.R_TEN_N] = 10.0 * radio.exponent  # as path_loss_db computes it
            params[tk.R_LOSS_AT_REF] = FREE_SPACE_1M_DB + 20.0 * np.log10(
                radio.ref_distance_m)  # as inverse_path_loss does
            self._kernel_radio[range_m] = params
        return params

    def _beacon_compiled(self, sent_from: tuple[float, float], reach: float,
                         position: tuple[float, float],
                         range_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(hearers, their ground distances (m), the ready ones) of a beacon, in one
        compiled call (:func:`~sedmag.world.truth_kernels.beacon_kernel`); the numpy
        form is :meth:`_beacon_numpy`."""
        params = self._beacon_params(range_m)
        while True:
            status, hearers, distances, ready = tk.beacon_kernel(
                self._grid_arrays, float(sent_from[0]), float(sent_from[1]), float(reach),
                float(position[0]), float(position[1]), params, self._kernel_flags,
                self._z, self._counters, self._rx_w, self._rx_s, self._rx_next,
                self._rx_head, self._rx_tail, self._rx_per_sensor, self.localized,
                self._stale)
            if status == tk.BEACON_OK:
                self._rx_count = int(self._counters[0])
                return hearers, distances, ready
            candidates = int(self._counters[2])  # then nothing changed: make room, again
            if status == tk.BEACON_MORE_DRAWS:
                self._normals(candidates)
            else:
                self._grow(self._rx_count + candidates)

    def _grow(self, end: int) -> None:
        """Room for receptions up to ``end`` in the flat reception arrays."""
        if end > self._rx_s.shape[0]:
            cap = max(self._rx_s.shape[0] * 3 // 2, end)
            self._rx_w = np.resize(self._rx_w, (cap, 2))
            self._rx_s = np.resize(self._rx_s, cap)
            self._rx_next = np.resize(self._rx_next, cap)

    def _beacon_numpy(self, sent_from: tuple[float, float], reach: float,
                      position: tuple[float, float],
                      range_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`_beacon_compiled` in numpy, with the air-to-ground channel and faults."""
        radio = self._scenario.radio
        near = self._grid.query(sent_from, reach)  # = cKDTree.query_ball_point, sorted
        ground_sq = ((self._truth[near] - sent_from) ** 2).sum(axis=1)
        true_slant = np.sqrt(ground_sq + self._h * self._h)
        if radio.channel == "a2g":
            elevation = np.degrees(np.arctan2(self._h, np.sqrt(ground_sq)))
            measured = measure_a2g(true_slant, elevation, radio, self._rng)
        else:
            measured = measure_distance(true_slant, radio, self._rng)
        heard = hears(measured, true_slant, range_m, radio)
        hearers, measured = near[heard], measured[heard]
        if self.faults is not None:
            keep = self.faults.filter_hearers(hearers)
            hearers, measured = hearers[keep], measured[keep]
        self._record(hearers, position, measured)
        ready = self._ready(hearers)
        self._stale[hearers[self.localized[hearers]]] = True
        return hearers, slant_to_ground(measured, self._h), ready

    def _record(self, hearers: np.ndarray, position: tuple[float, float],
                measured: np.ndarray) -> None:
        k = hearers.shape[0]
        start, end = self._rx_count, self._rx_count + k
        self._grow(end)
        self._rx_w[start:end] = position
        self._rx_s[start:end] = measured
        self._rx_next[start:end] = -1
        rx = np.arange(start, end)
        last = self._rx_tail[hearers]  # hearers are distinct: one reception each
        more = last >= 0
        self._rx_next[last[more]] = rx[more]
        self._rx_head[hearers[~more]] = rx[~more]
        self._rx_tail[hearers] = rx
        self._rx_per_sensor[hearers] += 1
        self._rx_count = end
        self._counters[0] = end

    def _gather(self, sensors: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ragged (offsets, waypoints, slant) of the beacons each of ``sensors`` holds,
        in the order received: sensor ``sensors[i]``'s rows are ``offsets[i]:offsets[i +
        1]`` (no padding)."""
        sensors = np.ascontiguousarray(sensors, dtype=np.int64)
        offsets = ragged_offsets(self._rx_per_sensor[sensors])
        rx = _walk_receptions(sensors, offsets, self._rx_head, self._rx_next)
        return offsets, self._rx_w[rx], self._rx_s[rx]

    def received(self) -> np.ndarray:
        """(N,) number of beacons each sensor has received."""
        return self._rx_per_sensor.copy()

    def _ready(self, hearers: np.ndarray) -> np.ndarray:
        """The ready test of the numpy path: those of ``hearers`` not localized that hold
        enough distinct, non-collinear waypoints (the compiled path's is in its kernel)."""
        loc = self._scenario.localization
        counts = self._rx_per_sensor[hearers]
        ready = hearers[~self.localized[hearers] & (counts >= loc.min_beacons)]
        if ready.size == 0:
            return ready
        offsets, w, _ = self._gather(ready)
        return ready[can_localize_ragged(offsets, w, loc.min_beacons, loc.collinearity_tol_m)]

    def _localize_ready(self, ready: np.ndarray) -> np.ndarray:
        """Localize ``ready``, the hearers of a beacon that passed the ready test (of
        either path), and return those localized: the one place where a further
        acceptance test of a ready sensor belongs: the sensor's consistency test
        (:meth:`_accept_consistent`) unless ``LocalizationConfig.fix_test`` is "none"."""
        if ready.size and self._check_fixes:
            ready = self._accept_consistent(ready)
        self.localized[ready] = True
        self.localized_count += int(ready.size)
        return ready

    def _accept_consistent(self, candidates: np.ndarray) -> np.ndarray:
        """Those of ``candidates`` whose fix passes the sensor's own consistency test
        (:mod:`sedmag.physics.consistency`): residuals of its beacons, no second basin
        that fits as well, its predicted error, and its distance to the neighbours that
        hold a fix. Their fixes are kept (the solve the lazy :meth:`estimates` would
        make now: the same bits); the others are counted in :attr:`fixes_rejected` and
        stay unlocalized."""
        offsets, w, s = self._gather(candidates)
        fixes = trilaterate_ragged(offsets, w, s, self._h,
                                   iterations=self._scenario.localization.solver_iterations)
        radio = self._scenario.radio
        var = beacon_variances(s, radio, self._gnss_sigma_m)
        stat, major = fix_statistics(offsets, w, s, var, fixes, self._h)
        # each neighbour that holds a fix must be within the range (up to its errors)
        rows = self._tables.links[candidates]
        nb = rows.indices
        known = self.localized[nb]
        owner = np.repeat(np.arange(candidates.size), np.diff(rows.indptr))[known]
        # the neighbours' current estimates, solved now if stale: what they hold, so no
        # result depends on when a planner last asked for estimates
        far = link_excess(fixes[owner], self.estimates(nb[known]), major[owner],
                          self._fix_var[nb[known]], radio.sensor_range_m) > LINK_SIGMAS
        linked_ok = np.bincount(owner[far], minlength=candidates.size) == 0
        limit = chi2_threshold(np.diff(offsets) - 2)
        ok = (stat <= limit) & linked_ok & (
            major <= (MAX_SIGMA_FRACTION * radio.sensor_range_m) ** 2)
        if ok.any():  # the costlier test last, on the fixes that passed the others
            sub = np.flatnonzero(ok)
            sub_offsets, sub_w, sub_s = self._gather(candidates[sub])
            _, alt_stat = mirror_fit(sub_offsets, sub_w, sub_s,
                                     beacon_variances(sub_s, radio, self._gnss_sigma_m),
                                     fixes[sub], self._h,
                                     AMBIGUITY_SIGMAS * np.sqrt(major[sub]))
            ok[sub] = ~((alt_stat <= limit[sub])
                        & (alt_stat - stat[sub] <= chi2_threshold(np.ones(1))[0]))
        self.fixes_rejected += int((~ok).sum())
        good = candidates[ok]
        self._estimates[good] = fixes[ok]
        self._fix_var[good] = major[ok]
        return good

    def estimates(self, sensors: np.ndarray) -> np.ndarray:
        """Current own estimates (m) of ``sensors`` (NaN where not localized), each solved
        from every beacon the sensor holds. Solved lazily: only when asked."""
        sensors = np.asarray(sensors, dtype=np.int64)
        todo = sensors[self._stale[sensors]]
        if todo.size:
            if todo.size > 1 and not bool(np.all(todo[1:] > todo[:-1])):
                todo = np.unique(todo)  # planners mostly ask sorted and distinct
            offsets, w, s = self._gather(todo)
            self._estimates[todo] = trilaterate_ragged(
                offsets, w, s, self._h, iterations=self._scenario.localization.solver_iterations)
            self._stale[todo] = False
        return self._estimates[sensors]

    def crlb(self, positions: np.ndarray) -> np.ndarray:
        """(N,) Cramer-Rao bound (m) of each sensor at ``positions``, from its beacons:
        :func:`~sedmag.physics.bounds.position_crlb_ragged`, with its per-sensor sums taken by a
        compiled walk along the reception chains (the same operations in the same
        order, so the same bits) instead of arrays over every reception (hundreds of MB
        at 100,000 sensors)."""
        radio = self._scenario.radio
        if radio.sigma_db == 0:
            return np.zeros(self.size)
        pos = np.ascontiguousarray(positions, dtype=np.float64)
        fxx, fxy, fyy = _fisher_sums(pos, self._rx_head, self._rx_next, self._rx_w, 1.0,
                                     self._h * self._h)
        det = fxx * fyy - fxy * fxy
        ok = det > 1e-12 * np.maximum(fxx * fyy, 1e-300)
        return np.where(ok, np.sqrt((fxx + fyy) / np.where(ok, det, 1.0)) * crlb_scale(radio),
                        np.nan)

    def beacon_lists(self, indices: tuple[int, ...]) -> BeaconLists:
        """Answer a :class:`~sedmag.protocol.RequestBeacons`: each sensor's beacons as
        (x, y, measured ground distance) rows, m."""
        idx = self._known(indices)
        offsets, w, s = self._gather(idx)
        rows = np.column_stack([w, slant_to_ground(s, self._h)])
        return BeaconLists(idx, tuple(rows[offsets[i]:offsets[i + 1]].copy()
                                      for i in range(idx.shape[0])))

    def _known(self, indices: tuple[int, ...]) -> np.ndarray:
        idx = np.asarray(indices, dtype=np.int64)
        if idx.size and (idx.min() < 0 or idx.max() >= self.size):
            raise ProtocolViolation(f"request names unknown sensor indices {indices}")
        return idx

    def report(self, indices: tuple[int, ...]) -> Estimates:
        """Answer a :class:`~sedmag.protocol.RequestEstimates`."""
        idx = self._known(indices)
        return Estimates(idx, self.localized[idx].copy(), self.estimates(idx).copy())


@numba.njit(cache=True, nogil=True)
def _walk_receptions(sensors: np.ndarray, offsets: np.ndarray, head: np.ndarray,
                     nxt: np.ndarray) -> np.ndarray:
    """Reception indices of each of ``sensors``, in the order received, concatenated
    (sensor ``i``'s at ``offsets[i]:offsets[i + 1]``): the walk along each sensor's
    chain ``head[s], nxt[head[s]], ...`` of :class:`World`'s flat reception arrays."""
    out = np.empty(offsets[-1], dtype=np.int64)
    for i in range(sensors.shape[0]):
        rx = head[sensors[i]]
        for k in range(offsets[i], offsets[i + 1]):
            out[k] = rx
            rx = nxt[rx]
    return out


@numba.njit(cache=True, nogil=True)
def _fisher_sums(positions: np.ndarray, head: np.ndarray, nxt: np.ndarray, w: np.ndarray,
                 b: float, h2: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per sensor, the Fisher sums ``(fxx, fxy, fyy)`` of
    :func:`~sedmag.physics.bounds.position_crlb_ragged` over its reception chain, in the order
    received (that function's ``bincount`` also adds each sensor's terms in that order,
    from 0)."""
    n = positions.shape[0]
    fxx = np.zeros(n)
    fxy = np.zeros(n)
    fyy = np.zeros(n)
    for i in range(n):
        rx = head[i]
        while rx >= 0:
            ux = positions[i, 0] - w[rx, 0]
            uy = positions[i, 1] - w[rx, 1]
            d2 = (ux * ux + uy * uy) + h2
            m = max(d2, 1e-12)
            wt = b / (m * m)
            fxx[i] += wt * (ux * ux)
            fxy[i] += wt * ux * uy
            fyy[i] += wt * (uy * uy)
            rx = nxt[rx]
    return fxx, fxy, fyy
