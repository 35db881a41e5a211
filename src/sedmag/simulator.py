"""The simulator: it alone holds the truth, executes planners' actions, keeps the score.

:class:`World` is the physical side: true sensor positions (a grid over them for "who
can hear", :mod:`sedmag.physics.grid`), who hears which beacon, what each sensor measured, and
the sensors' own localization.
:func:`run_mission` is the front door: it builds a world, gives every drone's planner a
:class:`~sedmag.protocol.MissionBrief`, and steps the drones in time order (the drone
whose clock is earliest acts next, SimPy-style), so several drones interleave exactly as
they would in the air. Planners receive only :mod:`sedmag.protocol` observations.

Randomness: one seed -> ``numpy.random.SeedSequence(seed).spawn(4)``: the deployment,
the radio (Hello links, then every beacon in mission order), the planners (one child
per drone) and the faults (:mod:`sedmag.faults`; unused when none is on, so the first
three streams are the same with and without faults). No global random state is touched.

Faults (:mod:`sedmag.faults`) are applied here: the :class:`World` drops dead sensors
and lost receptions, :func:`run_mission` stops a failing drone, and each drone's
autopilot keeps it within its battery and flies it home.
"""

from __future__ import annotations

import copy
import heapq
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import shapely
from scipy.sparse import coo_matrix, csr_matrix, triu

from sedmag.core.config import DroneConfig, Scenario
from sedmag.core.errors import ConfigTypeError, PlannerError
from sedmag.core.validation import check_planner_object, check_seed
from sedmag.faults import HEARTBEAT_TIMEOUT_S, FaultState, draw_faults, faults_enabled
from sedmag.field.build import build_deployment
from sedmag.field.deployment import Deployment, unit_disk_graph
from sedmag.field.regions import equal_area_sectors, vertices
from sedmag.physics.energy import leg_lengths, paper_energy_j, rotary_wing_energy_j
from sedmag.physics.grid import BallGrid
from sedmag.physics.localization import can_localize_ragged, ragged_offsets, trilaterate_ragged
from sedmag.physics.radio import (
    candidate_range,
    ground_to_slant,
    hears,
    measure_distance,
    slant_to_ground,
)
from sedmag.protocol import (
    Arrived,
    Beacon,
    BeaconHeard,
    BeaconLists,
    Estimates,
    Gather,
    Hello,
    Mailbox,
    MissionBrief,
    MoveTo,
    NeighbourTables,
    Observation,
    Planner,
    Post,
    RequestBeacons,
    RequestEstimates,
)
from sedmag.results import DroneStats, MissionResult, TraceRow, summarize_errors

__all__ = ["RANGE_CLASSES", "World", "run_mission"]

#: Range classes of beacons, for the split of receptions in the metrics (World.beacon).
RANGE_CLASSES = ("base", "probe", "ramp")


class World:
    """True sensor field plus the sensors' radio and localization state.

    Parameters
    ----------
    deployment : true positions (never handed to a planner).
    scenario : radio, drone and localization parameters.
    rng : the radio's generator: Hello measurements are drawn here at construction,
        then one shadowing draw per (beacon, hearer) in mission order.
    faults : dead sensors and beacon loss (:mod:`sedmag.faults`); None: none.
    """

    def __init__(self, deployment: Deployment, scenario: Scenario,
                 rng: np.random.Generator, faults: FaultState | None = None) -> None:
        self._truth = deployment.positions
        self._grid = BallGrid(self._truth, scenario.radio.sensor_range_m)
        lo, hi = self._truth.min(axis=0), self._truth.max(axis=0)
        self._centre, self._half_diagonal = (lo + hi) / 2.0, float(np.hypot(*(hi - lo))) / 2.0
        self._scenario = scenario
        self._rng = rng
        self._h = scenario.drone.altitude_m
        n = deployment.size
        self.faults = faults
        self.true_links = unit_disk_graph(self._truth, scenario.radio.sensor_range_m)
        self._tables = NeighbourTables(deployment.ids.copy(), self._measure_links())
        # receptions, flat: the k-th holds waypoint _rx_w[k] (m), measured slant _rx_s[k]
        # (m) and the next reception of the same sensor, _rx_next[k] (-1: none); each
        # sensor's first and last are _rx_head / _rx_tail, its count _rx_per_sensor
        self._rx_w = np.empty((1024, 2))
        self._rx_s = np.empty(1024)
        self._rx_next = np.empty(1024, dtype=np.int64)
        self._rx_head = np.full(n, -1, dtype=np.int64)
        self._rx_tail = np.full(n, -1, dtype=np.int64)
        self._rx_per_sensor = np.zeros(n, dtype=np.int64)
        self._rx_count = 0
        self._reach_of: dict[float, float] = {}  # beacon range (m) -> ground reach (m)
        self.localized = np.zeros(n, dtype=bool)
        self.localized_count = 0  # kept with `localized`, for progress reports
        self._estimates = np.full((n, 2), np.nan)
        self._stale = np.zeros(n, dtype=bool)
        self._base_range_m = float(ground_to_slant(scenario.radio.sensor_range_m, self._h))
        self.received_by_range = dict.fromkeys(RANGE_CLASSES, 0)

    def _measure_links(self) -> csr_matrix:
        """Hello phase: each link's length from the mean of its two RSS estimates."""
        upper = triu(self.true_links, k=1).tocoo()
        radio = self._scenario.radio
        both = measure_distance(np.stack([upper.data, upper.data]), radio, self._rng)
        est = both.mean(axis=0)
        n = self.true_links.shape[0]
        if self.faults is not None and self.faults.dead.any():  # the dead send no Hello
            live = ~(self.faults.dead[upper.row] | self.faults.dead[upper.col])
            upper = coo_matrix((upper.data[live], (upper.row[live], upper.col[live])),
                               shape=upper.shape)
            est = est[live]
        m = coo_matrix((np.concatenate([est, est]),
                        (np.concatenate([upper.row, upper.col]),
                         np.concatenate([upper.col, upper.row]))), shape=(n, n))
        return m.tocsr()

    @property
    def size(self) -> int:
        """Number of sensors."""
        return int(self._truth.shape[0])

    def hello(self) -> NeighbourTables:
        """The neighbour tables (measured once, at construction)."""
        return self._tables

    def beacon(self, position: tuple[float, float], range_m: float, *,
               probe: bool = False) -> BeaconHeard:
        """Broadcast from ground point ``position`` (m) with slant range ``range_m`` (m).

        Its receptions are counted in :attr:`received_by_range` under its range class:
        ``probe`` for a WSA probe, else ``base`` up to the slant range covering the sensor
        range, else ``ramp`` (any wider beacon: a repeat after silence, a power ramp, a
        full-power search)."""
        radio = self._scenario.radio
        # every sensor lies within `farthest` of the beacon: a wider query finds no more
        farthest = math.dist(position, self._centre) + self._half_diagonal + 1.0
        ground = self._reach_of.get(range_m)
        if ground is None:  # a pure function of the range: computed once per range
            ground = float(slant_to_ground(candidate_range(range_m, radio), self._h))
            self._reach_of[range_m] = ground
        reach = min(ground, farthest)
        near = self._grid.query(position, reach)  # = cKDTree.query_ball_point, sorted
        true_slant = np.sqrt(((self._truth[near] - position) ** 2).sum(axis=1)
                             + self._h * self._h)
        measured = measure_distance(true_slant, radio, self._rng)
        heard = hears(measured, true_slant, range_m, radio)
        hearers, measured = near[heard], measured[heard]
        if self.faults is not None:
            keep = self.faults.filter_hearers(hearers)
            hearers, measured = hearers[keep], measured[keep]
        kind = "probe" if probe else (
            "base" if range_m <= self._base_range_m * (1 + 1e-9) else "ramp")
        self.received_by_range[kind] += int(hearers.shape[0])
        self._record(hearers, position, measured)
        newly = self._localize_ready(hearers)
        self._stale[hearers[self.localized[hearers]]] = True
        return BeaconHeard((float(position[0]), float(position[1])), hearers,
                           slant_to_ground(measured, self._h), newly)

    def _record(self, hearers: np.ndarray, position: tuple[float, float],
                measured: np.ndarray) -> None:
        k = hearers.shape[0]
        start, end = self._rx_count, self._rx_count + k
        if end > self._rx_s.shape[0]:
            cap = max(self._rx_s.shape[0] * 3 // 2, end)
            self._rx_w = np.resize(self._rx_w, (cap, 2))
            self._rx_s = np.resize(self._rx_s, cap)
            self._rx_next = np.resize(self._rx_next, cap)
        self._rx_w[start:end] = position
        self._rx_s[start:end] = measured
        self._rx_next[start:end] = -1
        rx = np.arange(start, end)
        last = self._rx_tail[hearers]  # hearers are distinct: one reception each
        more = last >= 0
        self._rx_next[last[more]] = rx[more]
        self._rx_head[hearers[~more]] = rx[~more]
        self._rx_tail[hearers] = rx
        self._rx_per_sensor[hearers] += 1
        self._rx_count = end

    def _gather(self, sensors: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ragged (offsets, waypoints, slant) of the beacons each of ``sensors`` holds,
        in the order received: sensor ``sensors[i]``'s rows are ``offsets[i]:offsets[i +
        1]`` (no padding)."""
        sensors = np.ascontiguousarray(sensors, dtype=np.int64)
        offsets = ragged_offsets(self._rx_per_sensor[sensors])
        rx = _walk_receptions(sensors, offsets, self._rx_head, self._rx_next)
        return offsets, self._rx_w[rx], self._rx_s[rx]

    def received(self) -> np.ndarray:
        """(N,) number of beacons each sensor has received."""
        return self._rx_per_sensor.copy()

    def _localize_ready(self, hearers: np.ndarray) -> np.ndarray:
        loc = self._scenario.localization
        counts = self._rx_per_sensor[hearers]
        ready = hearers[~self.localized[hearers] & (counts >= loc.min_beacons)]
        if ready.size == 0:
            return ready
        offsets, w, _ = self._gather(ready)
        newly = ready[can_localize_ragged(offsets, w, loc.min_beacons, loc.collinearity_tol_m)]
        self.localized[newly] = True
        self.localized_count += int(newly.size)
        return newly

    def estimates(self, sensors: np.ndarray) -> np.ndarray:
        """Current own estimates (m) of ``sensors`` (NaN where not localized), each solved
        from every beacon the sensor holds. Solved lazily: only when asked."""
        sensors = np.asarray(sensors, dtype=np.int64)
        todo = sensors[self._stale[sensors]]
        if todo.size:
            if todo.size > 1 and not bool(np.all(todo[1:] > todo[:-1])):
                todo = np.unique(todo)  # planners mostly ask sorted and distinct
            offsets, w, s = self._gather(todo)
            self._estimates[todo] = trilaterate_ragged(
                offsets, w, s, self._h, iterations=self._scenario.localization.solver_iterations)
            self._stale[todo] = False
        return self._estimates[sensors]

    def crlb(self, positions: np.ndarray) -> np.ndarray:
        """(N,) Cramer-Rao bound (m) of each sensor at ``positions``, from its beacons:
        :func:`~sedmag.physics.bounds.position_crlb_ragged`, with its per-sensor sums taken by a
        compiled walk along the reception chains (the same operations in the same
        order, so the same bits) instead of arrays over every reception (hundreds of MB
        at 100,000 sensors)."""
        radio = self._scenario.radio
        if radio.sigma_db == 0:
            return np.zeros(self.size)
        b = (10.0 * radio.exponent / (radio.sigma_db * math.log(10.0))) ** 2
        pos = np.ascontiguousarray(positions, dtype=np.float64)
        fxx, fxy, fyy = _fisher_sums(pos, self._rx_head, self._rx_next, self._rx_w, b,
                                     self._h * self._h)
        det = fxx * fyy - fxy * fxy
        ok = det > 1e-12 * np.maximum(fxx * fyy, 1e-300)
        return np.where(ok, np.sqrt((fxx + fyy) / np.where(ok, det, 1.0)), np.nan)

    def beacon_lists(self, indices: tuple[int, ...]) -> BeaconLists:
        """Answer a :class:`~sedmag.protocol.RequestBeacons`: each sensor's beacons as
        (x, y, measured ground distance) rows, m."""
        idx = self._known(indices)
        offsets, w, s = self._gather(idx)
        rows = np.column_stack([w, slant_to_ground(s, self._h)])
        return BeaconLists(idx, tuple(rows[offsets[i]:offsets[i + 1]].copy()
                                      for i in range(idx.shape[0])))

    def _known(self, indices: tuple[int, ...]) -> np.ndarray:
        idx = np.asarray(indices, dtype=np.int64)
        if idx.size and (idx.min() < 0 or idx.max() >= self.size):
            raise PlannerError(f"request names unknown sensor indices {indices}")
        return idx

    def report(self, indices: tuple[int, ...]) -> Estimates:
        """Answer a :class:`~sedmag.protocol.RequestEstimates`."""
        idx = self._known(indices)
        return Estimates(idx, self.localized[idx].copy(), self.estimates(idx).copy())


@numba.njit(cache=True, nogil=True)
def _walk_receptions(sensors: np.ndarray, offsets: np.ndarray, head: np.ndarray,
                     nxt: np.ndarray) -> np.ndarray:
    """Reception indices of each of ``sensors``, in the order received, concatenated
    (sensor ``i``'s at ``offsets[i]:offsets[i + 1]``): the walk along each sensor's
    chain ``head[s], nxt[head[s]], ...`` of :class:`World`'s flat reception arrays."""
    out = np.empty(offsets[-1], dtype=np.int64)
    for i in range(sensors.shape[0]):
        rx = head[sensors[i]]
        for k in range(offsets[i], offsets[i + 1]):
            out[k] = rx
            rx = nxt[rx]
    return out


@numba.njit(cache=True, nogil=True)
def _fisher_sums(positions: np.ndarray, head: np.ndarray, nxt: np.ndarray, w: np.ndarray,
                 b: float, h2: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per sensor, the Fisher sums ``(fxx, fxy, fyy)`` of
    :func:`~sedmag.physics.bounds.position_crlb_ragged` over its reception chain, in the order
    received (that function's ``bincount`` also adds each sensor's terms in that order,
    from 0)."""
    n = positions.shape[0]
    fxx = np.zeros(n)
    fxy = np.zeros(n)
    fyy = np.zeros(n)
    for i in range(n):
        rx = head[i]
        while rx >= 0:
            ux = positions[i, 0] - w[rx, 0]
            uy = positions[i, 1] - w[rx, 1]
            d2 = (ux * ux + uy * uy) + h2
            m = max(d2, 1e-12)
            wt = b / (m * m)
            fxx[i] += wt * (ux * ux)
            fxy[i] += wt * ux * uy
            fyy[i] += wt * (uy * uy)
            rx = nxt[rx]
    return fxx, fxy, fyy


@dataclass
class _Drone:
    """One drone's running totals (mutable: this is the simulation's state)."""

    position: tuple[float, float]
    path_m: float = 0.0
    beacons: int = 0
    clock_s: float = 0.0
    wait_s: float = 0.0
    step: int = 0
    ended: str | None = None  # None: flying; "done", "failed" or "battery"
    ended_at_s: float | None = None


class _GroundStation:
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


def _briefs(scenario: Scenario, region: shapely.Polygon) -> list[MissionBrief]:
    sectors = equal_area_sectors(region, scenario.drones) if scenario.drones > 1 else [region]
    out = []
    for i, sector in enumerate(sectors):
        c = sector.centroid if sector.contains(sector.centroid) else sector.point_on_surface()
        out.append(MissionBrief(
            drone=i, drone_count=scenario.drones, start=(float(c.x), float(c.y)),
            region=vertices(region), sector=vertices(sector),
            sensor_range_m=scenario.radio.sensor_range_m,
            max_range_m=scenario.drone_max_range_m, radio=scenario.radio,
            drone_config=scenario.drone, localization=scenario.localization))
    return out


def run_mission(scenario: Scenario, planner: Planner, *, seed: int,
                deployment: Deployment | None = None,
                max_actions: int | None = None,
                progress: Callable[[int, int], None] | None = None) -> MissionResult:
    """Run one mission and measure it.

    Parameters
    ----------
    scenario : the mission's configuration.
    planner : any :class:`~sedmag.protocol.Planner` (see :mod:`sedmag.planners`).
    seed : the one seed of every random draw (see module notes).
    deployment : use this field instead of building the scenario's (e.g. to compare
        planners on the same sensors); the seed's deployment stream is then unused.
    max_actions : safety limit on actions over all drones (default ``200 N + 10000``).
    progress : called as ``progress(localized, total)`` (sensors) after every action
        that changed the count, and once at the end; for a progress bar (the CLI's).

    Returns
    -------
    MissionResult, whose :meth:`~sedmag.results.MissionResult.metrics` is the metrics JSON.

    Raises
    ------
    DeploymentError, ConfigError : for an unusable scenario, or arguments of the wrong
        type or value (``seed=None`` or ``-1``, a planner given by name, ...).
    PlannerError : if the planner breaks the rules (unknown action, range beyond the
        drone's power, no end).
    """
    wall0 = time.perf_counter()
    if not isinstance(scenario, Scenario):
        raise ConfigTypeError(f"scenario={scenario!r}: must be a sedmag.Scenario")
    check_planner_object(planner)
    seed = check_seed(seed)
    deploy_seq, radio_seq, planner_seq, fault_seq = np.random.SeedSequence(seed).spawn(4)
    if deployment is None:
        deployment = build_deployment(scenario, np.random.default_rng(deploy_seq))
    faults = draw_faults(scenario, deployment.size, fault_seq) \
        if faults_enabled(scenario) else None
    world = World(deployment, scenario, np.random.default_rng(radio_seq), faults)
    briefs = _briefs(scenario, deployment.region)
    planner_rngs = [np.random.default_rng(s) for s in planner_seq.spawn(len(briefs))]
    drones = [_Drone(b.start) for b in briefs]
    trace: list[TraceRow] = [TraceRow(i, 0, *b.start, "move", None) for i, b in enumerate(briefs)]
    gens = [planner.plan(b, r) for b, r in zip(briefs, planner_rngs, strict=True)]
    pending: list[Observation | None] = [None] * len(gens)
    info: list[dict[str, Any]] = [{} for _ in gens]
    limit = max_actions if max_actions is not None else 200 * world.size + 10_000
    ids = deployment.ids
    heap = [(0.0, i) for i in range(len(gens))]
    station = _GroundStation()
    failing, fail_at = scenario.drone_failure or (-1, math.inf)
    planning_s, actions = 0.0, 0
    reported = -1

    def end(i: int, reason: str) -> None:
        """Drone ``i``'s mission ends; a failed or retired drone is declared lost."""
        gens[i].close()
        drones[i].ended, drones[i].ended_at_s = reason, drones[i].clock_s
        if reason == "failed":
            station.lose(i, fail_at + HEARTBEAT_TIMEOUT_S)
        elif reason == "battery":
            station.lose(i, drones[i].clock_s)

    def release() -> None:
        freed = station.released()
        while freed:
            for j, at, gather in freed:
                if j == failing and at > fail_at:  # it fails while it hovers
                    _hover(drones[j], fail_at - drones[j].clock_s)
                    end(j, "failed")  # may complete others' gathers: look again
                    continue
                _hover(drones[j], at - drones[j].clock_s)
                pending[j] = station.mailbox(gather.topic, gather.count, drones[j].clock_s)
                heapq.heappush(heap, (drones[j].clock_s, j))
            freed = station.released()

    while heap or station.waiting:
        if not heap:
            if failing in station.waiting:  # nobody else can move: it fails waiting
                del station.waiting[failing]
                _hover(drones[failing], fail_at - drones[failing].clock_s)
                end(failing, "failed")
                release()
                continue
            raise PlannerError(f"planner {planner.name!r}: drones {sorted(station.waiting)} "
                               f"wait for ground-station messages that never come")
        _, i = heapq.heappop(heap)
        if failing in station.waiting and drones[i].clock_s >= fail_at:
            # mission time has passed the failure of a drone hovering at the station
            del station.waiting[failing]
            _hover(drones[failing], fail_at - drones[failing].clock_s)
            end(failing, "failed")
            release()
        if i == failing and drones[i].clock_s >= fail_at:
            end(i, "failed")
            release()
            continue
        t0 = time.perf_counter()
        try:
            action = gens[i].send(pending[i])  # type: ignore[arg-type]  # None starts it
        except StopIteration as stop:
            planning_s += time.perf_counter() - t0
            info[i] = dict(stop.value or {})
            drones[i].ended, drones[i].ended_at_s = "done", drones[i].clock_s
            if scenario.battery_j is not None:  # land where it took off
                _fly_home(drones[i], i, briefs[i].start, scenario.drone, trace)
            station.finish(i, drones[i].clock_s)
            release()
            continue
        planning_s += time.perf_counter() - t0
        actions += 1
        if actions > limit:
            raise PlannerError(f"planner {planner.name!r} did not finish within {limit} actions "
                               f"(the simulator's bound: 200 per sensor + 10000)")
        if isinstance(action, Gather):
            if not (isinstance(action.count, int) and 1 <= action.count <= len(gens)):
                raise PlannerError(f"Gather count {action.count!r} must be 1..{len(gens)}")
            station.waiting[i] = action
        elif isinstance(action, Post):
            station.post(i, drones[i].clock_s, action)
            pending[i] = station.mailbox(action.topic, None, drones[i].clock_s)
            heapq.heappush(heap, (drones[i].clock_s, i))
        elif i == failing and _fails_during(drones[i], action, fail_at, scenario.drone,
                                            i, trace, ids):
            end(i, "failed")
        elif scenario.battery_j is not None and not _affordable(
                drones[i], action, briefs[i].start, scenario.drone, scenario.battery_j):
            end(i, "battery")  # the autopilot refuses the action and flies home
            _fly_home(drones[i], i, briefs[i].start, scenario.drone, trace)
        else:
            pending[i] = _execute(world, drones[i], i, action, scenario, trace, ids)
            if progress is not None and world.localized_count != reported:
                reported = world.localized_count
                progress(reported, world.size)
            heapq.heappush(heap, (drones[i].clock_s, i))
        release()
    if progress is not None:
        progress(world.localized_count, world.size)
    return _result(scenario, planner, seed, world, deployment, briefs, drones, trace, info,
                   planning_s, wall0)


def _hover(drone: _Drone, wait_s: float) -> None:
    """The drone hovers ``wait_s`` (s, clipped at 0) waiting for the ground station."""
    wait = max(wait_s, 0.0)
    drone.clock_s += wait
    drone.wait_s += wait


def _energy_j(drone: _Drone, cfg: DroneConfig) -> float:
    """Energy the drone has spent so far under the paper's model (eq. 13), J."""
    return paper_energy_j(drone.path_m, drone.beacons, move_energy_j_per_m=cfg.move_energy_j_per_m,
                          beacon_energy_j=cfg.beacon_energy_j)


def _affordable(drone: _Drone, action: Any, home: tuple[float, float], cfg: DroneConfig,
                budget_j: float) -> bool:
    """The autopilot's battery check (:mod:`sedmag.faults`): after ``action`` the drone
    could still fly straight home within ``budget_j`` (J). Only moves and beacons cost."""
    after = drone.position
    cost = 0.0
    if isinstance(action, MoveTo):
        if not (math.isfinite(action.x) and math.isfinite(action.y)):
            return True  # _execute refuses it with the planner's error
        after = (float(action.x), float(action.y))
        cost = math.dist(drone.position, after) * cfg.move_energy_j_per_m
    elif isinstance(action, Beacon):
        cost = cfg.beacon_energy_j
    else:
        return True
    need = _energy_j(drone, cfg) + cost + math.dist(after, home) * cfg.move_energy_j_per_m
    return need <= budget_j * (1 + 1e-12)


def _fly_home(drone: _Drone, index: int, home: tuple[float, float], cfg: DroneConfig,
              trace: list[TraceRow]) -> None:
    """Fly straight back to the take-off point ``home`` (m), traced as a move."""
    dist = math.dist(drone.position, home)
    if dist == 0.0:
        return
    drone.position = (float(home[0]), float(home[1]))
    drone.path_m += dist
    drone.clock_s += dist / cfg.speed_mps
    drone.step += 1
    trace.append(TraceRow(index, drone.step, *drone.position, "move", None))


def _fails_during(drone: _Drone, action: Any, fail_at: float, cfg: DroneConfig, index: int,
                  trace: list[TraceRow], ids: np.ndarray) -> bool:
    """Whether the failing drone stops during ``action``: a move is cut at the point
    reached at ``fail_at`` (s), a beacon that would end after it is not sent."""
    if isinstance(action, MoveTo) and math.isfinite(action.x) and math.isfinite(action.y):
        dist = math.hypot(action.x - drone.position[0], action.y - drone.position[1])
        if drone.clock_s + dist / cfg.speed_mps <= fail_at:
            return False
        done = max(fail_at - drone.clock_s, 0.0) * cfg.speed_mps
        f = done / dist
        x = drone.position[0] + f * (action.x - drone.position[0])
        y = drone.position[1] + f * (action.y - drone.position[1])
        drone.position = (float(x), float(y))
        drone.path_m += done
        drone.clock_s += done / cfg.speed_mps
        drone.step += 1
        trace.append(TraceRow(index, drone.step, *drone.position, "move",
                              _target_id(action.target, ids)))
        return True
    if isinstance(action, Beacon):
        return drone.clock_s + cfg.beacon_airtime_s > fail_at
    return False


def _execute(world: World, drone: _Drone, index: int, action: Any, scenario: Scenario,
             trace: list[TraceRow], ids: np.ndarray) -> Observation:
    cfg = scenario.drone
    if isinstance(action, MoveTo):
        if not (math.isfinite(action.x) and math.isfinite(action.y)):
            raise PlannerError(f"MoveTo to a non-finite point ({action.x}, {action.y})")
        dist = math.hypot(action.x - drone.position[0], action.y - drone.position[1])
        drone.position = (float(action.x), float(action.y))
        drone.path_m += dist
        drone.clock_s += dist / cfg.speed_mps
        drone.step += 1
        trace.append(TraceRow(index, drone.step, *drone.position, "move",
                              _target_id(action.target, ids)))
        return Arrived(drone.position)
    if isinstance(action, Beacon):
        limit = scenario.drone_max_range_m
        if not (0 < action.range_m <= limit * (1 + 1e-9)):
            raise PlannerError(f"beacon range {action.range_m} m is outside (0, {limit:.3f}] m")
        drone.beacons += 1
        drone.clock_s += cfg.beacon_airtime_s
        drone.step += 1
        trace.append(TraceRow(index, drone.step, *drone.position, "beacon",
                              _target_id(action.target, ids)))
        return world.beacon(drone.position, action.range_m, probe=bool(action.probe))
    if isinstance(action, Hello):
        return world.hello()
    if isinstance(action, RequestEstimates):
        return world.report(tuple(action.indices))
    if isinstance(action, RequestBeacons):
        return world.beacon_lists(tuple(action.indices))
    raise PlannerError(f"unknown action {action!r}; planners yield sedmag.protocol actions")


def _target_id(target: int | None, ids: np.ndarray) -> int | None:
    if target is None:
        return None
    if not 0 <= target < ids.shape[0]:
        raise PlannerError(f"action names unknown sensor index {target}")
    return int(ids[target])


def _result(scenario: Scenario, planner: Planner, seed: int, world: World,
            deployment: Deployment, briefs: list[MissionBrief], drones: list[_Drone],
            trace: list[TraceRow],
            info: list[dict[str, Any]], planning_s: float, wall0: float) -> MissionResult:
    """The mission's result; its wall time runs from ``wall0`` (``time.perf_counter()``
    at the mission's start) to after the final localization and the CRLB."""
    cfg = scenario.drone
    n = world.size
    estimates = world.estimates(np.arange(n))
    errors = np.linalg.norm(estimates - deployment.positions, axis=1)
    rmse, mean_err, max_err = summarize_errors(errors)
    bound = world.crlb(deployment.positions)
    per_drone = tuple(_drone_stats(d, i, trace, cfg, facts)
                      for i, (d, facts) in enumerate(zip(drones, info, strict=True)))
    live = np.ones(n, dtype=bool) if world.faults is None else ~world.faults.dead
    localized_ratio = float(world.localized[live].mean())
    received = world.received()
    planner_info: dict[str, Any] = info[0] if len(info) == 1 else {"drones": info}
    fault_facts = None if world.faults is None else _fault_facts(
        scenario, world, deployment, briefs, drones, received)
    wall_s = time.perf_counter() - wall0
    return MissionResult(
        planner=planner.name, sensors=n, drones=len(drones), seed=seed,
        localized_ratio=localized_ratio, failure_ratio=1.0 - localized_ratio,
        rmse_m=rmse, mean_error_m=mean_err, max_error_m=max_err,
        crlb_rmse_m=summarize_errors(bound[world.localized])[0],
        beacons_per_sensor=float(received[live].mean()),
        beacons_per_sensor_by_range={k: v / int(live.sum())
                                     for k, v in world.received_by_range.items()},
        beacon_points=sum(d.beacon_points for d in per_drone),
        path_length_m=sum(d.path_length_m for d in per_drone),
        energy_j=sum(d.energy_j for d in per_drone),
        latency_s=max(d.latency_s for d in per_drone),
        planning_time_s=planning_s, wall_time_s=wall_s, per_drone=per_drone,
        scenario=_scenario_summary(scenario, deployment), planner_info=planner_info,
        ids=deployment.ids, true_positions=deployment.positions, estimates=estimates,
        localized=world.localized.copy(), beacons_received=received,
        links=world.true_links, region=vertices(deployment.region), trace=tuple(trace),
        sectors=tuple(b.sector for b in briefs), crlb_m=bound, faults=fault_facts)


def _components(links: csr_matrix, keep: np.ndarray) -> int:
    """Connected components of the graph ``links`` restricted to ``keep``."""
    from scipy.sparse.csgraph import connected_components

    idx = np.flatnonzero(keep)
    return int(connected_components(links[idx][:, idx], directed=False)[0])


def _fault_facts(scenario: Scenario, world: World, deployment: Deployment,
                 briefs: list[MissionBrief], drones: list[_Drone],
                 received: np.ndarray) -> dict[str, Any]:
    """The metrics' ``faults`` object (docs/faults.md): the settings, what they did,
    and what was left."""
    assert world.faults is not None
    dead = world.faults.dead
    ids = deployment.ids
    remaining = ~dead & ~world.localized
    cfg = scenario.drone
    per_drone = []
    for d, b in zip(drones, briefs, strict=True):
        spent = _energy_j(d, cfg)
        per_drone.append({
            "ended": d.ended or "flying", "ended_at_s": d.ended_at_s,
            "distance_from_start_m": math.dist(d.position, b.start),
            "energy_paper_j": spent,
            "battery_left_j": None if scenario.battery_j is None
            else scenario.battery_j - spent})
    return {
        "beacon_loss": scenario.beacon_loss,
        "dead_sensors_fraction": scenario.dead_sensors,
        "drone_failure": None if scenario.drone_failure is None
        else list(scenario.drone_failure),
        "battery_j": scenario.battery_j,
        "receptions_lost": world.faults.receptions_lost,
        "receptions": int(received.sum()),
        "dead_sensors": int(dead.sum()),
        "dead_ids": [int(x) for x in ids[dead]],
        "live_sensors": int((~dead).sum()),
        "live_components": _components(world.true_links, ~dead),
        "sensors_remaining": int(remaining.sum()),
        "remaining_ids": [int(x) for x in ids[remaining]],
        "drones_failed": [i for i, d in enumerate(drones) if d.ended == "failed"],
        "drones_out_of_battery": [i for i, d in enumerate(drones) if d.ended == "battery"],
        "per_drone": per_drone,
    }


def _drone_stats(d: _Drone, index: int, trace: list[TraceRow], cfg: DroneConfig,
                 facts: dict[str, Any]) -> DroneStats:
    """One drone's totals; both energy models (:mod:`sedmag.physics.energy`) from its trace. A
    drone waiting at the ground station hovers: that time is in its latency and, in the
    rotary-wing model, costs hover power (the paper's model charges no time)."""
    paper = paper_energy_j(d.path_m, d.beacons, move_energy_j_per_m=cfg.move_energy_j_per_m,
                           beacon_energy_j=cfg.beacon_energy_j)
    legs = leg_lengths(np.array([(r.x, r.y) for r in trace if r.drone == index]))
    rotary = rotary_wing_energy_j(legs, d.beacons, speed_mps=cfg.speed_mps,
                                  hover_s=cfg.hover_s, model=cfg.rotary_wing) \
        + d.wait_s * cfg.rotary_wing.hover_power_w
    assigned = facts.get("sensors_assigned")
    return DroneStats(path_length_m=d.path_m, beacon_points=d.beacons,
                      energy_j=rotary if cfg.energy_model == "rotary-wing" else paper,
                      latency_s=d.beacons * cfg.beacon_airtime_s + d.path_m / cfg.speed_mps
                      + d.wait_s,
                      energy_paper_j=paper, energy_rotary_wing_j=rotary, wait_s=d.wait_s,
                      sensors_assigned=int(assigned) if isinstance(assigned, (int, np.integer))
                      else None)


def _scenario_summary(scenario: Scenario, deployment: Deployment) -> dict[str, Any]:
    return {
        "deployment": scenario.deployment_file or scenario.layout,
        "region_area_m2": float(deployment.region.area),
        "density_per_m2": deployment.size / float(deployment.region.area),
        "sensor_range_m": scenario.radio.sensor_range_m,
        "altitude_m": scenario.drone.altitude_m,
        "speed_mps": scenario.drone.speed_mps,
        "beacon_airtime_s": scenario.drone.beacon_airtime_s,
        "sigma_db": scenario.radio.sigma_db,
        "reception": scenario.radio.reception,
        "min_beacons": scenario.localization.min_beacons,
        "energy_model": scenario.drone.energy_model,
        "beacon_hover_s": scenario.drone.hover_s,
        **({} if scenario.origin is None else {"origin": list(scenario.origin)}),
    }
