"""One drone's cover mission: map, opening flight, multicover, tour, repair, WSA fallback
(see :mod:`sedmag.planners.cover`)."""

from __future__ import annotations

import math
import time
from collections.abc import Generator
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from sedmag.physics.bounds import position_crlb_ragged
from sedmag.physics.localization import can_localize_ragged, trilaterate_ragged
from sedmag.planners.base import first_contact
from sedmag.planners.cover.mapping import (
    apply_similarity,
    link_residuals,
    relative_map,
    similarity_fit,
    stress_refine,
)
from sedmag.planners.cover.placement import (
    CoverState,
    candidate_grid,
    greedy_multicover,
    leg_points,
    order_points,
    predicted_crlb,
)
from sedmag.planners.visits import SensorVisits
from sedmag.protocol import (
    Action,
    BeaconHeard,
    BeaconLists,
    Observation,
    PlanGenerator,
    RequestBeacons,
)

if TYPE_CHECKING:
    from sedmag.planners.cover import CoverPlanner

__all__ = ["CoverDrone"]

Step = Generator[Action, Observation, Any]


class CoverDrone(SensorVisits):
    """One drone's running cover mission."""

    options: CoverPlanner

    def run(self) -> PlanGenerator:
        yield from self.hello()
        n = self.tables.size
        self.est = np.full((n, 2), np.nan)
        self.localized = np.zeros(n, dtype=bool)
        self.flown: dict[str, float] = {}
        self.sent: list[tuple[float, float]] = []  # where this drone beaconed, m
        self.counts: dict[str, int] = {"beacons_planned": 0, "cover_points": 0,
                                       "crlb_points": 0, "repair_points": 0,
                                       "repair_sensors": 0, "opening_beacons": 0}
        heard = yield from first_contact(self.drone)
        root = yield from self.claim(heard, np.ones(n, dtype=bool))
        if root is None or heard is None:
            return {"found_sensor": False, **self.split_facts()}
        t0 = time.perf_counter()
        mine = self.mine
        sub = self.tables.links[mine][:, mine]
        rel = relative_map(sub)
        map_s = time.perf_counter() - t0
        yield from self._opening()
        info: dict[str, Any] = {}
        anchored = self._anchor(sub, rel)
        plan_s = 0.0
        if anchored is not None:
            positions, margins = anchored
            t1 = time.perf_counter()
            route = self._plan(positions, margins)
            plan_s = time.perf_counter() - t1
            info["cover_route_points"] = int(route.shape[0])
            positions = yield from self._fly_checking(sub, route, positions)
            for r in range(self.options.repair_rounds):
                more = yield from self._repair(sub, positions)
                if more is None:
                    break
                positions = more
                info["repair_rounds_flown"] = r + 1
        else:
            info["anchored"] = False
        yield from self._refresh(mine)
        self.belief[self.localized] = self.est[self.localized]
        before = int(np.count_nonzero(~self.localized[mine]))
        swept = yield from SensorVisits.final_sweep(self)
        info.update({
            "map_time_s": map_s,
            "planning_time_s": map_s + plan_s,
            "unlocalized_before_wsa": before,
            "wsa_sweep_visits": swept,
            **self.counts,
            **self.flown,
            **self.split_facts(),
        })
        return info

    # --- what the drone learns ----------------------------------------------------

    def _refresh(self, sensors: np.ndarray) -> Step:
        report = yield from self.drone.estimates(sensors)
        self.localized[report.indices] = report.localized
        self.est[report.indices] = report.positions
        return report

    def _beacon_lists(self, sensors: np.ndarray) -> Generator[Action, Observation, BeaconLists]:
        lists = yield RequestBeacons(tuple(int(i) for i in sensors))
        assert isinstance(lists, BeaconLists)
        return lists

    # --- 1. opening flight and anchoring ------------------------------------------

    def _opening(self) -> Step:
        """Beacon at the corners of growing triangles about the start (non-collinear
        points) until at least ``min_anchors`` sensors of this drone have localized."""
        centre = np.asarray(self.drone.position, dtype=float)
        reach = self.drone.range_covering(self.drone.ground_sensor_range_m)
        heard_any: set[int] = set()
        for ring in range(self.options.opening_rings):
            radius = (ring + 1) * self.options.opening_radius_m
            for j in range(3):
                a = ring * math.pi / 3.0 + j * 2.0 * math.pi / 3.0
                yield from self.drone.move(centre + radius * np.array([math.cos(a),
                                                                       math.sin(a)]))
                heard: BeaconHeard = yield from self.drone.beacon(reach)
                self.sent.append(self.drone.position)
                self.counts["opening_beacons"] += 1
                heard_any.update(heard.sensors.tolist())
            ask = np.intersect1d(np.asarray(sorted(heard_any), dtype=np.int64), self.mine)
            if ask.size:
                yield from self._refresh(ask)
            if np.count_nonzero(self.localized[self.mine]) >= self.options.min_anchors:
                return None
        return None

    def _anchor(self, sub: Any, rel: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """World positions of this drone's sensors (``mine`` order) and their margins, m,
        from the relative map anchored on the localized sensors; None if fewer than
        three non-collinear anchors."""
        mine = self.mine
        ok = self.localized[mine]
        if np.count_nonzero(ok) < 3:
            return None
        src, dst = rel[ok], self.est[mine][ok]
        centred = dst - dst.mean(axis=0)
        if np.linalg.svd(centred, compute_uv=False)[-1] < 0.5:
            return None  # collinear anchors
        fit = similarity_fit(src, dst)
        x = apply_similarity(fit, rel)
        x[ok] = dst
        x = stress_refine(sub, x, pinned=ok, iterations=self.options.map_iterations)
        return x, self._margins(sub, x, ok)

    def _margins(self, sub: Any, x: np.ndarray, pinned: np.ndarray) -> np.ndarray:
        """Uncertainty of each map position, m: the link residual of its fit plus
        ``map_drift`` times its graph distance to the nearest pinned sensor."""
        far = dijkstra(sub, directed=False, indices=np.flatnonzero(pinned), min_only=True)
        far = np.where(np.isfinite(far), far, 0.0)
        return np.asarray(link_residuals(sub, x) + self.options.map_drift * far)

    # --- 2-3. placement and tour --------------------------------------------------

    def _plan(self, positions: np.ndarray, margins: np.ndarray,
              needy: np.ndarray | None = None, radius: float | None = None,
              state: CoverState | None = None, extra: np.ndarray | None = None) -> np.ndarray:
        """The route (points in flight order, m) serving ``needy`` (default: all), through
        ``extra`` points too."""
        o = self.options
        r = radius if radius is not None else self.cover_radius
        cands = candidate_grid(positions[np.isfinite(positions[:, 0])], o.grid_factor * r, r)
        chosen = greedy_multicover(positions, margins, cands, r, k=o.k, spread=o.spread,
                                   state=state, needy=needy)
        points = cands[chosen]
        if extra is not None and extra.shape[0]:
            points = np.concatenate([points, extra])
        key = "cover_points" if needy is None else "repair_points"
        self.counts[key] += int(points.shape[0])
        seed = int(self.rng.integers(1, 2**31 - 1))
        route = order_points(self.drone.position, points, seed, r)
        if o.crlb_target_m is None or route.shape[0] == 0:
            return route
        stops = leg_points(self.drone.position, route, o.leg_spacing_m)
        bound = predicted_crlb(positions, stops, self.beacon_reach,
                               self.drone.altitude_m, self.drone.brief.radio)
        want = np.ones(positions.shape[0], dtype=bool) if needy is None else needy
        weak = want & np.isfinite(positions[:, 0]) & ~(bound <= o.crlb_target_m)
        if not weak.any():
            return route
        extra = positions[weak] + o.crlb_offset_m * self._weak_dirs(positions[weak], stops)
        self.counts["crlb_points"] += int(extra.shape[0])
        return order_points(self.drone.position, np.concatenate([points, extra]), seed, r)

    def _weak_dirs(self, at: np.ndarray, stops: np.ndarray) -> np.ndarray:
        """Unit vectors of the worst-fixed direction of each position's information
        from ``stops`` (eigenvector of the smaller eigenvalue)."""
        out = np.zeros_like(at)
        for i, p in enumerate(at):
            u = stops - p
            d2 = (u * u).sum(axis=1) + self.drone.altitude_m ** 2
            near = d2 <= self.beacon_reach ** 2
            w = 1.0 / d2[near] ** 2
            f = (u[near].T * w) @ u[near] if near.any() else np.zeros((2, 2))
            vals, vecs = np.linalg.eigh(f + 1e-12 * np.eye(2))
            out[i] = vecs[:, 0]
        return out

    def _fly(self, route: np.ndarray, key: str = "cover_flight_m") -> Step:
        """Fly the route, beaconing every ``leg_spacing_m`` along it and at its points;
        its length adds to the count ``key``."""
        stops = leg_points(self.drone.position, route, self.options.leg_spacing_m)
        if stops.shape[0]:
            legs = np.diff(np.concatenate([np.asarray(self.drone.position)[None, :], stops]),
                           axis=0)
            self.flown[key] = self.flown.get(key, 0.0) + float(np.linalg.norm(legs, axis=1).sum())
        rng_m = self.drone.range_covering(self.beacon_reach)
        for p in stops:
            yield from self.drone.move(p)
            yield from self.drone.beacon(rng_m)
            self.sent.append(self.drone.position)
        self.counts["beacons_planned"] += int(stops.shape[0])
        return None

    # --- 4. repair ----------------------------------------------------------------

    def _fly_checking(self, sub: Any, route: np.ndarray, positions: np.ndarray) -> Generator[
            Action, Observation, np.ndarray]:
        """Fly the route in about ten chunks (at least ``check_every`` points each); after
        each, repair (:meth:`_repair`) the sensors the rest of the route will not reach
        (no stop left within the beacon reach of their mapped position), while the drone
        is still near them. Returns the updated map."""
        o = self.options
        if o.check_every == 0 or o.repair_rounds == 0:
            yield from self._fly(route)
            return positions
        chunk = max(o.check_every, math.ceil(route.shape[0] / 10))
        checked = ~np.isfinite(positions[:, 0])
        for start in range(0, route.shape[0], chunk):
            yield from self._fly(route[start:start + chunk])
            rest = route[start + chunk:]
            if rest.shape[0] == 0:
                break
            stops = leg_points(self.drone.position, rest, o.leg_spacing_m)
            near, _ = cKDTree(stops).query(np.nan_to_num(positions, nan=1e12),
                                           distance_upper_bound=self.beacon_reach)
            done = ~np.isfinite(near) & ~checked
            if not done.any():
                continue
            checked |= done
            more = yield from self._repair(sub, positions, done, "inline_repair_flight_m")
            if more is not None:
                positions = more
        return positions

    def _repair(self, sub: Any, positions: np.ndarray, scope: np.ndarray | None = None,
                key: str = "repair_flight_m") -> Generator[
            Action, Observation, np.ndarray | None]:
        """One repair round over ``scope`` (``mine`` order; default all): find the
        sensors unlocalized, poorly fixed (bound from the beacons they hold, at their
        estimate, above ``repair_factor * crlb_target_m``) or contradicting their
        neighbour table; update the map on the others' estimates; fly extra beacons for
        them (a multicover of radius ``repair_radius_m`` for the lost ones, a ring for
        the contradicted ones, a point on the worst-fixed axis for the poorly fixed
        ones). None when there is none."""
        o = self.options
        mine = self.mine
        scope = np.ones(mine.size, dtype=bool) if scope is None else scope
        yield from self._refresh(mine)
        ok = self.localized[mine].copy()
        bound = np.zeros(mine.size)
        held = mine[ok & scope]
        lists = None
        if held.size:
            lists = yield from self._beacon_lists(held)
            counts = np.asarray([b.shape[0] for b in lists.beacons], dtype=np.int64)
            offsets = np.concatenate([[0], np.cumsum(counts)])
            wp = np.concatenate([b[:, :2] for b in lists.beacons]) if counts.sum() \
                else np.zeros((0, 2))
            bound[ok & scope] = position_crlb_ragged(self.est[held], offsets, wp,
                                                     self.drone.altitude_m,
                                                     self.drone.brief.radio)
        good = ok & (bound <= o.crlb_target_m * o.repair_factor) if o.crlb_target_m \
            is not None else ok.copy()
        agree = yield from self._consistent(ok & scope)
        if lists is not None:
            agree[ok & scope] &= self._heard_consistent(held, lists)
        good &= agree
        bad = ~good & scope
        good = ~bad & ok
        if not bad.any():
            return None
        self.counts["repair_sensors"] += int(bad.sum())
        x = positions.copy()
        x[good] = self.est[mine][good]
        weak = ok & bad & agree  # a bound above target: its own estimate is right enough
        x[weak] = self.est[mine][weak]
        fixed, own = yield from self._own_fixes(~ok & scope)
        x[fixed] = own[fixed]
        x = stress_refine(sub, x, pinned=good | weak | fixed, iterations=o.map_iterations)
        lost = bad & ~weak  # unlocalized, or an estimate its neighbours contradict
        margins = self._margins(sub, x, good)
        extra = [self._rings(ok & ~agree, good)]
        for k in np.flatnonzero(weak).tolist():  # one point on the worst-fixed axis
            assert lists is not None
            wp = lists.beacons[int(np.searchsorted(held, mine[k]))][:, :2]
            extra.append(x[k] + o.crlb_offset_m * self._weak_dirs(x[k][None, :], wp))
        self.counts["crlb_repair_points"] = self.counts.get("crlb_repair_points", 0) \
            + int(weak.sum())
        route = self._plan(x, np.minimum(margins, o.repair_radius_m / 2.0), needy=lost,
                           radius=o.repair_radius_m, extra=np.concatenate(extra))
        if route.shape[0] == 0:
            return None
        yield from self._fly(route, key)
        return x

    def _own_fixes(self, lost: np.ndarray) -> Generator[
            Action, Observation, tuple[np.ndarray, np.ndarray]]:
        """Which of the unlocalized sensors ``lost`` (``mine`` order) hold enough beacons
        for a fix, and the fixes (``mine`` order, NaN elsewhere), solved here from their
        beacon lists.
        A sensor whose own consistency test rejected its fix (ambiguous, imprecise) is
        still far better placed by it than by the map (seen: map errors of 10-28 m where
        the map's anchors are far), so the repair's beacons go where they reach it."""
        out = np.zeros(self.mine.size, dtype=bool)
        own = np.full((self.mine.size, 2), np.nan)
        idx = self.mine[lost]
        if idx.size == 0:
            return out, own
        lists = yield from self._beacon_lists(idx)
        counts = np.asarray([b.shape[0] for b in lists.beacons], dtype=np.int64)
        if counts.sum() == 0:
            return out, own
        offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        rows = np.concatenate([b for b in lists.beacons])
        loc = self.drone.brief.localization
        can = can_localize_ragged(offsets, rows[:, :2], loc.min_beacons,
                                  loc.collinearity_tol_m)
        if not can.any():
            return out, own
        slant = np.hypot(rows[:, 2], self.drone.altitude_m)
        fix = trilaterate_ragged(offsets, rows[:, :2], slant, self.drone.altitude_m,
                                 iterations=loc.solver_iterations)
        can &= np.isfinite(fix[:, 0])
        k = np.flatnonzero(lost)[can]
        own[k] = fix[can]
        out[k] = True
        return out, own

    def _rings(self, wrong: np.ndarray, good: np.ndarray) -> np.ndarray:
        """Points for sensors whose estimate contradicts their neighbour table (``wrong``,
        in ``mine`` order): the sensor lies on the circle of its shortest link about that
        neighbour's estimate, so six points on that circle (the neighbour's estimate
        believed when it is good, else its map position is not trusted and none)."""
        out = []
        good_all = np.zeros(self.tables.size, dtype=bool)
        good_all[self.mine[good]] = True
        good_all |= self.localized & ~np.isin(np.arange(self.tables.size), self.mine)
        for k in np.flatnonzero(wrong).tolist():
            i = int(self.mine[k])
            j, lengths = self.tables.neighbours(i), self.tables.link_lengths(i)
            use = good_all[j]
            if not use.any():
                continue
            b = int(np.argmin(np.where(use, lengths, np.inf)))
            centre, rad = self.est[j[b]], float(lengths[b])
            a = np.arange(6) * math.pi / 3.0
            out.append(centre + rad * np.stack([np.cos(a), np.sin(a)], axis=1))
        return np.concatenate(out) if out else np.zeros((0, 2))

    def _heard_consistent(self, held: np.ndarray, lists: BeaconLists) -> np.ndarray:
        """Whether each sensor of ``held`` heard at least half of this drone's beacons
        sent within ``0.6`` times the beacon reach of its estimate (at that distance a
        beacon is heard unless shadowing exceeds about 4 sigma, so an estimate that
        misses most of them is wrong; beacon loss alone leaves it most of them)."""
        out = np.ones(held.size, dtype=bool)
        if not self.sent:
            return out
        near = 0.6 * self.beacon_reach
        tree = cKDTree(np.asarray(self.sent))
        total = np.asarray([len(x) for x in tree.query_ball_point(self.est[held], near)])
        for k, b in enumerate(lists.beacons):
            if total[k] >= 4:
                d = np.linalg.norm(b[:, :2] - self.est[held[k]], axis=1)
                out[k] = 2 * int(np.count_nonzero(d <= near)) >= total[k]
        return out

    def _consistent(self, ok: np.ndarray) -> Generator[Action, Observation, np.ndarray]:
        """Whether the estimate of each of this drone's localized sensors (``ok``, in
        ``mine`` order) agrees with its neighbour table: for every localized neighbour
        (of any cell) ``j`` but fewer than a third, ``| |e_i - e_j| - l_ij | - 0.5 l_ij <=
        consistency_m`` (0.5 l is about 4 sigma of an RSS link length at sigma sqrt(3)
        dB; the third keeps one wrong estimate from flagging its neighbours)."""
        links = self.tables.links
        mine = self.mine
        nbrs = np.unique(links[mine].indices)
        others = np.setdiff1d(nbrs, mine)
        if others.size:
            yield from self._refresh(others)
        out = np.ones(mine.size, dtype=bool)
        for k in np.flatnonzero(ok).tolist():
            i = int(mine[k])
            j = self.tables.neighbours(i)
            known = self.localized[j]
            if not known.any():
                continue
            link = self.tables.link_lengths(i)[known]
            gap = np.abs(np.linalg.norm(self.est[j[known]] - self.est[i], axis=1) - link)
            wrong = gap - 0.5 * link > self.options.consistency_m
            out[k] = 3 * int(wrong.sum()) < wrong.size  # a wrong neighbour flags only itself
        return out

    # --- derived options ----------------------------------------------------------

    @property
    def cover_radius(self) -> float:
        r = self.options.cover_radius_m
        return r if r is not None else self.drone.ground_sensor_range_m

    @property
    def beacon_reach(self) -> float:
        r = self.options.beacon_reach_m
        return r if r is not None else self.drone.ground_sensor_range_m
