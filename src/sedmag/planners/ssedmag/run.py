"""One drone's SSEDMAG mission: the visiting order over its cell (over the fixed sensors
for SSEDMAG-reduced), the geometry beacons of removed sensors, and the final sweep.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Generator
from functools import partial
from typing import Any

import numpy as np

from sedmag.physics.grid import BallGrid
from sedmag.planners.balancing import balance_cells
from sedmag.planners.sectors import Balancer
from sedmag.planners.sedmag import order_facts
from sedmag.planners.ssedmag.search import SsedmagSearch
from sedmag.planners.ssedmag.state import Step
from sedmag.planning.ordering import visiting_order
from sedmag.protocol import (
    Action,
    Observation,
    PlanGenerator,
)


class SsedmagDrone(SsedmagSearch):
    """One drone's running SSEDMAG mission (see :mod:`sedmag.planners.ssedmag`)."""


    def run(self) -> PlanGenerator:
        self.tables = yield from self.drone.hello()
        n = self.tables.size
        self.belief = np.full((n, 2), np.nan)
        self.log = defaultdict(list)
        self.localized = np.zeros(n, dtype=bool)
        self.stale = np.zeros(n, dtype=bool)
        self.anchor = np.zeros(n, dtype=bool)
        self.searched = np.zeros(n, dtype=bool)
        self.dop_checked = np.zeros(n, dtype=bool)
        self.mine = np.arange(n)
        heard = yield from self._first_contact()
        info: dict[str, Any] = {}
        if self.options.reduced:
            reduction = self.tables.reduction  # shared by the drones (computed once)
            kept = reduction.fixed.copy()
            info.update(fixed_sensors=int(kept.sum()), restored=int(reduction.restored.size),
                        paper_rule_components=reduction.paper_components)
        else:
            kept = np.ones(n, dtype=bool)
        root = yield from self.claim(heard, kept, self._balancer())
        if root is None or heard is None:
            return {"found_sensor": False, **info, **self.split_facts()}
        # a root is visited even if the reduction removed it; a removed sensor keeps >= 2
        # fixed neighbours, so the kept graph stays connected
        for r in (self.split.roots if self.split is not None else (root,)):
            if r is not None:
                kept[r] = True
        mine = np.zeros(n, dtype=bool)
        mine[self.mine] = True
        index = np.flatnonzero(kept & mine)
        sub = self.tables.links[index][:, index]
        local_root = int(np.searchsorted(index, root))
        order = visiting_order(sub, local_root, method=self.options.order_method,
                               rng=self.rng, **self._order_options())
        self.kept = kept
        self.served = mine
        # kept neighbours not reached yet; those of other drones never count down, so a
        # removed sensor on a cell border is left to the final sweep
        self.pending = np.bincount(self.tables.links.indices[np.repeat(
            kept, np.diff(self.tables.links.indptr))], minlength=n)
        d0 = heard.distance_of(root)
        assert d0 is not None  # the root is chosen among the first beacon's hearers
        # with several drones, the removed sensors whose estimates _reached reads are
        # fetched eagerly (see _refresh_scope)
        reads_removed = self.options.serve_removed or self.options.removed_dop_m is not None
        multi = self.drone.brief.drone_count > 1
        self._eager_removed = ~kept if self.options.reduced and multi and reads_removed \
            else np.zeros(n, dtype=bool)
        self.deferring = True
        yield from self._reach_from(root, heard.position, d0)
        yield from self._reached(root)
        for target in index[order.order[1:]].tolist():
            yield from self.reach(int(target))
            yield from self._reached(int(target))
        self.deferring = False
        # each drone sweeps its cell as soon as its order is flown: waiting for the others
        # (a border sensor may yet localize from their beacons) cost latency at every M
        if self.options.reduced:
            info.update((yield from self._removed_facts()))
        swept = yield from self.final_sweep()
        swept += yield from super().final_sweep()  # safety net: anyone unlocalized
        info.update({
            "order_method": order.method,
            "planned_length_m": order.planned_length_m,
            "order_proved_optimal": order.proved_optimal,
            **order_facts(self.options, order),
            "root": int(self.tables.ids[root]),
            "visited_in_order": int(index.size),
            "final_sweep_visits": swept,
            **{f"targets_{k}": v for k, v in self.counts.items()},
            **self.split_facts(),
        })
        return info


    def _balancer(self) -> Balancer | None:
        """The balancing step of the multi-drone split (``balance`` option), if any."""
        if self.options.balance == "none":
            return None
        return partial(balance_cells, predictor=self.options.balance,
                       range_m=self.drone.ground_sensor_range_m,
                       speed_mps=self.drone.brief.drone_config.speed_mps)


    def _reached(self, target: int) -> Step:
        """After a fixed sensor is reached: serve each removed neighbour whose fixed
        neighbours have all been reached and whose estimate is still untrusted."""
        dop = self.options.removed_dop_m
        if not (self.options.reduced and (self.options.serve_removed or dop is not None)):
            return None
        for u in self.tables.neighbours(target).tolist():
            self.pending[u] -= 1
            if self.kept[u] or self.pending[u] > 0 or not self.served[u]:
                continue
            yield from self._refresh(u)
            if self.options.serve_removed:
                if not self._trusted(u):
                    self.counts["served_removed"] += 1
                    yield from self.reach(u)
            elif self.localized[u]:
                yield from self._check_geometry(u)
        return None


    def _check_geometry(self, u: int) -> Step:
        """Once per removed sensor ``u`` (``removed_dop_m``): when its logged beacons fix
        its estimate poorly in some direction (:meth:`_weak_axis`), beacon once at base
        range ``dop_offset_m`` from the estimate along that direction."""
        limit = self.options.removed_dop_m
        if limit is None or self.dop_checked[u]:
            return None
        self.dop_checked[u] = True
        weak = self._weak_axis(u, limit)
        if weak is None:
            return None
        self.counts["geometry_beacons"] += 1
        yield from self.drone.move(self._offset_point(u, weak), u)
        yield from self.drone.beacon(self.drone.range_covering(0.0), u)
        yield from self._refresh(u)
        return None


    def _removed_facts(self) -> Generator[Action, Observation, dict[str, int]]:
        """What ``planner_info`` says about this drone's removed sensors before the final
        sweep: how many localized without a visit, were served, are still unlocalized."""
        removed = self.mine[~self.kept[self.mine]]
        report = yield from self.drone.estimates(removed)
        visited = self.searched[removed]
        return {"removed_sensors": int(removed.size),
                "removed_localized_unvisited": int(np.sum(report.localized & ~visited)),
                "removed_served": self.counts["served_removed"],
                "removed_unlocalized_before_sweep": int(np.sum(~report.localized))}


    def _needs_sweep(self, i: int) -> bool:
        """Whether the final sweep reaches sensor ``i``: it is unlocalized, or the drone
        never relied on its position (it neither reached it nor trusted it) and it is a
        sensor the drone targets (every sensor, less the removed ones unless
        ``serve_removed``) whose estimate is not trusted. A sensor the drone reached is
        not searched again because of trust."""
        if not self.localized[i]:
            return True
        if self.anchor[i]:
            return False
        if self.options.reduced and not self.kept[i] and not self.options.serve_removed:
            # not targeted, but an estimate its own neighbour table contradicts (paper
            # Fig. 2's test) is no localization
            margin = self.options.removed_margin_m
            return margin is not None and not self._plausible(i, self.belief[i], margin)
        return not self._trusted(i)


    def final_sweep(self) -> Generator[Action, Observation, int]:
        """SEDMAG's final sweep over the sensors :meth:`_needs_sweep` names."""
        visits = 0
        previous = -1
        if self.options.reduced and self.options.removed_dop_m is not None \
                and not self.options.serve_removed:
            # removed sensors whose geometry was not judged on the way (a fixed neighbour
            # in another drone's cell, or localized late)
            yield from self._sync(self.mine)
            yield from self._refresh()
            todo = self.mine[~self.kept[self.mine] & ~self.dop_checked[self.mine]
                             & self.localized[self.mine]]
            for u in self._nearest_first(todo):
                yield from self._check_geometry(int(u))
        for _ in range(self.options.sweep_rounds):
            yield from self._sync(self.mine)
            yield from self._refresh()
            report = yield from self.drone.estimates(self.mine)
            ok = report.localized
            self.belief[self.mine[ok]] = report.positions[ok]
            finite = np.flatnonzero(~np.isnan(self.belief[:, 0]))
            self._belief_grid = (BallGrid(self.belief[finite], self.drone.ground_sensor_range_m),
                                 finite)
            left = np.asarray([i for i in self.mine.tolist() if self._needs_sweep(i)],
                              dtype=np.int64)
            self._belief_grid = None
            progress = self.mine.size - left.size
            if left.size == 0 or progress <= previous:
                break
            previous = progress
            for target in self._nearest_first(left):
                visits += 1
                yield from self._search_again(target)
        return visits
