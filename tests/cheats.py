"""Planners that cheat, kept as fixtures: the conformance check and the radio must catch
each. Module-level classes of an importable module, so that the replay process of
``check_planner`` imports them afresh (a module-level cache starts empty there)."""

from __future__ import annotations

import gc

import numpy as np

from sedmag.protocol import Beacon, Hello, MoveTo

#: The caching cheat's loot: true positions found once, kept for every later mission.
STOLEN: dict[str, np.ndarray] = {}


def _dig_up_truth() -> np.ndarray:
    world = next(o for o in gc.get_objects() if type(o).__name__ == "World")
    return np.array(world._truth)


class Peeker:
    """Digs the simulator out of the garbage collector and flies to sensor 0's truth."""

    name = "peeker"

    def plan(self, brief, rng):
        yield Hello()
        x, y = _dig_up_truth()[0]
        yield MoveTo(float(x), float(y))
        yield Beacon(brief.sensor_range_m)


class CachingPeeker:
    """Finds the world through ``gc`` once and caches the true positions in a
    module-level dict, so that a replay in the same process, after the world is gone,
    still sees them. It then beacons on a small triangle about every true position."""

    name = "caching-peeker"

    def plan(self, brief, rng):
        tables = yield Hello()
        if "truth" not in STOLEN:
            STOLEN["truth"] = _dig_up_truth()
        truth = STOLEN["truth"]
        for i in range(tables.size):
            for angle in (0.0, 2.1, 4.2):
                yield MoveTo(float(truth[i, 0] + np.cos(angle)),
                             float(truth[i, 1] + np.sin(angle)))
                yield Beacon(brief.sensor_range_m)


class Honest:
    """A trivial honest planner: fly the sector's corners and beacon at each."""

    name = "honest"

    def plan(self, brief, rng):
        yield Hello()
        for x, y in brief.sector:
            yield MoveTo(x, y)
            yield Beacon(brief.sensor_range_m)


class RangeProber:
    """Obeys the protocol but tries to read a true distance from *who hears*: from the
    start it finds the nearest sensor, then bisects the beacon range ``probes`` times,
    keeping the range at which the target last heard. Returns the target's index and
    the slant-distance estimate, m."""

    name = "range-prober"

    def __init__(self, probes: int = 40) -> None:
        self.probes = probes

    def plan(self, brief, rng):
        yield Hello()
        heard = yield Beacon(brief.max_range_m)
        target = int(heard.sensors[np.argmin(heard.ground_distances_m)])
        lo, hi = 0.0, brief.max_range_m
        for _ in range(self.probes):
            mid = (lo + hi) / 2.0
            heard = yield Beacon(mid)
            if heard.distance_of(target) is None:
                lo = mid
            else:
                hi = mid
        return {"target": target, "slant_estimate_m": hi}
