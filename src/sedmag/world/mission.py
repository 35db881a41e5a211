"""The mission loop: :func:`run_mission`, the front door of the simulator.

:class:`~sedmag.world.truth.World` is the physical side (the truth, receptions, the
sensors' fixes); :mod:`~sedmag.world.flight` executes each action and keeps each drone's
battery and failure rules; :mod:`~sedmag.world.station` is the drones' message board;
:mod:`~sedmag.world.score` turns the end state into a
:class:`~sedmag.world.results.MissionResult`.
:func:`run_mission` is the front door: it builds a world, gives every drone's planner a
:class:`~sedmag.protocol.MissionBrief`, and steps the drones in time order (the drone
whose clock is earliest acts next, SimPy-style), so several drones interleave exactly as
they would in the air. Planners receive only :mod:`sedmag.protocol` observations.

Randomness: one seed -> ``numpy.random.SeedSequence(seed).spawn(4)``: the deployment,
the radio (Hello links, then every beacon in mission order), the planners (one child
per drone) and the faults (:mod:`sedmag.world.faults`; unused when none is on, so the first
three streams are the same with and without faults). No global random state is touched.

Faults (:mod:`sedmag.world.faults`) are applied here: the :class:`World` drops dead sensors
and lost receptions, :func:`run_mission` stops a failing drone, and each drone's
autopilot keeps it within its battery and flies it home.
"""

from __future__ import annotations

import heapq
import logging
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import shapely

from sedmag.core.config import Scenario
from sedmag.core.errors import ConfigTypeError, ProtocolViolation
from sedmag.core.validation import check_planner_object, check_seed
from sedmag.field.build import build_deployment
from sedmag.field.deployment import Deployment
from sedmag.field.regions import equal_area_sectors, vertices
from sedmag.protocol import (
    Gather,
    MissionBrief,
    Observation,
    Planner,
    Post,
)
from sedmag.world.faults import HEARTBEAT_TIMEOUT_S, draw_faults, faults_enabled
from sedmag.world.flight import (
    DroneState,
    Fence,
    affordable,
    execute,
    fails_during,
    fly_home,
    hover,
    keep_inside,
)
from sedmag.world.results import MissionResult, TraceRow
from sedmag.world.score import mission_result
from sedmag.world.station import GroundStation
from sedmag.world.truth import World

__all__ = ["run_mission", "mission_briefs"]


log = logging.getLogger(__name__)


def mission_briefs(scenario: Scenario, region: shapely.Polygon) -> list[MissionBrief]:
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
    MissionResult, whose :meth:`~sedmag.world.results.MissionResult.metrics` is the metrics JSON.

    Raises
    ------
    DeploymentError, ConfigError : for an unusable scenario, or arguments of the wrong
        type or value (``seed=None`` or ``-1``, a planner given by name, ...).
    ProtocolViolation : (a :class:`~sedmag.core.errors.PlannerError`) if the planner breaks
        the rules (unknown action, a non-finite move, range beyond the drone's power, no
        end): a bug in the planner.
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
    briefs = mission_briefs(scenario, deployment.region)
    fence = Fence.around(deployment.region, scenario.fence_margin_m)
    planner_rngs = [np.random.default_rng(s) for s in planner_seq.spawn(len(briefs))]
    drones = [DroneState(b.start) for b in briefs]
    trace: list[TraceRow] = [TraceRow(i, 0, *b.start, "move", None) for i, b in enumerate(briefs)]
    gens = [planner.plan(b, r) for b, r in zip(briefs, planner_rngs, strict=True)]
    pending: list[Observation | None] = [None] * len(gens)
    info: list[dict[str, Any]] = [{} for _ in gens]
    limit = max_actions if max_actions is not None else 200 * world.size + 10_000
    ids = deployment.ids
    heap = [(0.0, i) for i in range(len(gens))]
    station = GroundStation()
    fail_at = scenario.drone_failures  # drone -> the mission time it fails, s
    planning_s, actions = 0.0, 0
    reported = -1

    def end(i: int, reason: str) -> None:
        """Drone ``i``'s mission ends; a failed or retired drone is declared lost."""
        gens[i].close()
        drones[i].ended, drones[i].ended_at_s = reason, drones[i].clock_s
        if reason == "failed":
            log.info("fault: drone %d failed at %.1f s; the ground station hands its sensors "
                     "to the others", i, drones[i].clock_s)
            station.lose(i, fail_at[i] + HEARTBEAT_TIMEOUT_S)
        elif reason == "battery":
            log.info("fault: drone %d is flying home at %.1f s: its battery would not last "
                     "the next action", i, drones[i].clock_s)
            station.lose(i, drones[i].clock_s)

    def fail_waiting(j: int) -> None:
        """Drone ``j``, hovering for a ground-station message, fails there."""
        del station.waiting[j]
        hover(drones[j], fail_at[j] - drones[j].clock_s)
        end(j, "failed")
        release()

    def release() -> None:
        freed = station.released()
        while freed:
            for j, at, gather in freed:
                if j in fail_at and at > fail_at[j]:  # it fails while it hovers
                    hover(drones[j], fail_at[j] - drones[j].clock_s)
                    end(j, "failed")  # may complete others' gathers: look again
                    continue
                hover(drones[j], at - drones[j].clock_s)
                pending[j] = station.mailbox(gather.topic, gather.count, drones[j].clock_s)
                heapq.heappush(heap, (drones[j].clock_s, j))
            freed = station.released()

    while heap or station.waiting:
        if not heap:
            waiting = [j for j in station.waiting if j in fail_at]
            if waiting:  # nobody else can move: the first to fail fails waiting
                fail_waiting(min(waiting, key=lambda j: (fail_at[j], j)))
                continue
            raise ProtocolViolation(f"planner {planner.name!r}: drones {sorted(station.waiting)} "
                                    f"wait for ground-station messages that never come")
        _, i = heapq.heappop(heap)
        for j in sorted((j for j in station.waiting
                         if j in fail_at and drones[i].clock_s >= fail_at[j]),
                        key=lambda j: (fail_at[j], j)):
            # mission time has passed the failure of a drone hovering at the station
            if j in station.waiting:
                fail_waiting(j)
        if i in fail_at and drones[i].clock_s >= fail_at[i]:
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
                fly_home(drones[i], i, briefs[i].start, scenario.drone, trace)
            station.finish(i, drones[i].clock_s)
            release()
            continue
        planning_s += time.perf_counter() - t0
        actions += 1
        if fence is not None:
            action = keep_inside(action, fence, drones[i])
        if actions > limit:
            raise ProtocolViolation(f"planner {planner.name!r} did not finish within {limit} "
                                    f"actions (the simulator's bound: 200 per sensor + 10000)")
        if isinstance(action, Gather):
            if not (isinstance(action.count, int) and 1 <= action.count <= len(gens)):
                raise ProtocolViolation(f"Gather count {action.count!r} must be 1..{len(gens)}")
            station.waiting[i] = action
        elif isinstance(action, Post):
            station.post(i, drones[i].clock_s, action)
            pending[i] = station.mailbox(action.topic, None, drones[i].clock_s)
            heapq.heappush(heap, (drones[i].clock_s, i))
        elif i in fail_at and fails_during(drones[i], action, fail_at[i], scenario.drone,
                                            i, trace, ids):
            end(i, "failed")
        elif scenario.battery_j is not None and not affordable(
                drones[i], action, briefs[i].start, scenario.drone, scenario.battery_j):
            end(i, "battery")  # the autopilot refuses the action and flies home
            fly_home(drones[i], i, briefs[i].start, scenario.drone, trace)
        else:
            pending[i] = execute(world, drones[i], i, action, scenario, trace, ids)
            if progress is not None and world.localized_count != reported:
                reported = world.localized_count
                progress(reported, world.size)
            heapq.heappush(heap, (drones[i].clock_s, i))
        release()
    if progress is not None:
        progress(world.localized_count, world.size)
    return mission_result(scenario, planner, seed, world, deployment, briefs, drones, trace, info,
                   planning_s, wall0)
