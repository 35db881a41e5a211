"""The score of a mission: its end state turned into a :class:`~sedmag.world.results.MissionResult`
(location errors against the truth, the Cramer-Rao bound, both energy models per
drone, the fault facts, the scenario's summary).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix

from sedmag.core.config import DroneConfig, LocalizationConfig, Scenario
from sedmag.field.deployment import Deployment
from sedmag.field.regions import vertices
from sedmag.physics.energy import leg_lengths, paper_energy_j, rotary_wing_energy_j
from sedmag.protocol import (
    MissionBrief,
    Planner,
)
from sedmag.world.flight import DroneState, energy_spent_j
from sedmag.world.oracle import oracle_path
from sedmag.world.results import DroneStats, MissionResult, TraceRow, summarize_errors
from sedmag.world.truth import World


def mission_result(scenario: Scenario, planner: Planner, seed: int, world: World,
            deployment: Deployment, briefs: list[MissionBrief], drones: list[DroneState],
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
    wall_s = time.perf_counter() - wall0  # the yardsticks are not the mission's
    truth = deployment.positions[live]
    starts = tuple(b.start for b in briefs)
    r = scenario.radio.sensor_range_m
    oracle_m = None
    if scenario.oracle and truth.size:
        oracle_m = oracle_path(truth, starts, r, min_beacons=scenario.localization.min_beacons,
                               seed=seed).length_m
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
        sectors=tuple(b.sector for b in briefs), crlb_m=bound, faults=fault_facts,
        path_oracle_m=oracle_m, bound_region=deployment.region, starts=starts,
        live=live.copy(), fixes_rejected=world.fixes_rejected,
        fence=None if scenario.fence_margin_m is None else {
            "margin_m": scenario.fence_margin_m,
            "clipped_moves": sum(d.fence_clips for d in drones),
            "segments_outside": sum(d.fence_cuts for d in drones)})


def _components(links: csr_matrix, keep: np.ndarray) -> int:
    """Connected components of the graph ``links`` restricted to ``keep``."""
    from scipy.sparse.csgraph import connected_components

    idx = np.flatnonzero(keep)
    return int(connected_components(links[idx][:, idx], directed=False)[0])


def _fault_facts(scenario: Scenario, world: World, deployment: Deployment,
                 briefs: list[MissionBrief], drones: list[DroneState],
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
        spent = energy_spent_j(d, cfg)
        per_drone.append({
            "ended": d.ended or "flying", "ended_at_s": d.ended_at_s,
            "distance_from_start_m": math.dist(d.position, b.start),
            "energy_paper_j": spent,
            "battery_left_j": None if scenario.battery_j is None
            else scenario.battery_j - spent})
    return {
        "beacon_loss": scenario.beacon_loss,
        "dead_sensors_fraction": scenario.dead_sensors,
        "drone_failure": _failure_json(scenario.drone_failure),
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


def _drone_stats(d: DroneState, index: int, trace: list[TraceRow], cfg: DroneConfig,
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
        "channel": scenario.radio.channel,
        "a2g_environment": scenario.radio.a2g_environment
        if scenario.radio.channel == "a2g" else None,
        "min_beacons": scenario.localization.min_beacons,
        "energy_model": scenario.drone.energy_model,
        "beacon_hover_s": scenario.drone.hover_s,
        "gnss_sigma_m": scenario.drone.gnss_sigma_m,
        **({} if scenario.origin is None else {"origin": list(scenario.origin)}),
        # only when not the default, so metrics of default missions keep their keys
        **({} if scenario.localization.fix_test == LocalizationConfig.fix_test
           else {"fix_test": scenario.localization.fix_test}),
    }


def _failure_json(failure: Any) -> Any:
    """``[drone, time]`` for one failure (as before several were possible), a list of
    those for several, ``None`` for none."""
    if failure is None:
        return None
    if isinstance(failure[0], tuple):
        return [list(p) for p in failure]
    return list(failure)
