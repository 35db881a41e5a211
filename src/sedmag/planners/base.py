"""Building blocks shared by planners: a drone handle and search patterns.

:class:`DroneControl` wraps the protocol's generator exchange in small generator methods
(``obs = yield from drone.beacon(...)``) and remembers what the drone itself knows: its
position and the last beacon's replies. It holds no truth: it is built from a
:class:`~sedmag.protocol.MissionBrief` alone.
"""

from __future__ import annotations

import math
from collections.abc import Generator, Iterator

import numpy as np

from sedmag.physics.radio import ground_to_slant
from sedmag.protocol import (
    Action,
    Arrived,
    Beacon,
    BeaconHeard,
    Estimates,
    Hello,
    MissionBrief,
    MoveTo,
    NeighbourTables,
    Observation,
    RequestEstimates,
)

__all__ = ["DroneControl", "first_contact", "spiral_points"]

Step = Generator[Action, Observation, object]


class DroneControl:
    """One drone as its planner sees it.

    Attributes
    ----------
    brief : the mission brief.
    position : where the drone is, m.
    last_beacon : replies to the most recent beacon (None before the first).
    """

    def __init__(self, brief: MissionBrief) -> None:
        self.brief = brief
        self.position: tuple[float, float] = brief.start
        self.last_beacon: BeaconHeard | None = None
        self.ground_sensor_range_m = brief.sensor_range_m
        self.altitude_m = brief.drone_config.altitude_m

    def hello(self) -> Generator[Hello, Observation, NeighbourTables]:
        """Collect the neighbour tables."""
        tables = yield Hello()
        assert isinstance(tables, NeighbourTables)
        return tables

    def move(self, point: tuple[float, float] | np.ndarray,
             target: int | None = None) -> Generator[MoveTo, Observation, None]:
        """Fly to ``point`` (m); a no-op when already there."""
        x, y = float(point[0]), float(point[1])
        if (x, y) == self.position:
            return
        arrived = yield MoveTo(x, y, target)
        assert isinstance(arrived, Arrived)
        self.position = arrived.position

    def beacon(self, range_m: float, target: int | None = None, *,
               probe: bool = False) -> Generator[Beacon, Observation, BeaconHeard]:
        """Broadcast with slant range ``range_m`` (m), clipped to the drone's maximum;
        ``probe`` marks a WSA probe (:class:`~sedmag.protocol.Beacon`)."""
        heard = yield Beacon(min(range_m, self.brief.max_range_m), target, probe)
        assert isinstance(heard, BeaconHeard)
        self.last_beacon = heard
        return heard

    def ask(self, target: int | None, range_m: float, *, probe: bool = False,
            factor: float = 2.0) -> Generator[
            Beacon, Observation, tuple[BeaconHeard, float | None]]:
        """Beacon with ``range_m`` (m) and multiply the range by ``factor`` (> 1; default:
        double it) until ``target`` answers (any sensor when ``target`` is None) or the
        drone's maximum has been tried: power control that spends one beacon per step
        rather than full power at once. ``probe`` marks the first beacon as a WSA probe;
        the repeats are not probes.

        Returns the last beacon's replies and the target's measured ground distance (m;
        for ``target=None``, the nearest reply), None if nobody answered.
        """
        limit = self.brief.max_range_m
        range_m = min(range_m, limit)
        while True:
            heard = yield from self.beacon(range_m, target, probe=probe)
            probe = False
            if target is None:
                if heard.sensors.size:
                    return heard, float(np.min(heard.ground_distances_m))
            else:
                d = heard.distance_of(target)
                if d is not None:
                    return heard, d
            if range_m >= limit:
                return heard, None
            range_m = min(factor * range_m, limit)

    def estimates(self, indices: list[int] | np.ndarray) -> Generator[
            RequestEstimates, Observation, Estimates]:
        """Ask sensors for their localization state."""
        report = yield RequestEstimates(tuple(int(i) for i in indices))
        assert isinstance(report, Estimates)
        return report

    def range_covering(self, ground_m: float) -> float:
        """Slant range (m) that covers ground distance ``ground_m`` (m), at least the sensor
        range and at most the drone's maximum."""
        wanted = float(ground_to_slant(max(ground_m, self.ground_sensor_range_m),
                                       self.altitude_m))
        return min(wanted, self.brief.max_range_m)


def spiral_points(start: tuple[float, float], step_m: float,
                  bounds: tuple[float, float, float, float]) -> Iterator[tuple[float, float]]:
    """Points of a square spiral about ``start``, ``step_m`` (m) apart along its legs,
    until the spiral has left ``bounds`` (minx, miny, maxx, maxy) on every side."""
    x, y = start
    minx, miny, maxx, maxy = bounds
    reach = max(x - minx, maxx - x, y - miny, maxy - y) + step_m
    directions = ((1, 0), (0, 1), (-1, 0), (0, -1))
    leg, turn = 1, 0
    while (leg - 1) * step_m / 2 <= reach:
        dx, dy = directions[turn % 4]
        for _ in range(leg):
            x, y = x + dx * step_m, y + dy * step_m
            yield (x, y)
        turn += 1
        if turn % 2 == 0:
            leg += 1
    return


def first_contact(drone: DroneControl, step_m: float | None = None) -> Generator[
        Action, Observation, BeaconHeard | None]:
    """Find a first sensor (SPEC section 3, step 2): beacon where the drone stands,
    starting at the sensor range and doubling up to full power; if nobody answers, beacon
    at full power along an expanding square spiral over the drone's sector until some
    sensor does.

    Returns the first beacon that was heard, or None if the whole sector is silent.
    """
    heard, _ = yield from drone.ask(None, drone.range_covering(0.0))
    if heard.sensors.size:
        return heard
    reach = math.sqrt(max(drone.brief.max_range_m**2 - drone.altitude_m**2, 1e-6))
    xs, ys = zip(*drone.brief.sector, strict=True)
    for point in spiral_points(drone.position, step_m or reach, (min(xs), min(ys), max(xs),
                                                                  max(ys))):
        yield from drone.move(point)
        heard = yield from drone.beacon(drone.brief.max_range_m)
        if heard.sensors.size:
            return heard
    return None
