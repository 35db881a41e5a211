"""Visiting sensors one by one: the moves that SEDMAG's family and DREAMS share.

:class:`SensorVisits` is one drone's running mission state (what it has learned: the
neighbour tables and a believed position per reached sensor) with the moves built on it:
search a target from a reached neighbour with WSA (:meth:`SensorVisits.search_from`,
:meth:`SensorVisits.reach`) and the final sweep that returns to every sensor still
unlocalized (SPEC section 3, step 6). Planners subclass it and add their own ``run``.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import Any, Protocol

import numpy as np

from sedmag.core.validation import Interval, Limit
from sedmag.planners.base import DroneControl
from sedmag.planners.sectors import (
    Balancer,
    SectorAssignment,
    allocate_roots,
    claim_sensors,
    reachable_from,
    reassign_lost,
)
from sedmag.planners.wsa import WsaOutcome, wsa_search
from sedmag.protocol import (
    Action,
    BeaconHeard,
    Gather,
    Mailbox,
    MissionBrief,
    NeighbourTables,
    Observation,
    Post,
)

__all__ = ["SensorVisits", "VisitOptions"]


#: Fresh WSA searches a final-sweep round makes when the drone believes no position of
#: its sensors, until one localizes its sensor: a search whose few replies (lost
#: beacons) give a fix that fails the sensor's consistency test is retried, its
#: receptions adding to the sensor's, instead of ending the mission with nothing
#: localized (seed 4009 at beacon loss 0.8: sedmag localized 0 of 240 after one try).
REANCHOR_ATTEMPTS = 8

#: Limits of the final-sweep options every planner that ends with
#: :meth:`SensorVisits.final_sweep` declares (``reuse_tol_m``, ``sweep_rounds``,
#: ``sweep_radius_m``): one definition for sedmag, dreams and cover.
FINAL_SWEEP_LIMITS: dict[str, Limit] = {
    "reuse_tol_m": Interval(0, 100, unit="m"),
    "sweep_rounds": Interval(0, 1000),
    "sweep_radius_m": Interval(0, 100, closed="right", unit="m"),
}


class VisitOptions(Protocol):
    """The planner options :class:`SensorVisits` reads.

    reuse_tol_m : reuse the previous beacon as a search's launch beacon when it was sent
        within this distance of the parent's believed position, m.
    sweep_rounds : most rounds of the final sweep.
    sweep_radius_m : radius of the triangle of beacons flown about a sensor that is still
        unlocalized in the final sweep, m.
    """

    @property
    def reuse_tol_m(self) -> float: ...

    @property
    def sweep_rounds(self) -> int: ...

    @property
    def sweep_radius_m(self) -> float: ...


class SensorVisits:
    """One drone's mission state; ``belief`` is (N, 2) believed positions (m) of the
    sensors it has reached, NaN elsewhere; ``mine`` the indices of the sensors it serves
    (all of them for a lone drone, its cell in a multi-drone mission)."""

    def __init__(self, options: VisitOptions, brief: MissionBrief,
                 rng: np.random.Generator) -> None:
        self.options = options
        self.drone = DroneControl(brief)
        self.rng = rng
        self.tables: NeighbourTables
        self.belief: np.ndarray
        self.mine: np.ndarray
        self.split: SectorAssignment | None = None
        self.searches = 0
        self.adopted: set[int] = set()  # lost drones whose sensors this drone took over
        self._taking_over = False

    def hello(self) -> Generator[Action, Observation, NeighbourTables]:
        """Collect the neighbour tables; nothing is believed yet."""
        self.tables = yield from self.drone.hello()
        self.belief = np.full((self.tables.size, 2), np.nan)
        self.mine = np.arange(self.tables.size)
        return self.tables

    def claim(self, heard: BeaconHeard | None, eligible: np.ndarray,
              balance: Balancer | None = None) -> Generator[Action, Observation, int | None]:
        """Decide which sensors this drone serves (:mod:`sedmag.planners.sectors`) and
        return its root: for a lone drone, the nearest (eligible first) replier of its
        first contact, and every sensor; with several drones, the ground-station split.
        None when the drone has no sensor to serve."""
        if self.drone.brief.drone_count == 1:
            if heard is None:
                return None
            root = allocate_roots([(heard.sensors, heard.ground_distances_m)], eligible)[0]
            if root is not None:  # silent sensors have no links: serve what the root reaches
                self.mine = reachable_from(self.tables.links, root)
            return root
        self.split = yield from claim_sensors(self.drone, self.tables.links, heard, eligible,
                                              balance)
        self.mine = self.split.mine(self.drone.brief.drone)
        return self.split.roots[self.drone.brief.drone]

    def split_facts(self) -> dict[str, Any]:
        """What a multi-drone drone reports: its sensor count, and for the coordinator
        the split's facts (cell sizes, balancing moves); nothing for a lone drone."""
        if self.split is None:
            return {}
        facts: dict[str, Any] = {"sensors_assigned": int(self.mine.size)}
        if self.drone.brief.drone == 0:
            facts["split"] = self.split.facts
        return facts

    def _record(self, outcome: WsaOutcome, target: int) -> None:
        if outcome.found:
            self.belief[target] = outcome.position

    def search_from(self, parent: int, target: int,
                    link: float) -> Generator[Action, Observation, bool]:
        """At ``parent``'s believed position, beacon so ``target`` reports ``d0`` (or reuse
        the last beacon, see :meth:`_reusable_launch`), then run WSA to ``target``.
        ``link`` is the estimated parent-target link length (m)."""
        at = self.belief[parent]
        launch, d0 = self._reusable_launch(target, at)
        if d0 is None:
            yield from self.drone.move(at, target)
            heard, d0 = yield from self.drone.ask(target, self.drone.range_covering(2.0 * link))
            if d0 is None:
                return False
            launch = heard.position
        outcome = yield from wsa_search(self.drone, target, launch, d0, self.rng)
        self.searches += 1
        self._record(outcome, target)
        return outcome.found

    def reach(self, target: int) -> Generator[Action, Observation, bool]:
        """Search ``target`` from its reached neighbour ``P`` minimizing (flight to P's
        believed position + estimated link P-target). False if none is reached yet or
        the search failed."""
        nbrs = self.tables.neighbours(target)
        lengths = self.tables.link_lengths(target)
        known = self.belief[nbrs]
        ok = ~np.isnan(known[:, 0])
        if not ok.any():
            return False
        here = np.asarray(self.drone.position)
        best = int(np.argmin(np.linalg.norm(known[ok] - here, axis=1) + lengths[ok]))
        return (yield from self.search_from(int(nbrs[ok][best]), target,
                                            float(lengths[ok][best])))

    def _reusable_launch(self, target: int, at: np.ndarray) -> tuple[
            tuple[float, float], float | None]:
        """The last beacon as launch point, with the target's reply, when the drone is
        still where it sent it and that is within ``reuse_tol_m`` of ``at``."""
        last = self.drone.last_beacon
        if last is None or math.dist(last.position, at) > self.options.reuse_tol_m:
            return self.drone.position, None
        if math.dist(last.position, self.drone.position) > 1e-9:
            return self.drone.position, None
        return last.position, last.distance_of(target)

    def final_sweep(self) -> Generator[Action, Observation, int]:
        """Return to every sensor still unlocalized: search it from a reached neighbour
        if it was never reached, else beacon on a triangle about its believed position;
        a sensor still unlocalized after its triangle had a wrong belief, which is
        dropped so that the next round searches it afresh. Rounds repeat while they make
        progress, at most ``sweep_rounds``. Returns the number of sensor visits made."""
        visits = 0
        everyone = self.mine
        triangled = np.zeros(self.tables.size, dtype=bool)
        previous = None
        for _ in range(self.options.sweep_rounds):
            report = yield from self.drone.estimates(everyone)
            left = everyone[~report.localized]
            state = (left.size, int(np.count_nonzero(np.isnan(self.belief[left, 0]))),
                     int(np.count_nonzero(triangled[left])))
            if left.size == 0 or state == previous:
                break
            previous = state
            yield from self._learn_neighbours(left)
            if np.isnan(self.belief[everyone, 0]).all():
                yield from self._reanchor(left)
            for target in self._nearest_first(left):
                visits += 1
                if triangled[target]:
                    self.belief[target] = np.nan
                    triangled[target] = False
                if np.isnan(self.belief[target, 0]):
                    yield from self.reach(target)
                else:
                    yield from self._triangle(target)
                    triangled[target] = True
        visits += yield from self.take_over()
        return visits

    def take_over(self) -> Generator[Action, Observation, int]:
        """With several drones, after the final sweep: post ``"swept"`` and wait at the
        ground station until every drone has swept or been declared lost
        (:attr:`~sedmag.protocol.Mailbox.lost`: missing heartbeats), so that a drone
        that finished early can still take over; take over this drone's share of the
        lost drones' sensors (:func:`~sedmag.planners.sectors.reassign_lost`), learn the
        estimates of those already localized, and sweep again; repeat while more drones
        are lost (asking with an instant :class:`~sedmag.protocol.Post`). Nothing for a
        lone drone. The wait is the drone's ``wait_s`` (hover); it never lengthens the
        mission's latency, which the last drone to finish sets. Returns the number of
        sensor visits made."""
        if self.split is None or self._taking_over:
            return 0
        me = self.drone.brief.drone
        visits = 0
        self._taking_over = True
        try:
            yield Post("swept", None)
            mail = yield Gather("swept", self.drone.brief.drone_count)
            while True:
                assert isinstance(mail, Mailbox)
                lost = {d for d in mail.lost if d != me}
                if lost <= self.adopted:
                    return visits
                self.adopted |= lost
                owner = reassign_lost(self.tables.links, self.split.owner, tuple(sorted(lost)))
                gained = np.setdiff1d(np.flatnonzero(owner == me), self.mine)
                if gained.size == 0:
                    continue
                self.mine = np.union1d(self.mine, gained)
                report = yield from self.drone.estimates(gained)
                known = report.localized & np.isnan(self.belief[gained, 0])
                self.belief[gained[known]] = report.positions[known]
                visits += yield from self.final_sweep()
                if type(self).final_sweep is not SensorVisits.final_sweep:
                    visits += yield from SensorVisits.final_sweep(self)  # the safety net
                mail = yield Post("lost?", None)  # its own topic: "swept" counts drones
        finally:
            self._taking_over = False

    def _learn_neighbours(self, left: np.ndarray) -> Generator[Action, Observation, None]:
        """Believe the reported estimates of the localized neighbours of the sensors
        ``left`` whose position this drone does not know: sensors that localized from
        other beacons (another drone's, with several) were never reached by this drone,
        and without them a search for ``left`` has no neighbour to start from (a
        10-drone field lost 110 of 9,998 sensors so)."""
        if left.size == 0:
            return
        nbrs = np.unique(np.concatenate([self.tables.neighbours(int(t)) for t in left]))
        unknown = nbrs[np.isnan(self.belief[nbrs, 0])]
        if unknown.size == 0:
            return
        report = yield from self.drone.estimates(unknown)
        self.belief[unknown[report.localized]] = report.positions[report.localized]

    def _reanchor(self, left: np.ndarray) -> Generator[Action, Observation, bool]:
        """The drone believes no position of its sensors (its root's search failed, e.g.
        to lost beacons), so no search can start from a neighbour: beacon here at full
        power and search the nearest unlocalized replier afresh with WSA, up to
        :data:`REANCHOR_ATTEMPTS` times until one localizes its sensor."""
        for _ in range(REANCHOR_ATTEMPTS):
            heard = yield from self.drone.beacon(self.drone.brief.max_range_m)
            ok = np.isin(heard.sensors, left)
            if not ok.any():
                continue
            k = int(np.argmin(np.where(ok, heard.ground_distances_m, np.inf)))
            target = int(heard.sensors[k])
            outcome = yield from wsa_search(self.drone, target, heard.position,
                                            float(heard.ground_distances_m[k]), self.rng)
            self._record(outcome, target)
            if outcome.found:
                return True
        return False

    def _nearest_first(self, sensors: np.ndarray) -> list[int]:
        """Sensors with a belief first, nearest to the drone first; the rest after."""
        here = np.asarray(self.drone.position)
        pos = self.belief[sensors]
        dist = np.where(np.isnan(pos[:, 0]), np.inf, np.linalg.norm(pos - here, axis=1))
        return [int(s) for s in sensors[np.argsort(dist, kind="stable")]]

    def _triangle(self, target: int) -> Generator[Action, Observation, None]:
        centre = self.belief[target]
        r = self.options.sweep_radius_m
        start = float(self.rng.uniform(0.0, 2.0 * math.pi))
        for k in range(3):
            a = start + k * 2.0 * math.pi / 3.0
            yield from self.drone.move((centre[0] + r * math.cos(a), centre[1] + r * math.sin(a)),
                                       target)
            yield from self.drone.beacon(self.drone.range_covering(2.0 * r), target)
        report = yield from self.drone.estimates([target])
        if report.localized[0]:
            self.belief[target] = report.positions[0]
