"""Faults of a real deployment: lost beacons, dead sensors, a failing drone, a battery.

All four are :class:`~sedmag.core.config.Scenario` fields, off by default (the paper's model
has none). The simulator (:mod:`sedmag.world.mission`) injects them; planners are never told
(they see only their observations) and cope with what they observe. The model, decided
where the issue is silent (docs/faults.md):

* **Beacon loss** ``P``: each reception of a beacon by a sensor is lost independently
  with probability ``P``; the sensor then neither records the beacon nor replies. Only
  beacons are lost: they are broadcasts, which IEEE 802.15.4 does not acknowledge. The
  replies, the Hello tables and the request/answer exchanges are unicast frames with
  acknowledgement and up to 3 retransmissions (``macMaxFrameRetries``), whose residual
  loss at ``P = 0.3`` is ``0.3**4`` < 1 %: they are modelled as reliable.
* **Dead sensors** ``F``: ``round(F N)`` sensors (at most ``N - 1``), drawn uniformly,
  are in the field but silent: they send no Hello (the neighbour tables list their
  identifiers, as the operator's inventory does, but no links), hear no beacon and
  never localize. The metrics count them separately; ``localized_ratio`` is over the live sensors.
* **Drone failure** ``I@T``: drone ``I`` stops for good at mission time ``T`` s, where
  it is (a move in progress ends at the point reached at ``T``). Several drones may
  fail, one failure per drone, each at its own time
  (:attr:`~sedmag.core.config.Scenario.drone_failures`). The ground station
  notices the missing heartbeats :data:`HEARTBEAT_TIMEOUT_S` later and from then on
  names the drone in :attr:`~sedmag.protocol.Mailbox.lost`; that, and nothing else,
  is how the other drones learn of it (:mod:`sedmag.planners.sectors`).
* **Battery** ``E`` J (paper energy model, eq. 13): before each move or beacon the
  drone's autopilot (its own state: energy spent, position, take-off point) checks
  that it could still fly home afterwards within ``E``; if not, it refuses the action,
  flies straight home and the drone's mission ends (the ground station then lists it as
  lost, at once, so others may take over). A drone that ends its mission normally also
  flies home: with a battery, every drone ends at its take-off point.

Randomness: the faults draw from a stream of their own, the fourth child of the
mission's ``SeedSequence`` (the first three, deployment, radio and planners, are the
same with or without faults), split into a loss stream and a dead-sensor stream.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from sedmag.core.config import Scenario
from sedmag.core.errors import ConfigError

__all__ = ["HEARTBEAT_TIMEOUT_S", "FaultState", "draw_faults", "faults_enabled",
           "parse_drone_failure"]

#: Seconds without a heartbeat after which the ground station declares a drone lost
#: (ArduPilot's ground-station failsafe default, ``FS_GCS_TIMEOUT``, is 5 s).
HEARTBEAT_TIMEOUT_S = 5.0

_FAILURE = re.compile(r"\s*([+-]?[0-9]+)\s*@\s*([+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)"
                      r"(?:[eE][+-]?[0-9]+)?)\s*")


def parse_drone_failure(text: str, option: str = "--drone-failure") -> tuple[int, float]:
    """``"I@T"`` as (drone index, mission time s).

    Raises
    ------
    ConfigError
        For anything but a non-negative integer, ``@`` and a finite number >= 0.
    """
    match = _FAILURE.fullmatch(text)
    if match is None:
        raise ConfigError(f"{option} {text!r}: expected I@T, a drone index and a mission "
                          f"time in seconds (e.g. 0@60)")
    drone, at = int(match.group(1)), float(match.group(2))
    if drone < 0:
        raise ConfigError(f"{option} {text!r}: drone {drone} is not a drone (drones are "
                          f"numbered from 0)")
    if not (math.isfinite(at) and at >= 0):
        raise ConfigError(f"{option} {text!r}: the time {at:g} s must be a finite mission "
                          f"time >= 0 s")
    return drone, at


def faults_enabled(scenario: Scenario) -> bool:
    """Whether any fault is on (then the metrics carry a ``faults`` object)."""
    return (scenario.beacon_loss > 0 or scenario.dead_sensors > 0
            or scenario.drone_failure is not None or scenario.battery_j is not None)


@dataclass
class FaultState:
    """One mission's faults as the simulator applies them (mutable: it counts).

    Attributes
    ----------
    beacon_loss : probability of losing one reception.
    loss_rng : the loss stream (one uniform draw per live receiver of each beacon).
    dead : (N,) bool, the silent sensors.
    receptions_lost : receptions lost so far.
    """

    beacon_loss: float
    loss_rng: np.random.Generator
    dead: np.ndarray
    receptions_lost: int = 0
    lost_per_sensor: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    def filter_hearers(self, hearers: np.ndarray) -> np.ndarray:
        """Mask over ``hearers`` of those that really receive: alive, and not lost."""
        keep = ~self.dead[hearers]
        if self.beacon_loss > 0:
            live = np.flatnonzero(keep)
            lost = self.loss_rng.random(live.size) < self.beacon_loss
            keep[live[lost]] = False
            self.receptions_lost += int(lost.sum())
            np.add.at(self.lost_per_sensor, hearers[live[lost]], 1)
        return keep


def draw_faults(scenario: Scenario, n: int, seq: np.random.SeedSequence) -> FaultState:
    """The faults of a mission of ``n`` sensors, from the fault stream ``seq``."""
    loss_seq, dead_seq = seq.spawn(2)
    dead = np.zeros(n, dtype=bool)
    count = min(round(scenario.dead_sensors * n), n - 1)  # one sensor at least lives
    if count:
        dead[np.random.default_rng(dead_seq).choice(n, size=count, replace=False)] = True
    return FaultState(scenario.beacon_loss, np.random.default_rng(loss_seq), dead,
                      lost_per_sensor=np.zeros(n, dtype=np.int64))
