"""What one SSEDMAG drone knows: its beacon log, the sensors it saw localize, whose
estimates are stale, which it anchored (reached or trusted), and how it refreshes the
estimates it reads (the state below the trust rules, the search and the mission).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Generator
from typing import TYPE_CHECKING, Any

import numpy as np

from sedmag.physics.grid import BallGrid
from sedmag.planners.sedmag import _Sedmag
from sedmag.planners.ssedmag.log import LoggingDrone
from sedmag.protocol import (
    Action,
    BeaconHeard,
    BeaconLists,
    MissionBrief,
    Observation,
    RequestBeacons,
)

if TYPE_CHECKING:
    from sedmag.planners.ssedmag.variants import SsedmagPlanner

#: One step of the drone's mission: a generator of actions that returns a value.
Step = Generator[Action, Observation, Any]


class SsedmagState(_Sedmag):
    """One drone's running SSEDMAG mission: SEDMAG's state plus the beacon log."""

    options: SsedmagPlanner


    def __init__(self, options: SsedmagPlanner, brief: MissionBrief,
                 rng: np.random.Generator) -> None:
        super().__init__(options, brief, rng)
        self.drone = LoggingDrone(brief, self._log)
        # sensor -> the beacons it heard from this drone (x, y, measured distance, m);
        # only sensors that heard one have an entry (a list per sensor was 64 MB per
        # drone at 1,000,000 sensors)
        self.log: defaultdict[int, list[tuple[float, float, float]]] = defaultdict(list)
        self.localized = np.zeros(0, dtype=bool)
        self.stale = np.zeros(0, dtype=bool)
        # the stale sensors, kept incrementally for _refresh_scope (entries whose flag
        # was cleared since are skipped there): flagged since its last call, and left
        # unfetched by it
        self._stale_new: list[int] = []
        self._stale_deferred: set[int] = set()
        self.counts = {"indirect": 0, "two_beacon": 0, "wsa": 0, "second_candidate": 0,
                       "served_removed": 0,
                       "geometry_beacons": 0, "aimed_launch": 0}
        self.kept = np.zeros(0, dtype=bool)
        self.anchor = np.zeros(0, dtype=bool)  # positions the drone relies on
        # the same, in the order anchored: the first _anchor_count entries of a buffer
        self._anchors = np.zeros(16, dtype=np.int64)
        self._anchor_count = 0
        self.pending = np.zeros(0, dtype=np.int64)
        self.served = np.zeros(0, dtype=bool)
        self.searched = np.zeros(0, dtype=bool)  # targets the drone reached by search
        self.dop_checked = np.zeros(0, dtype=bool)  # removed sensors whose geometry was judged
        self.fixes_tried: set[int] = set()  # targets reached at their log fixes (sweep)
        # target -> waypoint pairs whose two-beacon fix proved wrong (see _two_beacon)
        self.failed_pairs: dict[int, set[tuple[float, ...]]] = {}
        # sensor -> ((id, length of its log, trust factor), log, verdict): see _geometry_ok
        self._geometry_cache: dict[int, tuple[tuple[int, int, float], list[Any], bool]] = {}
        # while the final sweep tests every sensor (beliefs fixed): a grid over the
        # believed positions, for _plausible (issue 13; same answers, see there)
        self._belief_grid: tuple[BallGrid, np.ndarray] | None = None
        # while the visiting order is flown: fetch only the estimates the drone reads
        # (see _refresh_scope)
        self.deferring = False
        self._eager_removed = np.zeros(0, dtype=bool)  # fetched eagerly besides anchors


    def _log(self, heard: BeaconHeard) -> None:
        x, y = heard.position
        for s, d in zip(heard.sensors.tolist(), heard.ground_distances_m.tolist(),
                        strict=True):
            self.log[s].append((x, y, d))
        if heard.newly_localized.size:
            self.localized[heard.newly_localized] = True
        # every localized hearer re-solves with the new beacon: its estimate is stale
        self._mark_stale(heard.sensors[self.localized[heard.sensors]].tolist())


    def _mark_stale(self, sensors: list[int]) -> None:
        self.stale[sensors] = True
        self._stale_new.extend(sensors)


    def _anchor(self, target: int) -> None:
        """From now on the drone relies on ``target``'s position."""
        if not self.anchor[target]:
            self.anchor[target] = True
            if self._anchor_count == self._anchors.shape[0]:
                self._anchors = np.resize(self._anchors, 2 * self._anchor_count)
            self._anchors[self._anchor_count] = target
            self._anchor_count += 1


    def _known(self, target: int) -> np.ndarray:
        """The sensors whose position the drone relies on and that are localized, other
        than ``target``, in the order anchored (their tests of Fig. 2 are order-free):
        from the list of anchors, not a scan of every sensor (issue 13: with many drones
        each drone anchors a small part of the field)."""
        known = self._anchors[:self._anchor_count]
        return known[self.localized[known] & (known != target)]


    def _sync(self, indices: np.ndarray) -> Step:
        """With several drones, learn what ``indices`` heard from the *other* drones too:
        ask them for their localization state and the beacons they hold, which replace
        this drone's log of them. A lone drone's log is already complete."""
        if self.drone.brief.drone_count == 1 or indices.size == 0:
            return None
        report = yield from self.drone.estimates(indices)
        lists = yield RequestBeacons(tuple(int(i) for i in indices))
        assert isinstance(lists, BeaconLists)
        self.localized[indices] = report.localized
        ok = report.localized
        self.belief[indices[ok]] = report.positions[ok]
        self.stale[indices] = False
        for i, rows in zip(lists.indices.tolist(), lists.beacons, strict=True):
            self.log[i] = [(float(x), float(y), float(d)) for x, y, d in rows.tolist()]
        return None


    def _refresh(self, *serving: int) -> Step:
        """Fetch the estimates of localized sensors that heard a beacon since the last
        fetch and that the drone may read before the next fetch (:meth:`_refresh_scope`;
        ``serving``: the sensors it is reaching now)."""
        todo = self._refresh_scope(serving)
        if todo.size == 0:
            return None
        report = yield from self.drone.estimates(todo)
        ok = report.localized
        self.belief[todo[ok]] = report.positions[ok]
        self.stale[todo] = False
        return None


    def _refresh_scope(self, serving: tuple[int, ...]) -> np.ndarray:
        """The stale sensors :meth:`_refresh` fetches: all of them, except while the
        visiting order is flown (:attr:`deferring`), when only the anchors (the tests of
        Fig. 2 and the parent choice read them) and ``serving`` are fetched. There the
        drone reads no other estimate: another sensor's is read once it is a target (it
        is then ``serving``), or in the final sweep, whose first fetch takes every stale
        sensor. Each estimate is solved afresh from every beacon the sensor holds, so a
        fetch deferred to the fetch before the first read returns what fetching at every
        fetch would have left there: the same decisions and results, with fewer solves
        (issue 13; 45 % of ssedmag's solves at 2,000 sensors were of sensors not read
        before their next beacon). A test flies missions both ways and compares them.

        With several drones a sensor's estimate also changes with the other drones'
        beacons, which do not make it stale here, so a later fetch can differ: a target
        is re-learnt first (:meth:`_sync`) either way, but :meth:`_reached` reads a
        removed neighbour's estimate as last fetched, so those stay eager too
        (``_eager_removed``)."""
        stale, anchor, removed = self.stale, self.anchor, self._eager_removed
        new, self._stale_new = self._stale_new, []
        deferred = self._stale_deferred
        if not self.deferring:
            todo = {i for i in new if stale[i]}
            todo.update(i for i in deferred if stale[i])
            deferred.clear()
        else:
            todo = set()
            for i in set(new):
                if stale[i]:
                    (todo if anchor[i] or removed[i] else deferred).add(i)
            for i in serving:
                if stale[i]:
                    todo.add(i)
                    deferred.discard(i)
        return np.asarray(sorted(todo), dtype=np.int64)
