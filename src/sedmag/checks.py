"""Conformance check for planners, in the spirit of Gymnasium's ``check_env``.

:func:`check_planner` runs small missions and raises :class:`PlannerCheckError` unless

1. **the planner never reads the truth**: (a) no object reachable from what it was given
   (its brief and every observation) is a simulator object, or shares memory with or
   equals the true positions or an array derived from them alone (their coordinates,
   the true link lengths, the true distances from the start); and, when shadowing is on,
   no reported measurement (beacon distances, link lengths, estimates) equals the true
   value it measures; (b) *replay*: a fresh copy of the planner, in a **spawned** process
   that never held a world, fed the recorded observations with the same random stream,
   yields exactly the same actions. So its actions are a function of its observations
   and its seed alone; a planner that peeks at the truth (through the garbage collector,
   a module-level cache, anything of this process) diverges or fails there. The planner
   is serialized by value (cloudpickle) before the first mission, so a class defined in
   ``__main__`` (a notebook cell, a script without a main guard) is checked too, and
   what it gathered while flying is not in its copy;
2. **same seed, same result**: two runs give identical metrics, except wall times;
3. **metrics are consistent**: ``energy = e_tp L + e_b N_B`` and
   ``latency = N_B t_b + L / v + wait`` per drone (``wait``: hovering for other drones'
   ground-station messages), totals add up (latency is the maximum), and
   ratios lie in [0, 1];
4. **the trace matches the metrics**: each drone's path length and beacon count
   recomputed from the trace rows equal the reported ones.
"""

from __future__ import annotations

import copy
import logging
import math
import pickle
from collections.abc import Iterable
from dataclasses import dataclass, field, fields, is_dataclass
from typing import Any

import numpy as np

from sedmag.core.config import Scenario
from sedmag.core.errors import SedmagError
from sedmag.protocol import (
    BeaconHeard,
    Estimates,
    MissionBrief,
    NeighbourTables,
    Observation,
    PlanGenerator,
    Planner,
)
from sedmag.world.results import MissionResult

__all__ = ["PlannerCheckError", "check_planner", "check_result", "without_wall_times"]

log = logging.getLogger(__name__)

#: Types that hold the truth; none may be reachable from a planner's inputs.
_TRUTH_TYPE_NAMES = frozenset({"World", "Deployment", "cKDTree", "KDTree", "MissionResult"})


class PlannerCheckError(SedmagError, AssertionError):
    """A planner failed a conformance rule; the message says which and how."""


@dataclass
class _Recording:
    brief: MissionBrief
    rng_state: dict[str, Any]
    actions: list[Any] = field(default_factory=list)
    observations: list[Observation] = field(default_factory=list)
    stopped: bool = False  # the simulator ended it (a fault: failure or battery)


@dataclass(frozen=True)
class _Spy:
    """Wraps a planner and records, per drone, what went in and what came out."""

    inner: Planner
    recordings: list[_Recording]

    @property
    def name(self) -> str:
        return self.inner.name

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        rec = _Recording(brief, copy.deepcopy(dict(rng.bit_generator.state)))
        self.recordings.append(rec)
        gen = self.inner.plan(brief, rng)
        obs = None
        try:
            while True:
                action = gen.send(obs)  # type: ignore[arg-type]  # None starts it
                rec.actions.append(action)
                try:
                    obs = yield action
                except GeneratorExit:  # stopped by a fault: its last action is unanswered
                    rec.stopped = True
                    gen.close()
                    raise
                rec.observations.append(obs)
        except StopIteration as stop:
            return stop.value


def _reachable(roots: Iterable[Any], limit: int = 200_000) -> Iterable[Any]:
    """Objects reachable from ``roots`` through attributes and containers."""
    seen: set[int] = set()
    stack = list(roots)
    while stack and len(seen) < limit:
        obj = stack.pop()
        if id(obj) in seen or isinstance(obj, (str, bytes, int, float, bool, type(None))):
            continue
        seen.add(id(obj))
        yield obj
        if isinstance(obj, np.ndarray):
            if obj.base is not None:
                stack.append(obj.base)
            continue
        if isinstance(obj, dict):
            stack.extend(obj.keys())
            stack.extend(obj.values())
        elif isinstance(obj, (list, tuple, set, frozenset)):
            stack.extend(obj)
        elif is_dataclass(obj):
            stack.extend(getattr(obj, f.name) for f in fields(obj))
        elif hasattr(obj, "__dict__") and not isinstance(obj, type):
            stack.extend(vars(obj).values())
        if hasattr(obj, "data") and hasattr(obj, "indptr"):  # scipy sparse matrices
            stack.extend((obj.data, obj.indices, obj.indptr))


def _truth_catalogue(result: MissionResult, brief: MissionBrief) -> list[tuple[str, np.ndarray]]:
    """Arrays derived from the truth alone that no planner input may equal."""
    pos = result.true_positions
    return [
        ("the true positions", pos),
        ("the true x coordinates", pos[:, 0]),
        ("the true y coordinates", pos[:, 1]),
        ("the true link lengths", result.links.data),
        ("the true distances from the start",
         np.linalg.norm(pos - np.asarray(brief.start), axis=1)),
    ]


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.size > 0 and bool(
        np.allclose(a, b, rtol=1e-9, atol=1e-12, equal_nan=False))


def _check_measurements(obs: Observation, result: MissionResult, name: str) -> None:
    """Noisy observations must not equal the noise-free values they measure."""
    pos = result.true_positions
    if isinstance(obs, BeaconHeard) and obs.sensors.size:
        true = np.linalg.norm(pos[obs.sensors] - np.asarray(obs.position), axis=1)
        if _same(np.asarray(obs.ground_distances_m), true):
            raise PlannerCheckError(f"{name}: a beacon's reported distances equal the true "
                                    f"distances (no noise reached the planner)")
    elif isinstance(obs, NeighbourTables) and obs.links.nnz:
        links = obs.links.tocoo()
        true = np.linalg.norm(pos[links.row] - pos[links.col], axis=1)
        if _same(np.asarray(links.data), true):
            raise PlannerCheckError(f"{name}: the neighbour tables' link lengths equal the "
                                    f"true distances (no noise reached the planner)")
    elif isinstance(obs, Estimates) and obs.localized.any():
        ok = np.asarray(obs.localized)
        if _same(np.asarray(obs.positions)[ok], pos[np.asarray(obs.indices)[ok]]):
            raise PlannerCheckError(f"{name}: reported estimates equal the true positions")


def _check_no_truth(rec: _Recording, result: MissionResult, scenario: Scenario,
                    name: str) -> None:
    """Rule 1a: nothing reachable from the planner's inputs is, holds, shares memory with
    or equals the truth or an array derived from it alone; with shadowing on, no
    measurement equals the true value it measures."""
    catalogue = _truth_catalogue(result, rec.brief)
    for obj in _reachable([rec.brief, *rec.observations]):
        kind = type(obj).__name__
        if kind in _TRUTH_TYPE_NAMES:
            raise PlannerCheckError(f"{name}: a {kind} is reachable from the planner's inputs")
        if isinstance(obj, np.ndarray) and obj.dtype.kind == "f":
            for what, truth in catalogue:
                if np.shares_memory(obj, truth):
                    raise PlannerCheckError(f"{name}: an observation shares memory with "
                                            f"{what}")
                if _same(obj, truth):
                    raise PlannerCheckError(f"{name}: an observation equals {what}")
    if scenario.radio.sigma_db > 0:
        for obs in rec.observations:
            _check_measurements(obs, result, name)


def _replay(planner: Planner, rec: _Recording, name: str) -> None:
    rng = np.random.default_rng()
    rng.bit_generator.state = copy.deepcopy(rec.rng_state)
    gen = planner.plan(rec.brief, rng)
    obs: Observation | None = None
    for step, expected in enumerate(rec.actions):
        try:
            action = gen.send(obs)  # type: ignore[arg-type]  # None starts it
        except StopIteration:
            raise PlannerCheckError(f"{name}: on replay it stopped at step {step} of "
                                    f"{len(rec.actions)}; it depends on more than its "
                                    f"observations and seed") from None
        except Exception as exc:  # a peeking planner may crash without the world
            raise PlannerCheckError(f"{name}: on replay it raised {exc!r} at step {step}; "
                                    f"it depends on more than its observations") from None
        if action != expected:
            raise PlannerCheckError(f"{name}: on replay step {step} gave {action!r} instead "
                                    f"of {expected!r}; its actions depend on more than its "
                                    f"observations and seed")
        if step == len(rec.observations):  # the simulator stopped it here (a fault)
            return
        obs = rec.observations[step]
    if rec.stopped:
        return
    try:
        gen.send(obs)  # type: ignore[arg-type]  # None when it yielded nothing
    except StopIteration:
        return
    raise PlannerCheckError(f"{name}: on replay it went on after its recorded end")


def _replay_all(planner: Planner, recordings: list[_Recording], name: str) -> str | None:
    """Replay every recording; the first failure's message, or None. Runs in the child."""
    try:
        for rec in recordings:
            _replay(planner, rec, name)
    except PlannerCheckError as exc:
        return str(exc)
    return None


def _freeze(planner: Planner, name: str) -> bytes:
    """``planner`` serialized by value (cloudpickle: a class of ``__main__``, a notebook
    cell's, travels whole), *before* it flies: module-level state it gathers during the
    check (a cache of the truth) is not in the copy the replay gets."""
    import cloudpickle

    try:
        return cloudpickle.dumps(planner)  # type: ignore[no-any-return]
    except Exception as exc:
        raise PlannerCheckError(f"{name}: the planner cannot be serialized for the replay "
                                f"in a fresh process ({type(exc).__name__}: {exc})") from None


def _replay_child(job: str, answer: str) -> int:
    """The replay process's main: read ``job`` (the frozen planner, the recordings and
    the name), replay, write the verdict to ``answer`` as JSON."""
    import json

    with open(job, "rb") as fh:
        frozen, recordings, name = pickle.load(fh)
    try:
        planner = pickle.loads(frozen)
    except Exception as exc:
        failure: str | None = (f"{name}: the planner cannot be rebuilt in a fresh process "
                               f"({type(exc).__name__}: {exc})")
    else:
        failure = _replay_all(planner, recordings, name)
    with open(answer, "w", encoding="utf-8") as fh:
        json.dump({"failure": failure}, fh)
    return 0


def _replay_elsewhere(frozen: bytes, recordings: list[_Recording], name: str) -> None:
    """Rule 1b in a *fresh* interpreter (``python -c``, not a ``multiprocessing`` child,
    which would rerun an unguarded ``__main__``): it never held a world, so no
    module-level cache, garbage-collector find or shared memory can carry the truth. It
    sees this process's ``sys.path`` (so classes of importable modules resolve), and
    ``frozen`` (:func:`_freeze`) brings the rest by value."""
    import json
    import os
    import subprocess
    import sys
    import tempfile

    import cloudpickle

    log.debug("%s: replaying %d recorded drones in a fresh process", name, len(recordings))
    with tempfile.TemporaryDirectory(prefix="sedmag-check-") as tmp:
        job, answer = os.path.join(tmp, "job.pickle"), os.path.join(tmp, "answer.json")
        with open(job, "wb") as fh:
            cloudpickle.dump((frozen, recordings, name), fh)
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(p or os.getcwd() for p in sys.path)}
        code = ("import sys; from sedmag.checks import _replay_child; "
                "sys.exit(_replay_child(sys.argv[1], sys.argv[2]))")
        proc = subprocess.run([sys.executable, "-c", code, job, answer], env=env,
                              capture_output=True, text=True)
        if not os.path.exists(answer):
            tail = " ".join(proc.stderr.strip().splitlines()[-1:]) or f"exit {proc.returncode}"
            raise PlannerCheckError(f"{name}: the replay in a fresh process failed ({tail})")
        with open(answer, encoding="utf-8") as fh:
            failure = json.load(fh)["failure"]
    if failure is not None:
        raise PlannerCheckError(failure)


def _close(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)


def check_result(result: MissionResult, scenario: Scenario) -> None:
    """Rules 3 and 4 on one result: metric formulas and trace totals."""
    cfg = scenario.drone
    name = result.planner
    for i, d in enumerate(result.per_drone):
        energy = d.path_length_m * cfg.move_energy_j_per_m + d.beacon_points * cfg.beacon_energy_j
        latency = (d.beacon_points * cfg.beacon_airtime_s + d.path_length_m / cfg.speed_mps
                   + d.wait_s)
        if not (_close(d.energy_j, energy) and _close(d.latency_s, latency)):
            raise PlannerCheckError(f"{name}: drone {i} energy/latency disagree with eqs. 3, 13")
        rows = [r for r in result.trace if r.drone == i]
        xy = np.array([(r.x, r.y) for r in rows])
        path = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()) if len(rows) > 1 else 0.0
        beacons = sum(r.event == "beacon" for r in rows)
        if not math.isclose(path, d.path_length_m, rel_tol=1e-6, abs_tol=1e-4):
            raise PlannerCheckError(f"{name}: drone {i} trace length {path} != {d.path_length_m}")
        if beacons != d.beacon_points:
            raise PlannerCheckError(f"{name}: drone {i} trace beacons {beacons} != "
                                    f"{d.beacon_points}")
        if [r.step for r in rows] != list(range(len(rows))):
            raise PlannerCheckError(f"{name}: drone {i} trace steps are not 0, 1, 2, ...")
    totals = (sum(d.path_length_m for d in result.per_drone),
              sum(d.beacon_points for d in result.per_drone),
              sum(d.energy_j for d in result.per_drone),
              max(d.latency_s for d in result.per_drone))
    if not (_close(totals[0], result.path_length_m) and totals[1] == result.beacon_points
            and _close(totals[2], result.energy_j) and _close(totals[3], result.latency_s)):
        raise PlannerCheckError(f"{name}: totals do not add up over drones")
    if not (0.0 <= result.localized_ratio <= 1.0
            and _close(result.localized_ratio + result.failure_ratio, 1.0)):
        raise PlannerCheckError(f"{name}: localized/failure ratios are inconsistent")


def without_wall_times(value: Any) -> Any:
    """``value`` (metrics, or any part of them) without its ``*_time_s`` fields, at any
    depth: what must be identical for the same seed."""
    if isinstance(value, dict):
        return {k: without_wall_times(v) for k, v in value.items() if not k.endswith("_time_s")}
    if isinstance(value, list):
        return [without_wall_times(v) for v in value]
    return value


def check_planner(planner: Any, *, scenario: Scenario | None = None,
                  seeds: Iterable[int] = (0, 1)) -> None:
    """Run ``planner`` on small missions and raise :class:`PlannerCheckError` unless it
    follows the rules in the module docstring.

    Parameters
    ----------
    planner : the planner to check: an instance, a factory (a class; built without
        options), a registered name or an import reference (``module:Class``). A class
        defined in ``__main__`` (a notebook, a script without a main guard) works.
    scenario : missions to fly (default: 60 sensors in 60 m x 60 m).
    seeds : one mission per seed.
    """
    from sedmag.planners.registry import build, resolve
    from sedmag.world.mission import run_mission

    if isinstance(planner, type) or not callable(getattr(planner, "plan", None)):
        planner = build(*resolve(planner), {})
    scenario = scenario or Scenario(sensors=60, region=((0, 0), (60, 0), (60, 60), (0, 60)))
    name = planner.name
    frozen = _freeze(planner, name)
    all_recordings: list[_Recording] = []
    for seed in seeds:
        recordings: list[_Recording] = []
        result = run_mission(scenario, _Spy(planner, recordings), seed=seed)
        for rec in recordings:
            _check_no_truth(rec, result, scenario, name)
        check_result(result, scenario)
        again = run_mission(scenario, planner, seed=seed)
        if without_wall_times(again.metrics()) != without_wall_times(result.metrics()):
            raise PlannerCheckError(f"{name}: seed {seed} gave different metrics on a rerun")
        all_recordings.extend(recordings)
    _replay_elsewhere(frozen, all_recordings, name)
