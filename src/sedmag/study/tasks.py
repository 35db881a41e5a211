"""One mission of a study as a self-contained task, and the row it produces.

A :class:`MissionTask` holds everything a worker needs (series label, planner name and
options, the scenario options in ``sedmag run``'s vocabulary, the seed), so its row is a
pure function of the task: the same on any executor and any number of workers. The row
has the fixed schema :data:`ROW_SCHEMA`; fields ending in ``_time_s`` are wall time.
"""

from __future__ import annotations

import hashlib
import json
import math
import traceback
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from sedmag.core.config import DroneConfig, LocalizationConfig, RadioConfig, Scenario
from sedmag.core.errors import ConfigError, ProtocolViolation, SedmagError, stop_signal_cause

__all__ = ["MAX_MISSIONS", "MAX_SEED", "MissionTask", "REQUIRED_COLUMNS", "ROW_SCHEMA",
           "SCENARIO_KEYS", "WALL_TIME_FIELDS", "build_scenario", "check_missions",
           "file_sha256", "run_task", "run_task_safe", "task_id"]

#: Scenario options a study (or ``sedmag sweep``) may set, with their types: the names of
#: ``sedmag run``'s options (``region`` is a list of ``[x, y]`` vertices in metres).
SCENARIO_KEYS: dict[str, tuple[type, ...]] = {
    "sensors": (int,),
    "density": (int, float),
    "drones": (int,),
    "deployment": (str,),
    "layout": (str,),
    "region_size": (int, float),
    "region": (list, tuple),
    "sigma": (int, float),
    "reception": (str,),
    "altitude": (int, float),
    "min_beacons": (int,),
    "fix_test": (str,),
    "beacon_loss": (int, float),
    "dead_sensors": (int, float),
    "drone_failure": (str, list),
    "battery_j": (int, float),
    "oracle": (bool,),
}

#: The store's columns, in order: (name, type, meaning). Types: ``str``, ``int``,
#: ``float``, ``bool``; every column except the identifying ones may be null.
ROW_SCHEMA: tuple[tuple[str, str, str], ...] = (
    ("task_id", "str", "stable hash of (series, planner, options, scenario, seed)"),
    ("task_index", "int", "position of the mission in the study's task order"),
    ("study", "str", "study name"),
    ("series", "str", "series label (a planner under one option set)"),
    ("planner", "str", "planner name"),
    ("planner_options", "str", "JSON: every field of the planner's dataclass"),
    ("scenario", "str", "JSON: the scenario options of the mission (run's names)"),
    ("deployment_sha256", "str", "SHA-256 of the deployment file; null for generated fields"),
    ("seed", "int", "the mission's seed"),
    ("sensors", "int", "sensors in the field"),
    ("density_per_m2", "float", "sensors per m^2 of the region"),
    ("region_area_m2", "float", "region area, m^2"),
    ("drones", "int", "number of drones"),
    ("layout", "str", "generator of the field, or the deployment file name"),
    ("sigma_db", "float", "shadowing standard deviation, dB"),
    ("altitude_m", "float", "drone altitude, m"),
    ("min_beacons", "int", "beacons a sensor needs before it localizes"),
    ("localized_ratio", "float", "localized sensors / sensors"),
    ("failure_ratio", "float", "unlocalized sensors / sensors"),
    ("unlocalized", "int", "unlocalized sensors (count)"),
    ("rmse_m", "float", "RMSE of the localized sensors' estimates, m"),
    ("mean_error_m", "float", "mean location error, m"),
    ("max_error_m", "float", "largest location error, m"),
    ("crlb_rmse_m", "float", "Cramer-Rao bound of that RMSE, m"),
    ("beacons_per_sensor", "float", "mean beacons received per sensor"),
    ("beacon_points", "int", "beacons broadcast N_B"),
    ("path_length_m", "float", "total path length L, m"),
    ("energy_j", "float", "total energy (paper eq. 13), J"),
    ("latency_s", "float", "mission latency, max over drones (paper eq. 2), s"),
    ("path_lower_bound_m", "float", "lower bound on a complete mission's path, m (docs/bounds.md)"),
    ("path_over_bound", "float", "path_length_m / path_lower_bound_m"),
    ("path_oracle_m", "float", "reference path from the true positions, m; null without oracle"),
    ("rmse_over_crlb", "float", "rmse_m / crlb_rmse_m"),
    ("planner_info", "str", "JSON: what the planner reported"),
    ("sedmag_version", "str", "version of the sedmag package that ran the mission"),
    ("git_commit", "str", "git commit of the source tree, when available"),
    ("dead_sensors", "int", "silent sensors (fault); null without faults"),
    ("sensors_remaining", "int", "live sensors left unlocalized (fault runs); null without"),
    ("receptions_lost", "int", "beacon receptions lost (fault); null without faults"),
    ("drones_lost", "int", "drones failed or out of battery (fault); null without faults"),
    ("faults", "str", "JSON: the metrics' faults object; null without faults"),
    ("planning_time_s", "float", "wall time inside the planner, s"),
    ("wall_time_s", "float", "wall time of the whole mission, s"),
    ("per_drone", "str", "JSON: each drone's totals (the metrics' per_drone list)"),
)

#: Columns that every row holds (never null): the mission's identity and its scenario's
#: values (figures put them on their x axis, the ratios divide by ``sensors``).
REQUIRED_COLUMNS: frozenset[str] = frozenset((
    "task_id", "task_index", "study", "series", "planner", "planner_options", "scenario",
    "seed", "sensors", "density_per_m2", "region_area_m2", "drones", "layout", "sigma_db",
    "altitude_m", "min_beacons", "unlocalized", "beacon_points", "planner_info"))

#: Columns that are wall-clock time and differ between runs of the same mission.
WALL_TIME_FIELDS: tuple[str, ...] = tuple(n for n, _, _ in ROW_SCHEMA if n.endswith("_time_s"))

_REGION_DEFAULT = 100.0

#: The most missions one study or sweep may have: its task list, and the rows its report
#: and table aggregate, stay in memory (about 2 kB a row). Checked (:func:`check_missions`)
#: before any mission runs or any file is made.
MAX_MISSIONS = 100_000

#: The largest seed a study or sweep may use: rows store it as a 64-bit integer.
MAX_SEED = 2 ** 63 - 1


def check_missions(count: int, what: str, hint: str) -> None:
    """Refuse ``count`` missions above :data:`MAX_MISSIONS`, naming ``what`` has them
    (e.g. ``"the study fig.toml"``) and saying what to reduce (``hint``)."""
    if count > MAX_MISSIONS:
        raise ConfigError(f"{what} has {count} missions; at most {MAX_MISSIONS} "
                          f"(sedmag.study.MAX_MISSIONS) run in one study or sweep: {hint}")


@dataclass(frozen=True)
class MissionTask:
    """One mission: a series' planner under its options on one scenario and seed.

    Attributes
    ----------
    study : the study's name.
    index : position in the study's task order.
    series : the series label.
    planner : planner name.
    options : planner options (``get_planner(planner, **options)``).
    scenario : scenario options in ``sedmag run``'s names (:data:`SCENARIO_KEYS`);
        ``deployment`` is an absolute path.
    seed : the mission's seed.
    deployment_sha256 : hash of the deployment file, or ``None``.
    provenance : ``sedmag_version`` and ``git_commit`` written into the row.
    factory : the planner's factory serialized by value (cloudpickle) when a fresh worker
        cannot resolve ``planner`` by name (a planner registered at run time or given as
        an object: :func:`sedmag.planners.registry.portable`), else ``None``.
    """

    study: str
    index: int
    series: str
    planner: str
    options: Mapping[str, Any]
    scenario: Mapping[str, Any]
    seed: int
    deployment_sha256: str | None = None
    provenance: Mapping[str, str | None] | None = None
    factory: bytes | None = field(default=None, repr=False)

    @property
    def task_id(self) -> str:
        """A stable identifier of what the mission computes (not of its index)."""
        return task_id(self.series, self.planner, self.options, self.scenario, self.seed,
                       self.deployment_sha256)


def canonical_json(value: Any) -> str:
    """``value`` as JSON with sorted keys and no spaces (the form that is hashed)."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def task_id(series: str, planner: str, options: Mapping[str, Any],
            scenario: Mapping[str, Any], seed: int, deployment_sha256: str | None) -> str:
    """16 hex digits of the SHA-256 of the mission's definition."""
    spec = {"series": series, "planner": planner, "options": dict(options),
            "scenario": {k: v for k, v in scenario.items() if k != "deployment"},
            "deployment_sha256": deployment_sha256, "seed": seed}
    return hashlib.sha256(canonical_json(spec).encode()).hexdigest()[:16]


def file_sha256(path: str | Path, what: str = "deployment file") -> str:
    """SHA-256 of an input file's bytes, hex; read with
    :func:`sedmag.core.inputs.read_input` (a missing, non-regular or oversize file is a
    :class:`~sedmag.core.inputs.InputError` naming ``what``, and a FIFO never blocks)."""
    from sedmag.core.inputs import read_input

    return hashlib.sha256(read_input(path, what)).hexdigest()


def check_scenario_options(options: Mapping[str, Any], where: str) -> None:
    """Raise :class:`~sedmag.core.errors.ConfigError` naming the first unknown or ill-typed key.

    ``where`` prefixes the message (e.g. ``"fig9-10.toml: [scenario]"``).
    """
    for key, value in options.items():
        types = SCENARIO_KEYS.get(key)
        if types is None:
            raise ConfigError(f"{where} {key}: unknown scenario option; use one of "
                              + ", ".join(SCENARIO_KEYS))
        if (isinstance(value, bool) and bool not in types) or not isinstance(value, types):
            raise ConfigError(f"{where} {key}: expected {_type_name(types)}, got {value!r}")
    build_scenario(options, where=where)  # value ranges: the config classes' own checks


def _type_name(types: tuple[type, ...]) -> str:
    if float in types:
        return "a number"
    return {int: "an integer", str: "a string", list: "a list",
            bool: "true or false"}[types[0]]


def build_scenario(options: Mapping[str, Any], *, where: str = "scenario") -> Scenario:
    """The :class:`~sedmag.core.config.Scenario` of scenario options (``run``'s names).

    Raises
    ------
    ConfigError
        For an impossible value, with ``where`` and the key in the message.
    """
    region = None
    if "region" in options and "region_size" in options:
        raise ConfigError(f"{where}: give region or region_size, not both")
    if "region" in options:
        vertices = options["region"]
        if not all(isinstance(v, list | tuple) and len(v) == 2
                   and all(isinstance(c, int | float) and not isinstance(c, bool) for c in v)
                   for v in vertices):
            raise ConfigError(f"{where} region: expected a list of [x, y] vertices in "
                              f"metres (numbers; true/false are not numbers), got "
                              f"{str(vertices)[:60]}")
        region = tuple((float(x), float(y)) for x, y in vertices)
        if len(region) < 3:
            raise ConfigError(f"{where} region: a polygon needs at least 3 vertices")
    elif "region_size" in options:
        side = float(options["region_size"])
        if not side > 0:
            raise ConfigError(f"{where} region_size: {side} must be > 0 m")
        region = ((0.0, 0.0), (side, 0.0), (side, side), (0.0, side))
    try:
        failure = _drone_failures(options.get("drone_failure"))
        return Scenario(
            sensors=int(options.get("sensors", 240)),
            density_per_m2=(None if options.get("density") is None
                            else float(options["density"])),
            region=region, layout=str(options.get("layout", "grown")),
            deployment_file=options.get("deployment"),
            drones=int(options.get("drones", 1)),
            radio=RadioConfig(sigma_db=float(options.get("sigma", math.sqrt(3.0))),
                              reception=str(options.get("reception", "measured"))),
            drone=DroneConfig(altitude_m=float(options.get("altitude", 1.0))),
            localization=LocalizationConfig(min_beacons=int(options.get("min_beacons", 3)),
                                            fix_test=str(options.get(
                                                "fix_test", LocalizationConfig.fix_test))),
            beacon_loss=float(options.get("beacon_loss", 0.0)),
            dead_sensors=float(options.get("dead_sensors", 0.0)),
            drone_failure=failure,
            battery_j=None if options.get("battery_j") is None
            else float(options["battery_j"]),
            oracle=bool(options.get("oracle", False)))
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _drone_failures(value: Any) -> Any:
    """A study's ``drone_failure``: ``"I@T"`` or a list of them (one per drone), as the
    :class:`~sedmag.core.config.Scenario` field (which refuses a drone failing twice)."""
    from sedmag.world.faults import parse_drone_failure

    if value is None:
        return None
    if isinstance(value, list):
        if not value or not all(isinstance(v, str) for v in value):
            raise ConfigError("drone_failure: expected \"I@T\" or a non-empty list of them")
        return [parse_drone_failure(v, "drone_failure") for v in value]
    return parse_drone_failure(str(value), "drone_failure")


def run_task(task: MissionTask) -> dict[str, Any]:
    """Fly one task's mission; its row, with the keys of :data:`ROW_SCHEMA` in order."""
    from sedmag.planners.registry import build, from_portable
    from sedmag.world.mission import run_mission

    planner = build(task.planner, from_portable(task.planner, task.factory), task.options)
    result = run_mission(build_scenario(task.scenario), planner, seed=task.seed)
    m = result.metrics()
    sc = m["scenario"]
    info = {k: v for k, v in m["planner_info"].items() if not k.endswith("_time_s")}
    provenance = task.provenance or {}
    row: dict[str, Any] = {
        "task_id": task.task_id, "task_index": task.index, "study": task.study,
        "series": task.series, "planner": task.planner,
        "planner_options": canonical_json(_planner_fields(planner)),
        "scenario": canonical_json(dict(task.scenario)),
        "deployment_sha256": task.deployment_sha256, "seed": task.seed,
        "sensors": m["sensors"], "density_per_m2": sc["density_per_m2"],
        "region_area_m2": sc["region_area_m2"], "drones": m["drones"],
        "layout": Path(sc["deployment"]).name if task.scenario.get("deployment")
        else sc["deployment"],
        "sigma_db": sc["sigma_db"], "altitude_m": sc["altitude_m"],
        "min_beacons": sc["min_beacons"],
        "unlocalized": int(round(m["failure_ratio"] * m["sensors"])) if "faults" not in m
        else m["faults"]["sensors_remaining"],
        **_fault_columns(m.get("faults")),
        "planner_info": canonical_json(info),
        "sedmag_version": provenance.get("sedmag_version"),
        "git_commit": provenance.get("git_commit"),
    }
    for name in ("localized_ratio", "failure_ratio", "rmse_m", "mean_error_m", "max_error_m",
                 "crlb_rmse_m", "beacons_per_sensor", "beacon_points", "path_length_m",
                 "energy_j", "latency_s", "path_lower_bound_m", "path_over_bound",
                 "path_oracle_m", "rmse_over_crlb", "planning_time_s", "wall_time_s"):
        row[name] = m[name]
    row["per_drone"] = canonical_json(m["per_drone"])
    return {name: row[name] for name, _, _ in ROW_SCHEMA}


def _fault_columns(faults: dict[str, Any] | None) -> dict[str, Any]:
    """The row's fault columns (all null without faults)."""
    if faults is None:
        return {"dead_sensors": None, "sensors_remaining": None, "receptions_lost": None,
                "drones_lost": None, "faults": None}
    return {"dead_sensors": faults["dead_sensors"],
            "sensors_remaining": faults["sensors_remaining"],
            "receptions_lost": faults["receptions_lost"],
            "drones_lost": len(faults["drones_failed"]) + len(faults["drones_out_of_battery"]),
            "faults": canonical_json(faults)}


def _planner_fields(planner: Any) -> dict[str, Any]:
    try:
        return asdict(planner)
    except TypeError:  # a planner that is not a dataclass: its name only
        return {"name": getattr(planner, "name", type(planner).__name__)}


def run_task_safe(task: MissionTask) -> tuple[str, str, Any]:
    """:func:`run_task` for a worker: ``("ok", task_id, row)``, ``("error", task_id,
    message)`` for a user error (:class:`~sedmag.core.errors.SedmagError`) or ``("crash",
    task_id, traceback text)`` for anything else (a planner's
    :class:`~sedmag.core.errors.ProtocolViolation` included); nothing is raised across the
    pool."""
    try:
        return "ok", task.task_id, run_task(task)
    except ProtocolViolation:  # the planner broke the rules: a bug, not the study's fault
        return "crash", task.task_id, traceback.format_exc()
    except SedmagError as exc:
        return "error", task.task_id, str(exc)
    except Exception as exc:  # a bug: hand its traceback to the parent, which re-raises
        stop = stop_signal_cause(exc)
        if stop is not None:  # Ctrl-C inside compiled code: a stop, not a crash
            raise stop from None
        return "crash", task.task_id, traceback.format_exc()
