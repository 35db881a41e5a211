"""One episode of :mod:`sedmag.env` on the simulator: the truth side of the environments.

An :class:`Episode` is a mission flown by an outside agent instead of a planner's
generator. It is built exactly as :func:`~sedmag.world.mission.run_mission` builds a
mission (the same ``SeedSequence(seed).spawn(4)`` split into the deployment's, the
radio's, the planners' and the faults' streams, the same :class:`~sedmag.world.truth.World`,
the same briefs and drone states) and each step executes protocol actions with the
simulator's own :func:`~sedmag.world.flight.execute`: a ``MoveTo``, a ``Beacon`` and a
``RequestEstimates`` of the hearers that are localized. So an episode and a
:func:`run_mission` of a planner that yields the same actions have the same metrics
(tested).

What reaches the agent is built by :class:`~sedmag.env.view.TeamView` from the
protocol's observations alone; the truth is read here only for the end-of-episode error
penalty and for :meth:`Episode.result` (the score), as :mod:`sedmag.world.score` reads it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import shapely
from shapely.ops import nearest_points

from sedmag.core.config import DEFAULT_REGION, Scenario
from sedmag.core.errors import ConfigError, ConfigTypeError, PlannerError
from sedmag.core.validation import Interval, Limit, OneOf, check_fields, check_seed
from sedmag.env.view import TeamView
from sedmag.field.build import build_deployment
from sedmag.field.deployment import Deployment
from sedmag.field.regions import make_region
from sedmag.physics.radio import ground_to_slant
from sedmag.protocol import (
    Beacon,
    BeaconHeard,
    Estimates,
    MissionBrief,
    MoveTo,
    PlanGenerator,
    RequestEstimates,
)
from sedmag.world.faults import draw_faults, faults_enabled
from sedmag.world.flight import DroneState, affordable, energy_spent_j, execute, fly_home
from sedmag.world.mission import mission_briefs  # the mission loop's own briefs
from sedmag.world.results import MissionResult, TraceRow
from sedmag.world.score import mission_result
from sedmag.world.truth import World

__all__ = ["MOVE_MODES", "EnvOptions", "Episode", "Field", "RewardConfig", "StepOutcome"]

MOVE_MODES = ("target", "displacement")


@dataclass(frozen=True)
class RewardConfig:
    """The reward of one step (all weights >= 0; docs/rl.md).

    ``- energy_per_j * (energy spent this step, J, paper eq. 13)
    + localized * (sensors newly localized this step)``, and on the episode's last step
    ``- error_per_m * (RMSE of the localized sensors' estimates, m)
    - unlocalized * (live sensors not localized)``. The RMSE is computed by the
    simulator from the true positions, as the score is; only the scalar crosses.
    """

    energy_per_j: float = 1.0
    localized: float = 1.0
    error_per_m: float = 1.0
    unlocalized: float = 0.0

    limits: ClassVar[dict[str, Limit]] = {
        k: Interval(0, None) for k in ("energy_per_j", "localized", "error_per_m",
                                       "unlocalized")}

    def __post_init__(self) -> None:
        check_fields(self, owner="RewardConfig")


@dataclass(frozen=True)
class EnvOptions:
    """The environments' options (docs/rl.md).

    move : ``"target"`` (the action's x, y in [-1, 1] map to the region's bounding box)
        or ``"displacement"`` (they scale ``max_step_m``, from where the drone is).
    max_step_m : the largest displacement per axis, m (None: the sensor range).
    max_steps : the step budget (truncation; None: 10 per sensor slot).
    max_energy_j : each drone's energy budget, J (truncation; None: none). The
        scenario's ``battery_j`` is a different thing: running out ends the episode.
    slots : per-sensor observation slots (None: the field's sensor count).
    """

    move: str = "target"
    max_step_m: float | None = None
    max_steps: int | None = None
    max_energy_j: float | None = None
    slots: int | None = None

    limits: ClassVar[dict[str, Limit]] = {
        "move": OneOf(MOVE_MODES),
        "max_step_m": Interval(0, None, closed="neither", unit="m"),
        "max_steps": Interval(1, 10_000_000),
        "max_energy_j": Interval(0, None, closed="neither", unit="J"),
        "slots": Interval(1, 10_000_000),
    }

    def __post_init__(self) -> None:
        check_fields(self, owner="sedmag.env")


class Field:
    """What the environment's spaces are made of, fixed before any episode: the sensor
    slots, the region, the beacon ranges (public facts, as a brief's)."""

    def __init__(self, scenario: Scenario, deployment: Deployment | None,
                 options: EnvOptions) -> None:
        if not isinstance(scenario, Scenario):
            raise ConfigTypeError(f"scenario={scenario!r}: must be a sedmag.Scenario")
        if deployment is not None and not isinstance(deployment, Deployment):
            raise ConfigTypeError(f"deployment={deployment!r}: must be a "
                                  f"sedmag.field.deployment.Deployment")
        if scenario.drone_failure is not None:
            raise ConfigError("sedmag.env does not model drone_failure; the other faults "
                              "(beacon_loss, dead_sensors, battery_j) are supported")
        self.scenario, self.deployment, self.options = scenario, deployment, options
        if deployment is not None:
            count, region = deployment.size, deployment.region
        elif scenario.deployment_file is not None:  # a file: its size and padded region
            loaded = build_deployment(scenario, np.random.default_rng(0))
            count, region = loaded.size, loaded.region
        else:
            region = make_region(scenario.region or DEFAULT_REGION)
            count = scenario.sensors if scenario.density_per_m2 is None \
                else max(1, round(scenario.density_per_m2 * region.area))
        self.sensors = count
        self.slots = options.slots if options.slots is not None else count
        if self.slots < count:
            raise ConfigError(f"slots={self.slots} is below the field's {count} sensors")
        self.region = region
        shapely.prepare(region)
        minx, miny, maxx, maxy = (float(v) for v in region.bounds)
        self.bounds = (minx, miny, maxx, maxy)
        self.max_steps = options.max_steps if options.max_steps is not None else 10 * self.slots
        self.max_step_m = options.max_step_m if options.max_step_m is not None \
            else scenario.radio.sensor_range_m
        self.max_range_m = scenario.drone_max_range_m
        self.base_range_m = min(float(ground_to_slant(scenario.radio.sensor_range_m,
                                                      scenario.drone.altitude_m)),
                                self.max_range_m)

    def decode(self, action: np.ndarray, position: tuple[float, float]
               ) -> tuple[tuple[float, float], float]:
        """The point (m, inside the region) and the beacon's slant range (m) of one
        action ``(x, y, r)`` in [-1, 1]^3 (clipped there first)."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (3,) or not np.all(np.isfinite(a)):
            raise PlannerError(f"action {action!r}: must be 3 finite numbers in [-1, 1]")
        a = np.clip(a, -1.0, 1.0)
        minx, miny, maxx, maxy = self.bounds
        if self.options.move == "target":
            x = minx + (a[0] + 1.0) / 2.0 * (maxx - minx)
            y = miny + (a[1] + 1.0) / 2.0 * (maxy - miny)
        else:
            x = position[0] + a[0] * self.max_step_m
            y = position[1] + a[1] * self.max_step_m
        point = shapely.Point(x, y)
        if not self.region.covers(point):  # the nearest point of the region
            point = nearest_points(self.region, point)[0]
            x, y = point.x, point.y
        span = self.max_range_m - self.base_range_m
        return (float(x), float(y)), float(self.base_range_m + (a[2] + 1.0) / 2.0 * span)


@dataclass(frozen=True)
class StepOutcome:
    """What one drone's step did: the beacon's replies (None if the battery refused
    it), sensors newly localized, energy spent (J), whether the drone's mission ended
    (battery: it flew home)."""

    heard: BeaconHeard | None
    newly_localized: int
    energy_j: float
    battery_out: bool


@dataclass(frozen=True)
class _Agent:
    """The planner's name in the result of an episode flown by an agent."""

    name: str = "rl-agent"

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        raise NotImplementedError("an environment's drones are flown by its agent")


class Episode:
    """One mission on the simulator, stepped by an agent (module docstring)."""

    def __init__(self, field: Field, seed: int) -> None:
        self.field = field
        scenario = field.scenario
        self.seed = check_seed(seed)
        self.wall0 = time.perf_counter()
        deploy_seq, radio_seq, _planner_seq, fault_seq = np.random.SeedSequence(seed).spawn(4)
        deployment = field.deployment if field.deployment is not None \
            else build_deployment(scenario, np.random.default_rng(deploy_seq))
        if deployment.size != field.sensors:
            raise ConfigError(f"the field has {deployment.size} sensors, the environment's "
                              f"spaces were made for {field.sensors}")
        self._deployment = deployment
        faults = draw_faults(scenario, deployment.size, fault_seq) \
            if faults_enabled(scenario) else None
        self._world = World(deployment, scenario, np.random.default_rng(radio_seq), faults)
        self.briefs = mission_briefs(scenario, deployment.region)
        self.drones = [DroneState(b.start) for b in self.briefs]
        self._trace = [TraceRow(i, 0, *b.start, "move", None) for i, b in enumerate(self.briefs)]
        self.tables = self._world.hello()
        self.view = TeamView(self.tables, field.slots, field.bounds)
        self.last_heard: list[BeaconHeard | None] = [None] * len(self.briefs)
        self.steps = 0
        self.finished = False

    def energy_j(self, i: int) -> float:
        """Energy drone ``i`` has spent, J (paper eq. 13)."""
        return energy_spent_j(self.drones[i], self.field.scenario.drone)

    def _do(self, i: int, action: Any) -> Any:
        return execute(self._world, self.drones[i], i, action, self.field.scenario,
                       self._trace, self._deployment.ids)

    def step(self, i: int, action: np.ndarray) -> StepOutcome:
        """Drone ``i`` moves to the action's point and beacons there; the hearers that
        are localized report their estimates."""
        drone, scenario = self.drones[i], self.field.scenario
        if drone.ended is not None:
            raise PlannerError(f"drone {i}'s mission has ended ({drone.ended})")
        (x, y), range_m = self.field.decode(action, drone.position)
        e0, known0 = self.energy_j(i), self.view.localized_count
        moves: list[Any] = [] if (x, y) == drone.position else [MoveTo(x, y)]
        heard: BeaconHeard | None = None
        for act in (*moves, Beacon(range_m)):
            if scenario.battery_j is not None and not affordable(
                    drone, act, self.briefs[i].start, scenario.drone, scenario.battery_j):
                self._end(i, "battery")  # the autopilot refuses it and flies home
                break
            obs = self._do(i, act)
            if isinstance(obs, BeaconHeard):
                heard = obs
        if heard is not None:
            ask = self.view.beacon(heard)
            if ask.size:
                report = self._do(i, RequestEstimates(tuple(int(k) for k in ask)))
                assert isinstance(report, Estimates)
                self.view.report(report)
        self.last_heard[i] = heard
        return StepOutcome(heard, self.view.localized_count - known0, self.energy_j(i) - e0,
                           drone.ended == "battery")

    def retire(self, i: int) -> float:
        """Drone ``i``'s mission ends before the episode's (its energy budget is spent):
        with a battery it flies home. Returns the energy of that flight, J."""
        e0 = self.energy_j(i)
        if self.drones[i].ended is None:
            self._end(i, "done")
        return self.energy_j(i) - e0

    def _end(self, i: int, reason: str) -> None:
        drone = self.drones[i]
        drone.ended, drone.ended_at_s = reason, drone.clock_s
        if self.field.scenario.battery_j is not None:  # land where it took off
            fly_home(drone, i, self.briefs[i].start, self.field.scenario.drone, self._trace)

    @property
    def all_localized(self) -> bool:
        """Whether every sensor has reported being localized (what the drones know)."""
        return self.view.localized_count == self.view.size

    def finish(self, reward: RewardConfig) -> tuple[float, list[float]]:
        """End the episode: the drones still flying end their missions (with a battery,
        they fly home: the energy of each, J, is returned), and the end-of-episode
        penalty is computed on the truth side. Returns ``(penalty, energies)``."""
        energies = [self.retire(i) for i in range(len(self.drones))]
        self.finished = True
        world = self._world
        loc = world.localized
        penalty = 0.0
        if reward.error_per_m and loc.any():
            est = world.estimates(np.flatnonzero(loc))
            err = np.linalg.norm(est - self._deployment.positions[loc], axis=1)
            penalty += reward.error_per_m * math.sqrt(float(np.mean(err * err)))
        if reward.unlocalized:
            live = np.ones(world.size, dtype=bool) if world.faults is None else ~world.faults.dead
            penalty += reward.unlocalized * int(np.count_nonzero(live & ~loc))
        return penalty, energies

    def result(self, name: str = "rl-agent") -> MissionResult:
        """The episode scored as a mission (the simulator's truth side: for the
        experimenter, not for the agent)."""
        return mission_result(self.field.scenario, _Agent(name), self.seed, self._world,
                              self._deployment, self.briefs, self.drones, self._trace,
                              [{} for _ in self.drones], 0.0, self.wall0)
