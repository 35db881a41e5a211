"""The information boundary: everything a planner can send and receive.

A planner is an online controller written as a generator. It receives a
:class:`MissionBrief` (public facts: region, start, radio and drone parameters), then
yields :data:`Action` objects and is sent back one :data:`Observation` per action::

    def plan(self, brief, rng):
        tables = yield Hello()              # -> NeighbourTables
        heard = yield Beacon(range_m=20.0)  # -> BeaconHeard
        yield MoveTo(10.0, 20.0)            # -> Arrived
        return {"note": "planner-specific facts for the result"}

This module is the planner's whole world. It imports nothing that holds true sensor
positions, and no observation carries one: the simulator (:mod:`sedmag.world.mission`) keeps
the truth and answers only with what a real drone could measure. Tests check that no
object reachable from a brief or an observation is, or holds, the truth.

Sensors are named by *index*: position in ``NeighbourTables.ids`` (0..N-1).

Several drones share what they observe only through the **ground station**, a message
board the simulator keeps: :class:`Post` leaves a message under a topic, :class:`Gather`
waits (hovering: the wait counts in the drone's latency) until a topic holds a given
number of messages and returns them as a :class:`Mailbox`. A message is whatever the
drone itself knows; it reaches the other drones as an observation, so the conformance
check records and replays it like any other.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np
from scipy.sparse import csr_matrix

from sedmag.core.config import DroneConfig, LocalizationConfig, RadioConfig

if TYPE_CHECKING:
    from sedmag.planning.graph import GraphReduction

__all__ = [
    "MissionBrief",
    "Hello",
    "MoveTo",
    "Beacon",
    "RequestEstimates",
    "RequestBeacons",
    "Post",
    "Gather",
    "Action",
    "NeighbourTables",
    "Arrived",
    "BeaconHeard",
    "Estimates",
    "BeaconLists",
    "Mailbox",
    "Observation",
    "Planner",
    "PlanGenerator",
]


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class MissionBrief:
    """What a drone knows before take-off.

    Attributes
    ----------
    drone : index of this drone, 0..drone_count-1.
    drone_count : number of drones in the mission.
    start : (x, y) take-off point, m (the centre of the drone's sector).
    region : vertices of the monitoring region, m.
    sector : vertices of this drone's sector, m (the region when there is one drone).
    sensor_range_m : nominal sensor-to-sensor range, m.
    max_range_m : the drone's largest beacon range (slant), m.
    radio, drone_config, localization : public parameters of the mission.
    """

    drone: int
    drone_count: int
    start: tuple[float, float]
    region: tuple[tuple[float, float], ...]
    sector: tuple[tuple[float, float], ...]
    sensor_range_m: float
    max_range_m: float
    radio: RadioConfig
    drone_config: DroneConfig
    localization: LocalizationConfig


# --- actions ------------------------------------------------------------------------


@dataclass(frozen=True)
class Hello:
    """Collect the sensors' neighbour tables (paper Sec. III-A-1). Free of charge."""


@dataclass(frozen=True)
class MoveTo:
    """Fly straight to ``(x, y)`` (m). Costs the distance flown."""

    x: float
    y: float
    target: int | None = None


@dataclass(frozen=True)
class Beacon:
    """Broadcast a beacon here with slant range ``range_m`` (m), power-controlled.

    ``target`` (a sensor index or None) names the sensor being sought, for the trace.
    ``probe`` marks a WSA probe beacon (range ``2 d0``), for the metrics' split of
    receptions by range class (base, probe, ramp); it changes nothing in the radio.
    """

    range_m: float
    target: int | None = None
    probe: bool = False


@dataclass(frozen=True)
class RequestEstimates:
    """Ask sensors ``indices`` whether they are localized and where they think they are."""

    indices: tuple[int, ...]


@dataclass(frozen=True)
class RequestBeacons:
    """Ask sensors ``indices`` for the beacons they hold (each sensor keeps every beacon
    it heard, from any drone, for its own trilateration)."""

    indices: tuple[int, ...]


@dataclass(frozen=True)
class Post:
    """Leave ``message`` (JSON-able data the drone knows) at the ground station under
    ``topic``. Free and instantaneous; answered by the topic's :class:`Mailbox`."""

    topic: str
    message: Any


@dataclass(frozen=True)
class Gather:
    """Wait until ``topic`` holds at least ``count`` messages, then read them all (a
    drone the ground station has declared lost, see :attr:`Mailbox.lost`, or whose
    mission has ended without posting, counts as a message).

    The drone hovers meanwhile: its clock advances to the time of the message that
    completed the count, and the wait adds to its latency (not to its path or energy).
    """

    topic: str
    count: int


Action = Hello | MoveTo | Beacon | RequestEstimates | RequestBeacons | Post | Gather


# --- observations -------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class NeighbourTables:
    """The Hello phase's result, relayed through the connected network.

    Attributes
    ----------
    ids : (N,) the sensors' identifiers; a sensor's index is its position here.
    links : symmetric (N, N) CSR matrix of RSS-estimated link lengths, m (absent = no link).
    """

    ids: np.ndarray
    links: csr_matrix

    def __post_init__(self) -> None:
        _frozen(self.ids)
        for part in (self.links.data, self.links.indices, self.links.indptr):
            part.setflags(write=False)

    @property
    def size(self) -> int:
        """Number of sensors."""
        return int(self.ids.shape[0])

    def neighbours(self, i: int) -> np.ndarray:
        """Indices of sensor ``i``'s neighbours."""
        return self.links.indices[self.links.indptr[i]:self.links.indptr[i + 1]]

    def link_lengths(self, i: int) -> np.ndarray:
        """Estimated lengths (m) of sensor ``i``'s links, aligned with ``neighbours(i)``."""
        return self.links.data[self.links.indptr[i]:self.links.indptr[i + 1]]

    @cached_property
    def reduction(self) -> GraphReduction:
        """The paper's graph reduction of these tables
        (:func:`sedmag.planning.graph.graph_reduction`), computed on first use and then shared
        (read-only): every drone of a mission holds the same tables and would compute the
        same reduction over the whole field (issue 13: with 10 drones on 100,000
        sensors, the ten reductions took 9.4 of the mission's 88 CPU s)."""
        from sedmag.planning.graph import graph_reduction

        out = graph_reduction(self.links)
        for a in (out.fixed, out.hinge, out.removal_order, out.restored):
            _frozen(a)
        return out


@dataclass(frozen=True)
class Arrived:
    """The drone reached ``position`` (m); it always knows where it is."""

    position: tuple[float, float]


@dataclass(frozen=True, eq=False)
class BeaconHeard:
    """Replies to a beacon sent from ``position`` (m).

    Attributes
    ----------
    position : where the beacon was sent, m.
    sensors : (K,) indices of the sensors that heard it, ascending.
    ground_distances_m : (K,) each one's RSS-estimated ground distance to ``position``, m.
    newly_localized : indices of the sensors that localized because of this beacon.
    """

    position: tuple[float, float]
    sensors: np.ndarray
    ground_distances_m: np.ndarray
    newly_localized: np.ndarray

    def __post_init__(self) -> None:
        for a in (self.sensors, self.ground_distances_m, self.newly_localized):
            _frozen(a)

    def distance_of(self, sensor: int) -> float | None:
        """The measured ground distance (m) reported by ``sensor``, or None if it did not
        hear the beacon."""
        k = int(np.searchsorted(self.sensors, sensor))
        if k < self.sensors.shape[0] and self.sensors[k] == sensor:
            return float(self.ground_distances_m[k])
        return None


@dataclass(frozen=True, eq=False)
class Estimates:
    """Answer to :class:`RequestEstimates`.

    Attributes
    ----------
    indices : (K,) the sensors asked.
    localized : (K,) whether each is localized.
    positions : (K, 2) each one's own position estimate, m (NaN if not localized).
    """

    indices: np.ndarray
    localized: np.ndarray
    positions: np.ndarray

    def __post_init__(self) -> None:
        for a in (self.indices, self.localized, self.positions):
            _frozen(a)


@dataclass(frozen=True, eq=False)
class BeaconLists:
    """Answer to :class:`RequestBeacons`.

    Attributes
    ----------
    indices : (K,) the sensors asked.
    beacons : K arrays of shape (B_i, 3): for each beacon sensor ``indices[i]`` holds,
        in the order it heard them, the beacon's position x, y (m) and the sensor's
        RSS-estimated ground distance to it (m).
    """

    indices: np.ndarray
    beacons: tuple[np.ndarray, ...]

    def __post_init__(self) -> None:
        for a in (self.indices, *self.beacons):
            _frozen(a)


@dataclass(frozen=True)
class Mailbox:
    """The messages of one ground-station topic, in the order they were posted.

    Attributes
    ----------
    topic : the topic read.
    senders : the posting drone of each message.
    messages : the messages, as posted.
    lost : drones the ground station has declared lost by now, ascending: it stopped
        hearing their heartbeats (a failed drone, :mod:`sedmag.world.faults`) or they flew home
        on low battery. A :class:`Gather` counts a lost drone that has not posted to the
        topic as if it had, so nobody waits for it forever.
    """

    topic: str
    senders: tuple[int, ...]
    messages: tuple[Any, ...]
    lost: tuple[int, ...] = ()

    def from_drone(self, drone: int) -> Any:
        """The first message that ``drone`` posted here (None if none)."""
        for sender, message in zip(self.senders, self.messages, strict=True):
            if sender == drone:
                return message
        return None


Observation = NeighbourTables | Arrived | BeaconHeard | Estimates | BeaconLists | Mailbox

#: What ``Planner.plan`` returns: a generator of actions, sent observations, whose return
#: value (a dict of JSON-able facts, e.g. the planned length) lands in the result.
PlanGenerator = Generator[Action, Observation, dict[str, Any] | None]


@runtime_checkable
class Planner(Protocol):
    """A drone controller. ``plan`` is called once per drone with that drone's brief."""

    @property
    def name(self) -> str:
        """The planner's registered name."""
        ...

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        """Yield actions for one drone; see the module docstring."""
        ...
