"""Smart WSA (paper Sec. III-B-1, Figs. 2 and 4): how the drone reaches one target, by
indirect localization, a two-beacon fix or WSA with aimed launch and probe beacons, and
searches again when a fix proves wrong.
"""

from __future__ import annotations

import math
from collections.abc import Generator

import numpy as np

from sedmag.planners.base import first_contact
from sedmag.planners.ssedmag.log import circle_candidates, log_fixes
from sedmag.planners.ssedmag.state import Step
from sedmag.planners.ssedmag.trust import SsedmagTrust
from sedmag.protocol import (
    Action,
    BeaconHeard,
    Observation,
)


class SsedmagSearch(SsedmagTrust):
    """The drone's state and beliefs with the Smart WSA search of a target."""


    def _first_contact(self) -> Generator[Action, Observation, BeaconHeard | None]:
        """Beacon at the start with growing power until a sensor answers (then the
        spiral of :func:`~sedmag.planners.base.first_contact`)."""
        if (yield from self._ask(None, self.drone.ground_sensor_range_m)) is not None:
            return self.drone.last_beacon
        return (yield from first_contact(self.drone))


    def reach(self, target: int) -> Generator[Action, Observation, bool]:
        """Reach ``target`` with the Smart WSA (see the module docstring)."""
        done = yield from self._shortcut(target)
        if done is not None:
            return done
        parent = self._best_parent(target)
        if parent is None:
            return False
        parent_pos, link = parent
        launch, d0 = self._reusable_launch(target, parent_pos)
        if d0 is None and self.options.aim_launch:
            point = self._aimed_launch(target, parent_pos, link)
            if point is not None:
                yield from self.drone.move(point, target)
                heard = yield from self.drone.beacon(self.drone.range_covering(0.0), target)
                d0 = heard.distance_of(target)
                if d0 is not None:
                    self.counts["aimed_launch"] += 1
                    launch = self.drone.position
        if d0 is None:
            yield from self.drone.move(parent_pos, target)
            d0 = yield from self._ask(target, self._launch_ground_m(link))
            if d0 is None:
                return False
            launch = self.drone.position
        return (yield from self._reach_from(target, launch, d0))


    def _best_parent(self, target: int) -> tuple[np.ndarray, float] | None:
        """The visited neighbour minimizing flight to it plus its link to ``target``."""
        nbrs = self.tables.neighbours(target)
        known = self.belief[nbrs]
        ok = self.anchor[nbrs] & ~np.isnan(known[:, 0])
        if not ok.any():
            return None
        here = np.asarray(self.drone.position)
        links = self.tables.link_lengths(target)[ok]
        best = int(np.argmin(np.linalg.norm(known[ok] - here, axis=1) + links))
        return known[ok][best], float(links[best])


    def _reach_from(self, target: int, launch: tuple[float, float], d0: float) -> Step:
        """WSA from ``launch`` where ``target`` reported ``d0`` (m), with SWSA shortcuts."""
        done = yield from self._shortcut(target)
        if done is not None:
            return done
        self.counts["wsa"] += 1
        radius = max(d0, self.options.min_baseline_m)
        theta = float(self.rng.uniform(0.0, 2.0 * math.pi))
        cover = d0 + radius
        aim = self._aim_probe(target, launch, d0, radius) if self.options.aim_probe else None
        if aim is not None:
            theta, cover = aim
        for _ in range(2):  # a silent probe is retried on the far side
            probe = (launch[0] + radius * math.cos(theta),
                     launch[1] + radius * math.sin(theta))
            yield from self.drone.move(probe, target)
            d = yield from self._ask(target, cover, probe=True)
            if d is not None:
                break
            theta += math.pi
            cover = d0 + radius
        else:
            return False
        done = yield from self._shortcut(target, count=False)
        if done is None:
            # the trust range left out the launch or the probe: WSA's own two candidates
            # (eq. 1) from exactly those two beacons
            yield from self._two_beacon(target, (*launch, d0), (*self.drone.position, d))
        return True


    def _aimed_launch(self, target: int, parent: np.ndarray,
                      link: float) -> np.ndarray | None:
        """Where to send the launch beacon towards ``target``, a neighbour ``link`` m from
        ``parent`` (m), when the test of Fig. 2 rules out part of the ring about the
        parent where the target can be (:meth:`_plausible_ring`): the point a quarter,
        half or three quarters of the link towards the plausible part that is nearest to
        all of it, so that a base-range beacon reaches the target and ``d0`` (hence the
        probe) is short. None (launch at the parent) when nothing or everything is ruled
        out, or the parent is nearest."""
        ring = self._plausible_ring(target, parent, link)
        if ring is None:
            return None
        _, pts, ok = ring
        if not ok.any() or ok.all():
            return None
        good = pts[ok]
        towards = good.mean(axis=0) - parent
        norm = float(np.linalg.norm(towards))
        if norm < 1e-9:
            return None
        u = towards / norm
        best, best_reach = None, float(np.max(np.linalg.norm(good - parent, axis=1)))
        for frac in (0.25, 0.5, 0.75):
            q = parent + frac * link * u
            reach = float(np.max(np.linalg.norm(good - q, axis=1)))
            if reach < best_reach:
                best, best_reach = q, reach
        return best


    def _aim_probe(self, target: int, launch: tuple[float, float], d0: float,
                   radius: float) -> tuple[float, float] | None:
        """The probe's bearing (rad) and ground range (m) when the test of Fig. 2 rules out
        part of the circle where ``target`` can be (radius ``d0`` about ``launch``, m,
        widened by the repeat factor for the noise of ``d0``): the probe goes to the middle
        of the widest plausible arc and covers every plausible point, at most the paper's
        ``2 d0``. None (WSA's random bearing at ``2 d0``) when nothing or everything is
        ruled out."""
        ring = self._plausible_ring(target, launch, d0)
        if ring is None:
            return None
        angles, pts, ok = ring
        by_angle = ok.any(axis=0)
        if not by_angle.any() or by_angle.all():
            return None
        # the widest run of plausible bearings, on the circle
        start = int(np.flatnonzero(~by_angle)[0])
        rolled = np.roll(by_angle, -start)
        best, best_len, run, run_len = 0, 0, 0, 0
        for i, v in enumerate(rolled.tolist()):
            if v:
                if run_len == 0:
                    run = i
                run_len += 1
                if run_len > best_len:
                    best, best_len = run, run_len
            else:
                run_len = 0
        step = 2.0 * math.pi / angles.size
        mid = (start + best + (best_len - 1) / 2.0) * step
        probe = np.asarray(launch) + radius * np.array([math.cos(mid), math.sin(mid)])
        reach = float(np.max(np.linalg.norm(pts[ok] - probe, axis=1)))
        return mid, min(reach, d0 + radius)


    def _shortcut(self, target: int, *, count: bool = True) -> Generator[
            Action, Observation, bool | None]:
        """Cases 1 and 2 of the module docstring; None when neither applies."""
        yield from self._sync(np.array([target]))
        yield from self._refresh(target)
        if self._trusted(target):
            if count:
                self.counts["indirect"] += 1
            yield from self._adopt(target)
            return True
        pair = self._two_waypoints(target)
        if pair is None:
            return None
        if count:
            self.counts["two_beacon"] += 1
        yield from self._two_beacon(target, *pair)
        return True


    def _adopt(self, target: int) -> Step:
        yield from self._refresh(target)
        if self.options.fly_to_localized and not np.isnan(self.belief[target, 0]):
            yield from self.drone.move(self.belief[target], target)
            self.searched[target] = True
            if self.options.beacon_at_localized:
                yield from self._ask(target, self.drone.ground_sensor_range_m)
                self._mark_stale([target])
                yield from self._refresh(target)
        self._anchor(target)
        return None


    def _two_beacon(self, target: int, one: tuple[float, float, float],
                    two: tuple[float, float, float]) -> Step:
        yield from self._refresh(target)
        a, b = circle_candidates(one[:2], one[2], two[:2], two[2])
        gap = float(np.linalg.norm(a - b))
        if gap <= self.options.merge_m:
            d = yield from self._visit_candidate(target, (a + b) / 2.0, gap)
            if self._fix_failed(target, d, one, two):
                return (yield from self._search_here(target, d))
            yield from self._settle(target, (a + b) / 2.0)
            return None
        ok_a, ok_b = self._plausible(target, a), self._plausible(target, b)
        if ok_b and not ok_a or (ok_a == ok_b and self.rng.random() < 0.5):
            a, b = b, a
        d_first = yield from self._visit_candidate(target, a, gap, last=False)
        chosen = a
        if d_first is None or d_first > gap / 2.0:  # the wrong candidate (paper Fig. 4)
            self.counts["second_candidate"] += 1
            yield from self._refresh(target)
            if self.localized[target] and not np.isnan(self.belief[target, 0]):
                chosen = self.belief[target].copy()  # its own estimate beats candidate b
            else:
                chosen = b
            d_second = yield from self._visit_candidate(target, chosen, gap)
            if self._fix_failed(target, d_second, one, two):
                return (yield from self._search_here(target, d_second))
        yield from self._settle(target, chosen)
        return None


    def _fix_failed(self, target: int, d: float | None, one: tuple[float, float, float],
                    two: tuple[float, float, float]) -> bool:
        """Whether the two-beacon fix from waypoints ``one`` and ``two`` proved wrong: the
        target is still unlocalized and heard the drone's last beacon at the fix from
        farther than the sensor range (or not at all). The pair is then never used for
        this target again, and the fix is not believed: the target is searched afresh
        from where it answered (a fix from circles that miss each other lies on the
        waypoints' line, and beaconing there again and again only adds collinear
        beacons)."""
        if self.localized[target] or (d is not None and d <= self.drone.ground_sensor_range_m):
            return False
        self.failed_pairs.setdefault(target, set()).add((*one[:2], *two[:2]))
        return True


    def _search_here(self, target: int, d: float | None) -> Step:
        """After a failed fix: search ``target`` with WSA from here, where it reported
        ``d`` (m), so that it is still reached (and can be the next targets' parent);
        nothing if it did not answer at all (the final sweep searches it)."""
        if d is not None:
            yield from self._reach_from(target, self.drone.position, d)
        return None


    def _visit_candidate(self, target: int, point: np.ndarray, gap: float, *,
                         last: bool = True) -> Generator[Action, Observation, float | None]:
        """Fly to candidate ``point`` (m) and beacon; the target's measured distance (m) or
        None. Under the paper's policy one beacon at base range, repeated at higher power
        only for the ``last`` candidate: silence at the first one already says it is the
        wrong one."""
        yield from self.drone.move(point, target)
        if self.options.beacon_ranges == "ramp":
            return (yield from self._ask(target, 1.2 * gap))
        if last:
            return (yield from self._ask(target, 0.0))
        heard = yield from self.drone.beacon(self.drone.range_covering(0.0), target)
        return heard.distance_of(target)


    def _ask(self, target: int | None, ground_m: float, *, probe: bool = False) -> Generator[
            Action, Observation, float | None]:
        """Beacon covering ``ground_m`` (m; at least the sensor range), doubling the range
        while ``target`` (None: anyone) does not hear
        (:meth:`~sedmag.planners.base.DroneControl.ask`). Returns the target's (or the
        nearest hearer's) measured distance, m, or None."""
        _, d = yield from self.drone.ask(target, self.drone.range_covering(ground_m),
                                         probe=probe, factor=self._repeat_factor())
        return d


    def _settle(self, target: int, at: np.ndarray) -> Step:
        """Take the target's own estimate if it localized, else the point ``at`` (m)."""
        yield from self._refresh(target)
        if not self.localized[target] or np.isnan(self.belief[target, 0]):
            self.belief[target] = at
        self._anchor(target)
        self.searched[target] = True
        return None


    def _search_again(self, target: int) -> Step:
        """Reach an untrusted target: fly to its own estimate and beacon there when that
        estimate agrees with its neighbourhood, else search it from a neighbour. A
        target still unlocalized although it holds beacons from 3 or more waypoints
        heard them from (nearly) one line: the drone first beacons at the two mirror
        fixes of its logged distances (:func:`log_fixes`)."""
        if not self.localized[target] and target not in self.fixes_tried:
            self.fixes_tried.add(target)  # once: a later round searches as usual
            for point in log_fixes(self.log[target], self.options.min_baseline_m):
                yield from self.drone.move(point, target)
                yield from self._ask(target, 0.0)
                if self.localized[target]:
                    yield from self._settle(target, point)
                    return None
        if self.localized[target] and self._consistent(target):
            yield from self.drone.move(self.belief[target], target)
            yield from self._ask(target, self.drone.ground_sensor_range_m)
            self._mark_stale([target])
            yield from self._refresh(target)
            if self._trusted(target):
                return None
        parent = self._best_parent(target)
        if parent is None and self.log[target]:
            # no known neighbour: start from the waypoint where it heard the drone nearest
            x, y, d = min(self.log[target], key=lambda e: e[2])
            parent = (np.array([x, y]), d)
        if parent is None:
            return None
        parent_pos, link = parent
        yield from self.drone.move(parent_pos, target)
        d0 = yield from self._ask(target, self._launch_ground_m(link))
        if d0 is not None:
            self.log[target] = [e for e in self.log[target]
                                if e[:2] == self.drone.position]  # fresh start
            yield from self._reach_from(target, self.drone.position, d0)
        return None
