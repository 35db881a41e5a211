"""What the drone believes: when an estimate is trusted (close, non-collinear beacons,
consistent with anchored neighbours), which points the neighbour tables rule out (the
test of the paper's Fig. 2), and the geometry of a sensor's beacons.
"""

from __future__ import annotations

import math

import numpy as np

from sedmag.physics.localization import can_localize_ragged
from sedmag.planners.ssedmag.state import SsedmagState


class SsedmagTrust(SsedmagState):
    """The drone's state with its trust and plausibility rules."""


    def _near_log(self, target: int) -> list[tuple[float, float, float]]:
        """Logged beacons of ``target`` measured within its trust range (m)."""
        factor = self.options.trust_range_factor
        if self.options.reduced and not self.kept[target]:
            factor = self.options.removed_trust_range_factor
        limit = factor * self.drone.ground_sensor_range_m
        return [e for e in self.log[target] if e[2] <= limit]


    def _trusted(self, target: int) -> bool:
        """Whether ``target``'s own estimate is good enough to skip searching it: it is
        localized, holds >= k beacons from distinct non-collinear waypoints measured
        within the trust range, and its estimate is within ``r + margin_m`` of every
        neighbour whose position the drone knows (the test of Fig. 2)."""
        if not self.localized[target] or np.isnan(self.belief[target, 0]):
            return False
        if not self._geometry_ok(target):
            return False
        if self._consistent(target):
            self._anchor(target)
        return bool(self.anchor[target])


    def _geometry_ok(self, target: int) -> bool:
        """The beacon part of :meth:`_trusted` (>= k distinct, non-collinear waypoints
        within the trust range), cached per sensor while its log is the same list of the
        same length (a log only grows, or is replaced by :meth:`_sync`) under the same
        trust range (issue 13: the final sweep re-asks every sensor each round)."""
        log = self.log[target]
        factor = self.options.trust_range_factor
        if self.options.reduced and not self.kept[target]:
            factor = self.options.removed_trust_range_factor
        key = (id(log), len(log), factor)
        cache = self._geometry_cache
        hit = cache.get(target)
        if hit is not None and hit[0] == key and hit[1] is log:
            return bool(hit[2])
        near = self._near_log(target)
        k = self.drone.brief.localization.min_beacons
        ok = len(near) >= k
        if ok:
            pts = np.asarray([e[:2] for e in near])
            tol = self.drone.brief.localization.collinearity_tol_m
            ok = bool(can_localize_ragged(np.array([0, len(near)]), pts, k,
                                          max(tol, self.options.min_baseline_m))[0])
        cache[target] = (key, log, ok)
        return ok


    def _consistent(self, target: int) -> bool:
        """The estimate of ``target`` lies within ``r + margin_m`` of every neighbour
        whose position the drone knows. An estimate the drone does not hold (NaN: the
        sensor localized, its estimate not fetched yet) is not consistent; with no known
        neighbour it used to pass, and the drone flew to (nan, nan) (issue 20: seed 5004,
        240 sensors, 4 drones, beacon loss 0.8, 20 % dead sensors)."""
        if np.isnan(self.belief[target, 0]):
            return False
        nbrs = self.tables.neighbours(target)
        nbrs = nbrs[self.anchor[nbrs]]
        dist = np.linalg.norm(self.belief[nbrs] - self.belief[target], axis=1)
        return bool(np.all(dist <= self.drone.ground_sensor_range_m + self.options.margin_m))


    def _plausible(self, target: int, point: np.ndarray, margin_m: float | None = None) -> bool:
        """The neighbourhood test of paper Fig. 2 for a candidate ``point`` (m), with slack
        ``margin_m`` (m; default the ``margin_m`` option)."""
        r = self.drone.ground_sensor_range_m
        m = self.options.margin_m if margin_m is None else margin_m
        if self._belief_grid is not None:
            return self._plausible_near(target, point, r, m)
        known = self._known(target)
        if known.size == 0:
            return True
        dist = np.linalg.norm(self.belief[known] - point, axis=1)
        is_nbr = np.isin(known, self.tables.neighbours(target))
        return not (np.any(~is_nbr & (dist < r - m)) or np.any(is_nbr & (dist > r + m)))


    def _plausible_near(self, target: int, point: np.ndarray, r: float, m: float) -> bool:
        """:meth:`_plausible` while :attr:`_belief_grid` holds the beliefs (the final
        sweep's test of every sensor): the same answer, from the known sensors near
        ``point`` only. A non-neighbour can fail the test only within ``r - m`` of it
        (the grid's candidates, with slack), a neighbour only by distance; the distances
        are computed as there, so the comparisons are the same (issue 13: the sweep was
        quadratic in N)."""
        grid, finite = self._belief_grid  # type: ignore[misc]
        nbrs = self.tables.neighbours(target)
        near = nbrs[self.anchor[nbrs] & self.localized[nbrs] & (nbrs != target)]
        if near.size and np.any(np.linalg.norm(self.belief[near] - point, axis=1) > r + m):
            return False
        if r - m <= 0:
            return True
        cand = finite[grid.query((float(point[0]), float(point[1])),
                                 (r - m) * (1 + 1e-9) + 1e-9)]
        cand = cand[self.anchor[cand] & self.localized[cand] & (cand != target)]
        if cand.size == 0:
            return True
        is_nbr = set(nbrs.tolist())
        cand = np.asarray([c for c in cand.tolist() if c not in is_nbr], dtype=np.int64)
        return not (cand.size
                    and np.any(np.linalg.norm(self.belief[cand] - point, axis=1) < r - m))


    def _plausible_ring(self, target: int, centre: tuple[float, float] | np.ndarray,
                        radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Where ``target`` can be when it is ``radius`` m from ``centre`` (m), a measured
        distance (so also ``radius / f`` and ``radius * f``, f the repeat factor): the
        bearings (72, rad), the points (3, 72, 2; m) and which pass the test of Fig. 2
        (3, 72). None when the drone knows no position to test against."""
        r = self.drone.ground_sensor_range_m
        m = self.options.margin_m
        known = self._known(target)
        if known.size == 0:
            return None
        angles = np.linspace(0.0, 2.0 * math.pi, 72, endpoint=False)
        f = self._repeat_factor()
        radii = np.array([radius / f, radius, radius * f])
        at = np.asarray(centre, dtype=float)
        is_nbr = np.isin(known, self.tables.neighbours(target))
        # a non-neighbour farther than the ring plus r - m rules out no point of it: only
        # the target's neighbours and the sensors near the ring are tested (the same
        # verdicts, without an (N, 216) distance table on large fields)
        near = np.linalg.norm(self.belief[known] - at, axis=1) < radii[-1] + r - m
        keep = is_nbr | near
        known, is_nbr = known[keep], is_nbr[keep]
        pts = (at[None, None, :]
               + radii[:, None, None] * np.stack([np.cos(angles), np.sin(angles)], axis=1)[None])
        dist = np.linalg.norm(pts[:, :, None, :] - self.belief[known][None, None], axis=3)
        bad = np.any(~is_nbr & (dist < r - m), axis=2) | np.any(is_nbr & (dist > r + m), axis=2)
        return angles, pts, ~bad


    def _two_waypoints(self, target: int) -> tuple[tuple[float, float, float],
                                                    tuple[float, float, float]] | None:
        """The nearest logged beacon of ``target`` and the nearest one at least
        ``min_baseline_m`` from it, or None."""
        entries = sorted(self._near_log(target), key=lambda e: e[2])
        if len(entries) < 2:
            return None
        first = entries[0]
        failed = self.failed_pairs.get(target, set())
        for e in entries[1:]:
            if math.dist(first[:2], e[:2]) >= self.options.min_baseline_m \
                    and (*first[:2], *e[:2]) not in failed:
                return first, e
        return None


    def _weak_axis(self, u: int, limit_m: float) -> np.ndarray | None:
        """The direction (unit vector) in which sensor ``u``'s logged beacons fix its
        estimate worst, when the predicted error there exceeds ``limit_m`` m per dB of
        shadowing sigma; else None. The prediction is the Cramer-Rao bound of the
        log-range fit the sensor solves (:mod:`sedmag.physics.localization`), from the waypoints
        and altitude the drone knows, evaluated at the sensor's reported estimate."""
        log = self.log[u]
        p = self.belief[u]
        if len(log) < 2 or np.isnan(p[0]):
            return None
        w = np.asarray([e[:2] for e in log])
        h = self.drone.altitude_m
        diff = p[None, :] - w
        d2 = np.sum(diff * diff, axis=1) + h * h
        g = diff / d2[:, None]
        info = g.T @ g
        vals, vecs = np.linalg.eigh(info)
        per_db = math.log(10.0) / (10.0 * self.drone.brief.radio.exponent)
        worst = math.inf if vals[0] <= 1e-12 else per_db * math.sqrt(float(np.sum(1.0 / vals)))
        return vecs[:, 0] if worst > limit_m else None


    def _offset_point(self, u: int, axis: np.ndarray) -> np.ndarray:
        """The point ``dop_offset_m`` from ``u``'s estimate along ``axis``, on the side
        nearer the drone."""
        p = self.belief[u]
        here = np.asarray(self.drone.position)
        a, b = p + self.options.dop_offset_m * axis, p - self.options.dop_offset_m * axis
        return a if np.linalg.norm(a - here) <= np.linalg.norm(b - here) else b


    def _repeat_factor(self) -> float:
        """Range multiplier of a repeat after silence: double under the ramp policy; under
        the paper's, ``repeat_sigmas`` shadowing sigmas more power (at least 5 % more
        range), enough to reach a sensor that the base range just missed."""
        if self.options.beacon_ranges == "ramp":
            return 2.0
        radio = self.drone.brief.radio
        step_db = self.options.repeat_sigmas * radio.sigma_db
        return max(1.05, 10.0 ** (step_db / (10.0 * radio.exponent)))


    def _launch_ground_m(self, link: float) -> float:
        """Ground range (m) of a launch beacon towards a target ``link`` m from here: the
        base range (the sensor range) under the paper's policy, ``1.5 link + 1`` m under
        the ramp policy (never less than the sensor range either way)."""
        return 1.5 * link + 1.0 if self.options.beacon_ranges == "ramp" else 0.0
