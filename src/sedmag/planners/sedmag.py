"""SEDMAG: semi-dynamic mobile anchor guiding (paper Sec. III-A).

1. Hello: collect the neighbour graph G, weighted by RSS-estimated link lengths.
2. Root: beacon from the start at sensor range, doubling up to full power (a spiral if
   nobody answers even then); the sensor reporting the smallest distance is the root.
3. Visiting order over G from the root (:mod:`sedmag.planning.ordering`): the paper's exact
   depth-first-tree search, or the scalable solver (default).
4. For each target in order: pick the visited neighbour ``P`` that minimizes (flight to
   P's believed position + estimated link P-target), fly there and beacon so the target
   reports ``d0`` (reusing the last beacon if it was sent there and the target heard it),
   then run WSA (:mod:`sedmag.planners.wsa`).
5. Final sweep: ask every sensor the drone serves; for each one still unlocalized, search it from a
   reached neighbour if it was never reached itself, else beacon at the corners of a
   small triangle about its believed position; repeat while a round makes progress, at
   most ``sweep_rounds`` rounds. A connected deployment thus ends 100 % localized.

With several drones (``--drones M``) each drone starts at its sector's centre, the
drones split the sensors through the ground station (:mod:`sedmag.planners.sectors`)
and each runs steps 3-5 over its own cell.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from sedmag.core.validation import Interval, Limit, OneOf, check_fields
from sedmag.planners.base import first_contact
from sedmag.planners.visits import FINAL_SWEEP_LIMITS, SensorVisits
from sedmag.planners.wsa import wsa_search
from sedmag.planning.ordering import METHODS, visiting_order
from sedmag.protocol import MissionBrief, PlanGenerator

__all__ = ["SedmagPlanner"]

#: WSA searches of the root before the drone goes on without it (a failed root search
#: leaves no believed position to search any neighbour from).
ROOT_ATTEMPTS = 3


@dataclass(frozen=True)
class SedmagPlanner:
    """The base SEDMAG planner.

    Parameters
    ----------
    order_method : ``"scalable"`` (default) or ``"exact-dft"`` (the paper's DFT search).
    exact_max_expansions : budget of the exact search, in expanded search states
        (deterministic: the same seed gives the same order on any machine).
    exact_time_limit_s : opt-in wall-time limit of the exact search, s (default ``None``:
        none). When set, the order may depend on the machine's load, and ``planner_info``
        says ``"reproducible": false``.
    reuse_tol_m : reuse the previous beacon as the launch beacon when it was sent within
        this distance of the parent's believed position, m.
    sweep_rounds : rounds of the final sweep.
    sweep_radius_m : radius of the triangle of beacons flown about a sensor that is still
        unlocalized in the final sweep, m.
    """

    name: str = "sedmag"
    order_method: str = "scalable"
    exact_max_expansions: int = 500_000
    exact_time_limit_s: float | None = None
    reuse_tol_m: float = 0.5
    sweep_rounds: int = 20
    sweep_radius_m: float = 2.0

    limits: ClassVar[dict[str, Limit]] = {
        "order_method": OneOf(METHODS),
        "exact_max_expansions": Interval(1, 10**9),
        "exact_time_limit_s": Interval(0, 86_400, closed="right", unit="s"),
        **FINAL_SWEEP_LIMITS,
    }

    def __post_init__(self) -> None:
        check_fields(self, owner=f"planner {self.name!r}")

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        """Fly one drone's SEDMAG mission (see the module docstring); with several drones
        each serves its own cell (:mod:`sedmag.planners.sectors`)."""
        return _Sedmag(self, brief, rng).run()


class _Sedmag(SensorVisits):
    """One drone's running SEDMAG mission."""

    options: SedmagPlanner

    def run(self) -> PlanGenerator:
        yield from self.hello()
        heard = yield from first_contact(self.drone)
        root = yield from self.claim(heard, np.ones(self.tables.size, dtype=bool))
        if root is None or heard is None:
            return {"found_sensor": False, **self.split_facts()}
        mine = self.mine
        order = visiting_order(self.tables.links[mine][:, mine], int(np.searchsorted(mine, root)),
                               method=self.options.order_method, rng=self.rng,
                               **self._order_options())
        d0 = heard.distance_of(root)
        assert d0 is not None  # a drone's root is one of its first contact's repliers
        launch: tuple[float, float] = heard.position
        for _ in range(ROOT_ATTEMPTS):  # every later search starts from the root's position
            outcome = yield from wsa_search(self.drone, root, launch, d0, self.rng)
            self._record(outcome, root)
            if outcome.found:
                break
            # lost replies (a lossy radio) defeated the search: beacon afresh here
            again, d = yield from self.drone.ask(root, self.drone.range_covering(0.0))
            if d is None:
                break
            launch, d0 = again.position, d
        for target in mine[order.order[1:]].tolist():
            yield from self.reach(int(target))  # a miss is retried by the final sweep
        swept = yield from self.final_sweep()
        return {
            "order_method": order.method,
            "planned_length_m": order.planned_length_m,
            "order_proved_optimal": order.proved_optimal,
            **order_facts(self.options, order),
            "root": int(self.tables.ids[root]),
            "final_sweep_visits": swept,
            **self.split_facts(),
        }

    def _order_options(self) -> dict[str, Any]:
        if self.options.order_method == "exact-dft":
            return {"max_expansions": self.options.exact_max_expansions,
                    "time_limit_s": self.options.exact_time_limit_s}
        return {}


def order_facts(options: SedmagPlanner, order: Any) -> dict[str, Any]:
    """What ``planner_info`` says about an exact search: states expanded, what stopped
    it, and ``reproducible`` (false only under the opt-in wall-time limit)."""
    if options.order_method != "exact-dft":
        return {}
    return {"order_expansions": order.expanded, "order_stopped_by": order.stopped_by,
            "reproducible": options.exact_time_limit_s is None}
