"""What the drones know, as fixed-shape arrays: the observation of :mod:`sedmag.env`.

This module is the environments' side of the information boundary. It is built from
:mod:`sedmag.protocol` observations alone (the Hello phase's
:class:`~sedmag.protocol.NeighbourTables`, each beacon's
:class:`~sedmag.protocol.BeaconHeard`, the :class:`~sedmag.protocol.Estimates` the
sensors report) and imports nothing else of sedmag, so an observation cannot hold a
true sensor position: the test suite checks this module's imports.

Per-sensor slots, one per sensor index of the neighbour tables (``slots`` >= the sensor
count; slots past it are padding, ``present`` 0). A value that is not known yet is 0,
with a mask saying so:

``present`` (N,) int8
    1 where the slot holds a sensor.
``degree`` (N,) float32
    the sensor's neighbour count in the Hello tables.
``heard`` (N,) float32
    beacons the sensor has replied to so far (any drone's).
``heard_now`` (N,) int8
    1 if the sensor replied to this drone's beacon of the last step.
``last_beacon`` (N, 2) float32, m
    where the last beacon the sensor replied to was sent (0 if none: mask ``heard > 0``).
``last_distance_m`` (N,) float32, m
    the ground distance the sensor measured (RSS) to that beacon (0 if none).
``localized`` (N,) int8
    1 once the sensor reported being localized.
``estimate`` (N, 2) float32, m
    its last reported own position estimate, clipped to ``bounds`` (0 if not localized:
    mask ``localized``).
"""

from __future__ import annotations

import numpy as np

from sedmag.protocol import BeaconHeard, Estimates, NeighbourTables

__all__ = ["SLOT_KEYS", "TeamView"]

#: The per-sensor keys of an observation, in order.
SLOT_KEYS = ("present", "degree", "heard", "heard_now", "last_beacon", "last_distance_m",
             "localized", "estimate")


class TeamView:
    """The sensors' state as the drones of one mission know it (they share every reply
    through the ground station), in ``slots`` fixed slots.

    Parameters
    ----------
    tables : the Hello phase's neighbour tables.
    slots : number of per-sensor slots (>= ``tables.size``).
    bounds : (minx, miny, maxx, maxy) of the region, m: estimates are clipped to it.
    """

    def __init__(self, tables: NeighbourTables, slots: int,
                 bounds: tuple[float, float, float, float]) -> None:
        n = tables.size
        if slots < n:
            raise ValueError(f"slots={slots} is below the sensor count {n}")
        self.size = n
        self.slots = slots
        self._lo = np.array(bounds[:2], dtype=np.float64)
        self._hi = np.array(bounds[2:], dtype=np.float64)
        self.present = np.zeros(slots, dtype=np.int8)
        self.present[:n] = 1
        self.degree = np.zeros(slots, dtype=np.float32)
        self.degree[:n] = np.diff(tables.links.indptr)
        self.heard = np.zeros(slots, dtype=np.float32)
        self.last_beacon = np.zeros((slots, 2), dtype=np.float32)
        self.last_distance_m = np.zeros(slots, dtype=np.float32)
        self.localized = np.zeros(slots, dtype=np.int8)
        self.estimate = np.zeros((slots, 2), dtype=np.float32)
        self.localized_count = 0

    def beacon(self, heard: BeaconHeard) -> np.ndarray:
        """Record one beacon's replies; returns the sensors whose estimate to ask for
        (the hearers now localized: a new beacon changes a localized sensor's fix)."""
        s = heard.sensors
        self.heard[s] += 1
        self.last_beacon[s] = heard.position
        self.last_distance_m[s] = heard.ground_distances_m
        new = heard.newly_localized
        self.localized_count += int(np.count_nonzero(self.localized[new] == 0))
        self.localized[new] = 1
        return s[self.localized[s] == 1]

    def report(self, est: Estimates) -> None:
        """Record the sensors' reported estimates."""
        idx = est.indices[est.localized]
        if idx.size == 0:
            return
        self.localized_count += int(np.count_nonzero(self.localized[idx] == 0))
        self.localized[idx] = 1
        self.estimate[idx] = np.clip(est.positions[est.localized], self._lo, self._hi)

    def heard_mask(self, heard: BeaconHeard | None) -> np.ndarray:
        """(slots,) int8: 1 for the sensors that replied to ``heard`` (None: no beacon)."""
        out = np.zeros(self.slots, dtype=np.int8)
        if heard is not None:
            out[heard.sensors] = 1
        return out

    def slots_observation(self, heard: BeaconHeard | None) -> dict[str, np.ndarray]:
        """The per-sensor part of an observation (copies), ``heard`` the drone's last
        beacon's replies (None before its first)."""
        return {
            "present": self.present.copy(),
            "degree": self.degree.copy(),
            "heard": self.heard.copy(),
            "heard_now": self.heard_mask(heard),
            "last_beacon": self.last_beacon.copy(),
            "last_distance_m": self.last_distance_m.copy(),
            "localized": self.localized.copy(),
            "estimate": self.estimate.copy(),
        }
