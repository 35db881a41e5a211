"""The ground station: the drones' shared message board (:class:`~sedmag.protocol.Post`,
:class:`~sedmag.protocol.Gather`), the drones waiting on it, and the ones it declared lost.
"""

from __future__ import annotations

import copy
import math
from typing import Any

from sedmag.protocol import (
    Gather,
    Mailbox,
    Post,
)


class GroundStation:
    """The drones' shared message board (:class:`~sedmag.protocol.Post`,
    :class:`~sedmag.protocol.Gather`) and the drones blocked on it."""

    def __init__(self) -> None:
        self._board: dict[str, list[tuple[int, float, Any]]] = {}
        self.waiting: dict[int, Gather] = {}
        self._lost: dict[int, float] = {}  # drone -> when the station declared it lost
        self._finished: dict[int, float] = {}  # drone -> when its mission ended (landed)

    def finish(self, drone: int, at_s: float) -> None:
        """``drone``'s mission ended at ``at_s`` (s): it will post nothing more, so the
        gathers count it (it is not reported lost)."""
        self._finished.setdefault(drone, at_s)

    def lose(self, drone: int, at_s: float) -> None:
        """Declare ``drone`` lost from mission time ``at_s`` (s) on."""
        self.waiting.pop(drone, None)
        self._lost.setdefault(drone, at_s)

    def lost_by(self, clock_s: float) -> tuple[int, ...]:
        """Drones declared lost at or before ``clock_s`` (s)."""
        return tuple(sorted(d for d, t in self._lost.items() if t <= clock_s))

    def mailbox(self, topic: str, count: int | None = None,
                clock_s: float = math.inf) -> Mailbox:
        """The topic's messages (the first ``count``), with the drones declared lost by
        ``clock_s`` (s)."""
        entries = self._board.get(topic, [])[:count]
        return Mailbox(topic, tuple(e[0] for e in entries), tuple(e[2] for e in entries),
                       self.lost_by(clock_s))

    def post(self, drone: int, clock_s: float, action: Post) -> None:
        self._board.setdefault(action.topic, []).append(
            (drone, clock_s, copy.deepcopy(action.message)))

    def ready_at(self, gather: Gather) -> float | None:
        """Mission time (s) at which ``gather`` can be answered, None if not yet: when
        the topic's messages plus the drones that did not post but were lost or have
        ended reach the count."""
        entries = self._board.get(gather.topic, [])
        gone = {**self._finished, **self._lost}
        if not gone:
            return entries[gather.count - 1][1] if len(entries) >= gather.count else None
        posted = {e[0] for e in entries}
        events = sorted([e[1] for e in entries]
                        + [t for d, t in gone.items() if d not in posted])
        return events[gather.count - 1] if len(events) >= gather.count else None

    def released(self) -> list[tuple[int, float, Gather]]:
        """Waiting drones whose topic is now full, with the time they may go on."""
        out = []
        for i, gather in sorted(self.waiting.items()):
            at = self.ready_at(gather)
            if at is not None:
                out.append((i, at, gather))
                del self.waiting[i]
        return out
