"""SSEDMAG and SSEDMAG-reduced: SEDMAG with the Smart WSA and graph reduction.

Smart WSA (paper Sec. III-B-1, Figs. 2 and 4) changes how the drone reaches the next
target ``T``; everything it uses is what the drone itself knows: its *beacon log* (every
:class:`~sedmag.protocol.BeaconHeard` it received: where it beaconed and each hearer's
measured distance), the neighbour tables, and the estimates sensors report.

1. *Indirect localization* (Fig. 4a): ``T`` already localized from overheard beacons
   (the drone saw it in ``BeaconHeard.newly_localized``) and its estimate is *trusted*
   (>= k logged beacons measured within ``trust_range_factor * r`` from non-collinear
   waypoints, and within ``r + margin_m`` of every *anchored* neighbour, i.e. one the
   drone reached or trusted). The drone asks for the estimate and, if
   ``fly_to_localized``, flies straight there and beacons once at sensor range; no
   search. An untrusted estimate (far beacons can leave it metres off) is searched.
2. *Two-beacon localization* (Figs. 2, 4b): ``T`` holds beacons from two distinct
   waypoints, so it is at one of the two circle intersections. A candidate within range
   ``r - margin_m`` of a localized sensor that is *not* ``T``'s neighbour, or farther
   than ``r + margin_m`` from a localized neighbour, is impossible. The drone flies to the
   possible one (or, when both remain, to a random one, as WSA) and beacons there.
3. Otherwise WSA (Fig. 4c): beacon at the best visited neighbour (launch, ``d0``), then
   at a random point of the circle of radius ``d0`` (probe), which gives two beacons and
   step 2. Before each step the drone re-checks 1 and 2: a launch beacon can be the
   target's second beacon, a probe beacon its third.

After the beacon at the first candidate the target holds three beacons from
non-collinear points (launch, probe and candidate lie on one circle), so it normally
localizes there. If the reply says the drone picked the wrong candidate, it flies on, as
WSA and the paper's Fig. 4 cost it: to the target's own estimate when the target has
localized, else to the other candidate, and beacons there.

Beacon ranges (``beacon_ranges="paper"``, the default): every beacon at the base range
(the one covering the sensor range, so the target's neighbours overhear, which the
reduced variant relies on), the probe at ``2 d0`` (WSA), and a repeat at higher power
(``repeat_sigmas`` shadowing sigmas more) only when the wanted sensor did not answer;
silence at the first of two candidates sends the drone to the other without a repeat.
``"ramp"`` is the earlier policy: launch ``1.5`` times the estimated link plus 1 m, a
candidate ``1.2`` times the candidates' gap, doubling on silence.

Aimed searches (``aim_launch``, ``aim_probe``, default on): the test of Fig. 2 that rules
out candidates also rules out part of the ring where a target can be (a measured distance
from the parent, or ``d0`` from the launch point). The launch beacon is sent from a point
between the parent and the plausible part of the ring (from the parent if the target is
silent there), and the probe goes to the middle of the plausible arc with a range that
covers every plausible point, at most the paper's ``2 d0``: fewer repeats, shorter and
narrower probes.

SSEDMAG-reduced (Sec. III-B-2): the drone computes the graph reduction of
:mod:`sedmag.planning.graph` from the neighbour tables (each sensor could do it from its 2-hop
table; the result is the same), visits only the fixed sensors in the visiting order
over the reduced graph (root: the fixed sensor nearest by RSS), and lets removed sensors
localize from the beacons sent around their fixed neighbours: they are not targeted
(unless ``serve_removed``). Once all fixed neighbours of a localized removed sensor are
reached, the drone predicts the error of its estimate from the waypoints of the beacons
it holds (``removed_dop_m``); a poorly fixed one gets one base-range beacon beside its
estimate along the worst-fixed direction. The final sweep reaches the sensors still
unlocalized, those the drone never relied on whose estimate is untrusted, and removed
sensors whose estimate contradicts their neighbour table (``removed_margin_m``); a sensor
the drone reached is not searched again because of trust. SEDMAG's sweep then reaches any
sensor left, so the mission ends 100 % localized on a connected deployment.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Generator
from dataclasses import dataclass
from functools import partial
from typing import Any, ClassVar

import numpy as np

from sedmag.core.validation import Interval, Limit, OneOf
from sedmag.physics.grid import BallGrid
from sedmag.physics.localization import can_localize_ragged
from sedmag.planners.balancing import PREDICTORS, balance_cells
from sedmag.planners.base import DroneControl, first_contact
from sedmag.planners.sectors import Balancer
from sedmag.planners.sedmag import SedmagPlanner, _Sedmag, order_facts
from sedmag.planning.ordering import visiting_order
from sedmag.protocol import (
    Action,
    Beacon,
    BeaconHeard,
    BeaconLists,
    MissionBrief,
    Observation,
    PlanGenerator,
    RequestBeacons,
)

__all__ = ["SsedmagPlanner", "SsedmagReducedPlanner", "SsedmagReducedBalancedPlanner",
           "circle_candidates"]

Step = Generator[Action, Observation, Any]


def circle_candidates(p1: tuple[float, float], d1: float, p2: tuple[float, float],
                      d2: float) -> tuple[np.ndarray, np.ndarray]:
    """The two intersections (m) of circles about ``p1`` and ``p2`` with radii ``d1``,
    ``d2`` (m): the possible positions of a sensor that heard beacons at both (Fig. 2).

    Circles that miss each other (noise) give their nearest points, as a double root.
    """
    a_pt = np.asarray(p1, dtype=float)
    b_pt = np.asarray(p2, dtype=float)
    gap = float(np.linalg.norm(b_pt - a_pt))
    if gap < 1e-12:
        return a_pt.copy(), a_pt.copy()
    u = (b_pt - a_pt) / gap
    along = (d1 * d1 - d2 * d2 + gap * gap) / (2.0 * gap)
    h2 = d1 * d1 - along * along
    if h2 < 0.0:
        along = min(max(along, -d1), d1) if d1 + d2 >= gap else d1 + (gap - d1 - d2) / 2.0
        h2 = 0.0
    base = a_pt + along * u
    off = math.sqrt(h2) * np.array([-u[1], u[0]])
    return base + off, base - off


def log_fixes(log: list[tuple[float, float, float]], min_gap_m: float) -> list[np.ndarray]:
    """Least-squares positions (m) of a sensor from logged beacons ``(x, y, d)`` (m) at 3
    or more distinct waypoints, started on both sides of the waypoints' principal line,
    so that beacons from (nearly) one line give both mirror fixes; fixes closer than
    ``min_gap_m`` (m) are one. A fix that does not fit the distances (RMS residual over
    a quarter of their median) or lies farther than twice the largest distance from the
    waypoints is dropped. Empty for fewer than 3 distinct waypoints."""
    if len(log) < 3:
        return []
    arr = np.asarray(log, dtype=float)
    pts, dist = arr[:, :2], arr[:, 2]
    if np.unique(np.round(pts, 3), axis=0).shape[0] < 3:
        return []
    centre = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - centre)
    normal = vt[-1]
    reach = float(np.median(dist))
    fixes: list[np.ndarray] = []
    for side in (1.0, -1.0):
        guess = centre + side * reach * normal
        for _ in range(30):  # Gauss-Newton on the range residuals
            diff = guess - pts
            rng_ = np.maximum(np.linalg.norm(diff, axis=1), 1e-9)
            jac = diff / rng_[:, None]
            step, *_ = np.linalg.lstsq(jac, dist - rng_, rcond=None)
            guess = guess + step
            if float(np.linalg.norm(step)) < 1e-6:
                break
        residual = np.linalg.norm(guess - pts, axis=1) - dist
        fits = bool(np.all(np.isfinite(guess))
                    and float(np.sqrt(np.mean(residual ** 2))) <= 0.25 * max(reach, 1.0)
                    and float(np.linalg.norm(guess - centre)) <= 2.0 * float(dist.max()))
        if fits and all(float(np.linalg.norm(guess - f)) >= min_gap_m for f in fixes):
            fixes.append(guess)
    return fixes


class _LoggingDrone(DroneControl):
    """A drone handle that hands every beacon's replies to ``on_beacon``."""

    def __init__(self, brief: MissionBrief, on_beacon: Any) -> None:
        super().__init__(brief)
        self._on_beacon = on_beacon

    def beacon(self, range_m: float, target: int | None = None, *,
               probe: bool = False) -> Generator[Beacon, Observation, BeaconHeard]:
        heard = yield from super().beacon(range_m, target, probe=probe)
        self._on_beacon(heard)
        return heard


@dataclass(frozen=True)
class SsedmagPlanner(SedmagPlanner):
    """SSEDMAG: SEDMAG with the Smart WSA (paper Sec. III-B-1).

    Parameters
    ----------
    order_method, exact_max_expansions, exact_time_limit_s, reuse_tol_m, sweep_rounds,
    sweep_radius_m :
        as :class:`~sedmag.planners.sedmag.SedmagPlanner`.
    reduced : visit only the fixed sensors of the graph reduction (SSEDMAG-reduced).
    fly_to_localized : fly to an indirectly localized target's estimate (paper Fig. 4a,
        path ``d0``); False skips the flight (the next launch flies where it must).
    beacon_at_localized : beacon once at that estimate (sensor range): the target gets
        one near beacon (an estimate from far overheard beacons can be metres off), its
        neighbours overhear, and the beacon serves as the next launch beacon.
    trust_range_factor : beacons measured farther than this times the sensor range are
        not trusted for skipping a target or for a two-beacon fix (their absolute error
        is large); such targets are searched as usual.
    removed_trust_range_factor : the same for sensors the reduction removed (reduced
        variant only); larger, so that they localize from the beacons sent around their
        fixed neighbours without being visited (the point of the reduction).
    margin_m : slack of the neighbourhood test of two-beacon localization, m.
    min_baseline_m : two waypoints closer than this do not make a two-beacon fix, m.
    merge_m : candidates closer than this are one point, m.
    balance : with several drones, balance the cells' predicted localization times
        (:mod:`sedmag.planners.balancing`): ``"none"``, ``"paper"`` (the paper's
        statistical estimate) or ``"tour"`` (planned route plus expected search cost).
    beacon_ranges : ``"paper"`` (default): every beacon at the base range (the sensor
        range), the WSA probe at ``2 d0``, a repeat at double power only when the wanted
        sensor did not answer. ``"ramp"``: the launch beacon covers ``1.5`` times the
        estimated link plus 1 m and a candidate's ``1.2`` times the candidates' gap.
    repeat_sigmas : under the paper's policy, a repeat raises the power by this many
        shadowing sigmas (the radio's ``sigma_db``): with sigma sqrt(3) dB and exponent
        3.3, 1.27 times the range.
    removed_margin_m : reduced variant: the final sweep also reaches a removed sensor whose
        estimate its neighbour table contradicts with this slack (the test of Fig. 2: within
        ``r - removed_margin_m`` of an anchored non-neighbour or beyond ``r +
        removed_margin_m`` from an anchored neighbour), m; None: only the unlocalized.
    serve_removed : reduced variant: also search each removed sensor whose estimate is
        not trusted once all its fixed neighbours are reached, and in the final sweep.
        Default False, as the paper: removed sensors are not targeted; they localize
        from the beacons they overhear, and only those still unlocalized are swept.
    aim_probe : aim the WSA probe (default True): when the test of Fig. 2 rules out part
        of the circle of radius ``d0`` about the launch point where the target can be,
        the probe goes to the middle of the widest plausible arc and its range covers
        every plausible point (at most the paper's ``2 d0``, which still "guarantees ST
        coverage" of where the target can be). False: WSA's random bearing at ``2 d0``.
    aim_launch : aim the launch beacon (default True): when the test rules out part of the
        ring about the parent where the target can be, the launch beacon (base range) is
        sent from a point between the parent and the plausible part, so that the target
        hears it without a repeat and ``d0`` is short; if the target is silent there, the
        drone launches from the parent as before. False: always from the parent.
    removed_dop_m : reduced variant: once all fixed neighbours of a localized removed
        sensor are reached (or in the final sweep), the drone predicts the error of its
        estimate from the waypoints of the beacons it holds (the Cramer-Rao bound of the
        sensor's log-range fit at its estimate, m per dB of shadowing sigma); above this,
        one base-range beacon ``dop_offset_m`` from the estimate along the worst-fixed
        direction. None: removed sensors get no such beacon.
    dop_offset_m : distance of that beacon from the sensor's estimate, m.
    """

    name: str = "ssedmag"
    reduced: bool = False
    fly_to_localized: bool = True
    beacon_at_localized: bool = True
    trust_range_factor: float = 1.0
    removed_trust_range_factor: float = 3.0
    margin_m: float = 1.0
    min_baseline_m: float = 1.0
    merge_m: float = 0.3
    balance: str = "none"
    beacon_ranges: str = "paper"
    repeat_sigmas: float = 2.0
    removed_margin_m: float | None = 2.0
    serve_removed: bool = False
    aim_probe: bool = True
    aim_launch: bool = True
    removed_dop_m: float | None = 0.75
    dop_offset_m: float = 2.5

    limits: ClassVar[dict[str, Limit]] = {
        "balance": OneOf(("none", *PREDICTORS)),
        "beacon_ranges": OneOf(("paper", "ramp")),
        "repeat_sigmas": Interval(0, 20, closed="right"),
        "removed_margin_m": Interval(0, 100, unit="m"),
        "removed_dop_m": Interval(0, 100, unit="m"),
        "dop_offset_m": Interval(0, 100, unit="m"),
        "trust_range_factor": Interval(0, 100, closed="right"),
        "removed_trust_range_factor": Interval(0, 100, closed="right"),
        "margin_m": Interval(0, 100, unit="m"),
        "min_baseline_m": Interval(0, 100, unit="m"),
        "merge_m": Interval(0, 100, unit="m"),
    }

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        """Fly one drone's SSEDMAG mission (see the module docstring); with several
        drones each serves its own cell (:mod:`sedmag.planners.sectors`)."""
        return _Ssedmag(self, brief, rng).run()


@dataclass(frozen=True)
class SsedmagReducedPlanner(SsedmagPlanner):
    """SSEDMAG-reduced: SSEDMAG over the fixed sensors of the graph reduction
    (paper Sec. III-B-2, :func:`sedmag.planning.graph.graph_reduction`)."""

    name: str = "ssedmag-reduced"
    reduced: bool = True


@dataclass(frozen=True)
class SsedmagReducedBalancedPlanner(SsedmagPlanner):
    """SSEDMAG-reduced with localization-time balancing between drones (paper
    Sec. III-C, :mod:`sedmag.planners.balancing`); with one drone it is SSEDMAG-reduced."""

    name: str = "ssedmag-reduced-balanced"
    reduced: bool = True
    balance: str = "paper"


class _Ssedmag(_Sedmag):
    """One drone's running SSEDMAG mission: SEDMAG's state plus the beacon log."""

    options: SsedmagPlanner

    def __init__(self, options: SsedmagPlanner, brief: MissionBrief,
                 rng: np.random.Generator) -> None:
        super().__init__(options, brief, rng)
        self.drone = _LoggingDrone(brief, self._log)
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

    # --- what the drone learns -----------------------------------------------------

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

    # --- the mission ---------------------------------------------------------------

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

    def _first_contact(self) -> Generator[Action, Observation, BeaconHeard | None]:
        """Beacon at the start with growing power until a sensor answers (then the
        spiral of :func:`~sedmag.planners.base.first_contact`)."""
        if (yield from self._ask(None, self.drone.ground_sensor_range_m)) is not None:
            return self.drone.last_beacon
        return (yield from first_contact(self.drone))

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

    def _weak_axis(self, u: int, limit_m: float) -> np.ndarray | None:
        """The direction (unit vector) in which sensor ``u``'s logged beacons fix its
        estimate worst, when the predicted error there exceeds ``limit_m`` m per dB of
        shadowing sigma; else None. The prediction is the Cramer-Rao bound of the
        log-range fit the sensor solves (:mod:`sedmag.physics.localization`), from the waypoints
        and altitude the drone knows, evaluated at the sensor's reported estimate."""
        log = self.log[u]
        p = self.belief[u]
        if len(log) < 2 or np.isnan(p[0]):
            return None
        w = np.asarray([e[:2] for e in log])
        h = self.drone.altitude_m
        diff = p[None, :] - w
        d2 = np.sum(diff * diff, axis=1) + h * h
        g = diff / d2[:, None]
        info = g.T @ g
        vals, vecs = np.linalg.eigh(info)
        per_db = math.log(10.0) / (10.0 * self.drone.brief.radio.exponent)
        worst = math.inf if vals[0] <= 1e-12 else per_db * math.sqrt(float(np.sum(1.0 / vals)))
        return vecs[:, 0] if worst > limit_m else None

    def _offset_point(self, u: int, axis: np.ndarray) -> np.ndarray:
        """The point ``dop_offset_m`` from ``u``'s estimate along ``axis``, on the side
        nearer the drone."""
        p = self.belief[u]
        here = np.asarray(self.drone.position)
        a, b = p + self.options.dop_offset_m * axis, p - self.options.dop_offset_m * axis
        return a if np.linalg.norm(a - here) <= np.linalg.norm(b - here) else b

    def reach(self, target: int) -> Generator[Action, Observation, bool]:
        """Reach ``target`` with the Smart WSA (see the module docstring)."""
        done = yield from self._shortcut(target)
        if done is not None:
            return done
        parent = self._best_parent(target)
        if parent is None:
            return False
        parent_pos, link = parent
        launch, d0 = self._reusable_launch(target, parent_pos)
        if d0 is None and self.options.aim_launch:
            point = self._aimed_launch(target, parent_pos, link)
            if point is not None:
                yield from self.drone.move(point, target)
                heard = yield from self.drone.beacon(self.drone.range_covering(0.0), target)
                d0 = heard.distance_of(target)
                if d0 is not None:
                    self.counts["aimed_launch"] += 1
                    launch = self.drone.position
        if d0 is None:
            yield from self.drone.move(parent_pos, target)
            d0 = yield from self._ask(target, self._launch_ground_m(link))
            if d0 is None:
                return False
            launch = self.drone.position
        return (yield from self._reach_from(target, launch, d0))

    def _best_parent(self, target: int) -> tuple[np.ndarray, float] | None:
        """The visited neighbour minimizing flight to it plus its link to ``target``."""
        nbrs = self.tables.neighbours(target)
        known = self.belief[nbrs]
        ok = self.anchor[nbrs] & ~np.isnan(known[:, 0])
        if not ok.any():
            return None
        here = np.asarray(self.drone.position)
        links = self.tables.link_lengths(target)[ok]
        best = int(np.argmin(np.linalg.norm(known[ok] - here, axis=1) + links))
        return known[ok][best], float(links[best])

    def _reach_from(self, target: int, launch: tuple[float, float], d0: float) -> Step:
        """WSA from ``launch`` where ``target`` reported ``d0`` (m), with SWSA shortcuts."""
        done = yield from self._shortcut(target)
        if done is not None:
            return done
        self.counts["wsa"] += 1
        radius = max(d0, self.options.min_baseline_m)
        theta = float(self.rng.uniform(0.0, 2.0 * math.pi))
        cover = d0 + radius
        aim = self._aim_probe(target, launch, d0, radius) if self.options.aim_probe else None
        if aim is not None:
            theta, cover = aim
        for _ in range(2):  # a silent probe is retried on the far side
            probe = (launch[0] + radius * math.cos(theta),
                     launch[1] + radius * math.sin(theta))
            yield from self.drone.move(probe, target)
            d = yield from self._ask(target, cover, probe=True)
            if d is not None:
                break
            theta += math.pi
            cover = d0 + radius
        else:
            return False
        done = yield from self._shortcut(target, count=False)
        if done is None:
            # the trust range left out the launch or the probe: WSA's own two candidates
            # (eq. 1) from exactly those two beacons
            yield from self._two_beacon(target, (*launch, d0), (*self.drone.position, d))
        return True

    def _plausible_ring(self, target: int, centre: tuple[float, float] | np.ndarray,
                        radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Where ``target`` can be when it is ``radius`` m from ``centre`` (m), a measured
        distance (so also ``radius / f`` and ``radius * f``, f the repeat factor): the
        bearings (72, rad), the points (3, 72, 2; m) and which pass the test of Fig. 2
        (3, 72). None when the drone knows no position to test against."""
        r = self.drone.ground_sensor_range_m
        m = self.options.margin_m
        known = self._known(target)
        if known.size == 0:
            return None
        angles = np.linspace(0.0, 2.0 * math.pi, 72, endpoint=False)
        f = self._repeat_factor()
        radii = np.array([radius / f, radius, radius * f])
        at = np.asarray(centre, dtype=float)
        is_nbr = np.isin(known, self.tables.neighbours(target))
        # a non-neighbour farther than the ring plus r - m rules out no point of it: only
        # the target's neighbours and the sensors near the ring are tested (the same
        # verdicts, without an (N, 216) distance table on large fields)
        near = np.linalg.norm(self.belief[known] - at, axis=1) < radii[-1] + r - m
        keep = is_nbr | near
        known, is_nbr = known[keep], is_nbr[keep]
        pts = (at[None, None, :]
               + radii[:, None, None] * np.stack([np.cos(angles), np.sin(angles)], axis=1)[None])
        dist = np.linalg.norm(pts[:, :, None, :] - self.belief[known][None, None], axis=3)
        bad = np.any(~is_nbr & (dist < r - m), axis=2) | np.any(is_nbr & (dist > r + m), axis=2)
        return angles, pts, ~bad

    def _aimed_launch(self, target: int, parent: np.ndarray,
                      link: float) -> np.ndarray | None:
        """Where to send the launch beacon towards ``target``, a neighbour ``link`` m from
        ``parent`` (m), when the test of Fig. 2 rules out part of the ring about the
        parent where the target can be (:meth:`_plausible_ring`): the point a quarter,
        half or three quarters of the link towards the plausible part that is nearest to
        all of it, so that a base-range beacon reaches the target and ``d0`` (hence the
        probe) is short. None (launch at the parent) when nothing or everything is ruled
        out, or the parent is nearest."""
        ring = self._plausible_ring(target, parent, link)
        if ring is None:
            return None
        _, pts, ok = ring
        if not ok.any() or ok.all():
            return None
        good = pts[ok]
        towards = good.mean(axis=0) - parent
        norm = float(np.linalg.norm(towards))
        if norm < 1e-9:
            return None
        u = towards / norm
        best, best_reach = None, float(np.max(np.linalg.norm(good - parent, axis=1)))
        for frac in (0.25, 0.5, 0.75):
            q = parent + frac * link * u
            reach = float(np.max(np.linalg.norm(good - q, axis=1)))
            if reach < best_reach:
                best, best_reach = q, reach
        return best

    def _aim_probe(self, target: int, launch: tuple[float, float], d0: float,
                   radius: float) -> tuple[float, float] | None:
        """The probe's bearing (rad) and ground range (m) when the test of Fig. 2 rules out
        part of the circle where ``target`` can be (radius ``d0`` about ``launch``, m,
        widened by the repeat factor for the noise of ``d0``): the probe goes to the middle
        of the widest plausible arc and covers every plausible point, at most the paper's
        ``2 d0``. None (WSA's random bearing at ``2 d0``) when nothing or everything is
        ruled out."""
        ring = self._plausible_ring(target, launch, d0)
        if ring is None:
            return None
        angles, pts, ok = ring
        by_angle = ok.any(axis=0)
        if not by_angle.any() or by_angle.all():
            return None
        # the widest run of plausible bearings, on the circle
        start = int(np.flatnonzero(~by_angle)[0])
        rolled = np.roll(by_angle, -start)
        best, best_len, run, run_len = 0, 0, 0, 0
        for i, v in enumerate(rolled.tolist()):
            if v:
                if run_len == 0:
                    run = i
                run_len += 1
                if run_len > best_len:
                    best, best_len = run, run_len
            else:
                run_len = 0
        step = 2.0 * math.pi / angles.size
        mid = (start + best + (best_len - 1) / 2.0) * step
        probe = np.asarray(launch) + radius * np.array([math.cos(mid), math.sin(mid)])
        reach = float(np.max(np.linalg.norm(pts[ok] - probe, axis=1)))
        return mid, min(reach, d0 + radius)

    def _near_log(self, target: int) -> list[tuple[float, float, float]]:
        """Logged beacons of ``target`` measured within its trust range (m)."""
        factor = self.options.trust_range_factor
        if self.options.reduced and not self.kept[target]:
            factor = self.options.removed_trust_range_factor
        limit = factor * self.drone.ground_sensor_range_m
        return [e for e in self.log[target] if e[2] <= limit]

    def _trusted(self, target: int) -> bool:
        """Whether ``target``'s own estimate is good enough to skip searching it: it is
        localized, holds >= k beacons from distinct non-collinear waypoints measured
        within the trust range, and its estimate is within ``r + margin_m`` of every
        neighbour whose position the drone knows (the test of Fig. 2)."""
        if not self.localized[target] or np.isnan(self.belief[target, 0]):
            return False
        if not self._geometry_ok(target):
            return False
        if self._consistent(target):
            self._anchor(target)
        return bool(self.anchor[target])

    def _geometry_ok(self, target: int) -> bool:
        """The beacon part of :meth:`_trusted` (>= k distinct, non-collinear waypoints
        within the trust range), cached per sensor while its log is the same list of the
        same length (a log only grows, or is replaced by :meth:`_sync`) under the same
        trust range (issue 13: the final sweep re-asks every sensor each round)."""
        log = self.log[target]
        factor = self.options.trust_range_factor
        if self.options.reduced and not self.kept[target]:
            factor = self.options.removed_trust_range_factor
        key = (id(log), len(log), factor)
        cache = self._geometry_cache
        hit = cache.get(target)
        if hit is not None and hit[0] == key and hit[1] is log:
            return bool(hit[2])
        near = self._near_log(target)
        k = self.drone.brief.localization.min_beacons
        ok = len(near) >= k
        if ok:
            pts = np.asarray([e[:2] for e in near])
            tol = self.drone.brief.localization.collinearity_tol_m
            ok = bool(can_localize_ragged(np.array([0, len(near)]), pts, k,
                                          max(tol, self.options.min_baseline_m))[0])
        cache[target] = (key, log, ok)
        return ok

    def _consistent(self, target: int) -> bool:
        """The estimate of ``target`` lies within ``r + margin_m`` of every neighbour
        whose position the drone knows."""
        nbrs = self.tables.neighbours(target)
        nbrs = nbrs[self.anchor[nbrs]]
        dist = np.linalg.norm(self.belief[nbrs] - self.belief[target], axis=1)
        return bool(np.all(dist <= self.drone.ground_sensor_range_m + self.options.margin_m))

    def _shortcut(self, target: int, *, count: bool = True) -> Generator[
            Action, Observation, bool | None]:
        """Cases 1 and 2 of the module docstring; None when neither applies."""
        yield from self._sync(np.array([target]))
        yield from self._refresh(target)
        if self._trusted(target):
            if count:
                self.counts["indirect"] += 1
            yield from self._adopt(target)
            return True
        pair = self._two_waypoints(target)
        if pair is None:
            return None
        if count:
            self.counts["two_beacon"] += 1
        yield from self._two_beacon(target, *pair)
        return True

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

    def _search_again(self, target: int) -> Step:
        """Reach an untrusted target: fly to its own estimate and beacon there when that
        estimate agrees with its neighbourhood, else search it from a neighbour. A
        target still unlocalized although it holds beacons from 3 or more waypoints
        heard them from (nearly) one line: the drone first beacons at the two mirror
        fixes of its logged distances (:func:`log_fixes`)."""
        if not self.localized[target] and target not in self.fixes_tried:
            self.fixes_tried.add(target)  # once: a later round searches as usual
            for point in log_fixes(self.log[target], self.options.min_baseline_m):
                yield from self.drone.move(point, target)
                yield from self._ask(target, 0.0)
                if self.localized[target]:
                    yield from self._settle(target, point)
                    return None
        if self.localized[target] and self._consistent(target):
            yield from self.drone.move(self.belief[target], target)
            yield from self._ask(target, self.drone.ground_sensor_range_m)
            self._mark_stale([target])
            yield from self._refresh(target)
            if self._trusted(target):
                return None
        parent = self._best_parent(target)
        if parent is None and self.log[target]:
            # no known neighbour: start from the waypoint where it heard the drone nearest
            x, y, d = min(self.log[target], key=lambda e: e[2])
            parent = (np.array([x, y]), d)
        if parent is None:
            return None
        parent_pos, link = parent
        yield from self.drone.move(parent_pos, target)
        d0 = yield from self._ask(target, self._launch_ground_m(link))
        if d0 is not None:
            self.log[target] = [e for e in self.log[target]
                                if e[:2] == self.drone.position]  # fresh start
            yield from self._reach_from(target, self.drone.position, d0)
        return None

    def _adopt(self, target: int) -> Step:
        yield from self._refresh(target)
        if self.options.fly_to_localized and not np.isnan(self.belief[target, 0]):
            yield from self.drone.move(self.belief[target], target)
            self.searched[target] = True
            if self.options.beacon_at_localized:
                yield from self._ask(target, self.drone.ground_sensor_range_m)
                self._mark_stale([target])
                yield from self._refresh(target)
        self._anchor(target)
        return None

    def _two_waypoints(self, target: int) -> tuple[tuple[float, float, float],
                                                    tuple[float, float, float]] | None:
        """The nearest logged beacon of ``target`` and the nearest one at least
        ``min_baseline_m`` from it, or None."""
        entries = sorted(self._near_log(target), key=lambda e: e[2])
        if len(entries) < 2:
            return None
        first = entries[0]
        failed = self.failed_pairs.get(target, set())
        for e in entries[1:]:
            if math.dist(first[:2], e[:2]) >= self.options.min_baseline_m \
                    and (*first[:2], *e[:2]) not in failed:
                return first, e
        return None

    def _plausible(self, target: int, point: np.ndarray, margin_m: float | None = None) -> bool:
        """The neighbourhood test of paper Fig. 2 for a candidate ``point`` (m), with slack
        ``margin_m`` (m; default the ``margin_m`` option)."""
        r = self.drone.ground_sensor_range_m
        m = self.options.margin_m if margin_m is None else margin_m
        if self._belief_grid is not None:
            return self._plausible_near(target, point, r, m)
        known = self._known(target)
        if known.size == 0:
            return True
        dist = np.linalg.norm(self.belief[known] - point, axis=1)
        is_nbr = np.isin(known, self.tables.neighbours(target))
        return not (np.any(~is_nbr & (dist < r - m)) or np.any(is_nbr & (dist > r + m)))

    def _plausible_near(self, target: int, point: np.ndarray, r: float, m: float) -> bool:
        """:meth:`_plausible` while :attr:`_belief_grid` holds the beliefs (the final
        sweep's test of every sensor): the same answer, from the known sensors near
        ``point`` only. A non-neighbour can fail the test only within ``r - m`` of it
        (the grid's candidates, with slack), a neighbour only by distance; the distances
        are computed as there, so the comparisons are the same (issue 13: the sweep was
        quadratic in N)."""
        grid, finite = self._belief_grid  # type: ignore[misc]
        nbrs = self.tables.neighbours(target)
        near = nbrs[self.anchor[nbrs] & self.localized[nbrs] & (nbrs != target)]
        if near.size and np.any(np.linalg.norm(self.belief[near] - point, axis=1) > r + m):
            return False
        if r - m <= 0:
            return True
        cand = finite[grid.query((float(point[0]), float(point[1])),
                                 (r - m) * (1 + 1e-9) + 1e-9)]
        cand = cand[self.anchor[cand] & self.localized[cand] & (cand != target)]
        if cand.size == 0:
            return True
        is_nbr = set(nbrs.tolist())
        cand = np.asarray([c for c in cand.tolist() if c not in is_nbr], dtype=np.int64)
        return not (cand.size
                    and np.any(np.linalg.norm(self.belief[cand] - point, axis=1) < r - m))

    def _two_beacon(self, target: int, one: tuple[float, float, float],
                    two: tuple[float, float, float]) -> Step:
        yield from self._refresh(target)
        a, b = circle_candidates(one[:2], one[2], two[:2], two[2])
        gap = float(np.linalg.norm(a - b))
        if gap <= self.options.merge_m:
            d = yield from self._visit_candidate(target, (a + b) / 2.0, gap)
            if self._fix_failed(target, d, one, two):
                return (yield from self._search_here(target, d))
            yield from self._settle(target, (a + b) / 2.0)
            return None
        ok_a, ok_b = self._plausible(target, a), self._plausible(target, b)
        if ok_b and not ok_a or (ok_a == ok_b and self.rng.random() < 0.5):
            a, b = b, a
        d_first = yield from self._visit_candidate(target, a, gap, last=False)
        chosen = a
        if d_first is None or d_first > gap / 2.0:  # the wrong candidate (paper Fig. 4)
            self.counts["second_candidate"] += 1
            yield from self._refresh(target)
            if self.localized[target] and not np.isnan(self.belief[target, 0]):
                chosen = self.belief[target].copy()  # its own estimate beats candidate b
            else:
                chosen = b
            d_second = yield from self._visit_candidate(target, chosen, gap)
            if self._fix_failed(target, d_second, one, two):
                return (yield from self._search_here(target, d_second))
        yield from self._settle(target, chosen)
        return None

    def _fix_failed(self, target: int, d: float | None, one: tuple[float, float, float],
                    two: tuple[float, float, float]) -> bool:
        """Whether the two-beacon fix from waypoints ``one`` and ``two`` proved wrong: the
        target is still unlocalized and heard the drone's last beacon at the fix from
        farther than the sensor range (or not at all). The pair is then never used for
        this target again, and the fix is not believed: the target is searched afresh
        from where it answered (a fix from circles that miss each other lies on the
        waypoints' line, and beaconing there again and again only adds collinear
        beacons)."""
        if self.localized[target] or (d is not None and d <= self.drone.ground_sensor_range_m):
            return False
        self.failed_pairs.setdefault(target, set()).add((*one[:2], *two[:2]))
        return True

    def _search_here(self, target: int, d: float | None) -> Step:
        """After a failed fix: search ``target`` with WSA from here, where it reported
        ``d`` (m), so that it is still reached (and can be the next targets' parent);
        nothing if it did not answer at all (the final sweep searches it)."""
        if d is not None:
            yield from self._reach_from(target, self.drone.position, d)
        return None

    def _visit_candidate(self, target: int, point: np.ndarray, gap: float, *,
                         last: bool = True) -> Generator[Action, Observation, float | None]:
        """Fly to candidate ``point`` (m) and beacon; the target's measured distance (m) or
        None. Under the paper's policy one beacon at base range, repeated at higher power
        only for the ``last`` candidate: silence at the first one already says it is the
        wrong one."""
        yield from self.drone.move(point, target)
        if self.options.beacon_ranges == "ramp":
            return (yield from self._ask(target, 1.2 * gap))
        if last:
            return (yield from self._ask(target, 0.0))
        heard = yield from self.drone.beacon(self.drone.range_covering(0.0), target)
        return heard.distance_of(target)

    def _launch_ground_m(self, link: float) -> float:
        """Ground range (m) of a launch beacon towards a target ``link`` m from here: the
        base range (the sensor range) under the paper's policy, ``1.5 link + 1`` m under
        the ramp policy (never less than the sensor range either way)."""
        return 1.5 * link + 1.0 if self.options.beacon_ranges == "ramp" else 0.0

    def _ask(self, target: int | None, ground_m: float, *, probe: bool = False) -> Generator[
            Action, Observation, float | None]:
        """Beacon covering ``ground_m`` (m; at least the sensor range), doubling the range
        while ``target`` (None: anyone) does not hear
        (:meth:`~sedmag.planners.base.DroneControl.ask`). Returns the target's (or the
        nearest hearer's) measured distance, m, or None."""
        _, d = yield from self.drone.ask(target, self.drone.range_covering(ground_m),
                                         probe=probe, factor=self._repeat_factor())
        return d

    def _repeat_factor(self) -> float:
        """Range multiplier of a repeat after silence: double under the ramp policy; under
        the paper's, ``repeat_sigmas`` shadowing sigmas more power (at least 5 % more
        range), enough to reach a sensor that the base range just missed."""
        if self.options.beacon_ranges == "ramp":
            return 2.0
        radio = self.drone.brief.radio
        step_db = self.options.repeat_sigmas * radio.sigma_db
        return max(1.05, 10.0 ** (step_db / (10.0 * radio.exponent)))

    def _settle(self, target: int, at: np.ndarray) -> Step:
        """Take the target's own estimate if it localized, else the point ``at`` (m)."""
        yield from self._refresh(target)
        if not self.localized[target] or np.isnan(self.belief[target, 0]):
            self.belief[target] = at
        self._anchor(target)
        self.searched[target] = True
        return None
