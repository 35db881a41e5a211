"""The fault options of ``sedmag run`` and ``sedmag sweep`` (:mod:`sedmag.world.faults`),
declared once for both commands, and their checks.
"""

from __future__ import annotations

import math
from typing import Any

import click

from sedmag.core.errors import ConfigError

__all__ = ["fault_options", "fault_fields", "fault_scenario_keys"]


def fault_options(command: Any) -> Any:
    """``--beacon-loss``, ``--dead-sensors``, ``--drone-failure``, ``--battery-j``
    (:mod:`sedmag.world.faults`), shared by ``run`` and ``sweep``; all off by default."""
    options = [
        click.option("--beacon-loss", type=float, default=0.0, show_default=True,
                     metavar="P", help="Fault: each reception of a beacon is lost with "
                                       "probability P in [0, 1)."),
        click.option("--dead-sensors", type=float, default=0.0, show_default=True,
                     metavar="F", help="Fault: a fraction F in [0, 1) of the sensors never "
                                       "answer."),
        click.option("--drone-failure", multiple=True, metavar="I@T",
                     help="Fault: drone I stops for good at mission time T s (e.g. 0@60); "
                          "repeatable, one per drone."),
        click.option("--battery-j", type=float, default=None, metavar="E",
                     help="Fault: each drone's energy budget, J (paper model); drones "
                          "fly home before it runs out."),
    ]
    for option in reversed(options):
        command = option(command)
    return command


def fault_fields(beacon_loss: float, dead_sensors: float,
                 drone_failure: tuple[str, ...] | str | None, battery_j: float | None,
                 drones: int) -> dict[str, Any]:
    """The :class:`~sedmag.core.config.Scenario` fields of the fault options, named by option
    in errors (the Scenario checks ranges and the drone index). ``drone_failure``: the
    ``--drone-failure`` values, at most one per drone."""
    from sedmag.world.faults import parse_drone_failure

    for option, value, ok in (("--beacon-loss", beacon_loss, 0 <= beacon_loss < 1),
                              ("--dead-sensors", dead_sensors, 0 <= dead_sensors < 1)):
        if not ok:
            raise click.UsageError(f"{option} {value:g}: must be in [0, 1)")
    if battery_j is not None and not (math.isfinite(battery_j) and battery_j > 0):
        raise click.UsageError(f"--battery-j {battery_j:g}: must be a finite energy > 0 J")
    texts = _failure_texts(drone_failure)
    pairs: dict[int, tuple[str, float]] = {}
    for text in texts:
        try:
            drone, at = parse_drone_failure(text)
        except ConfigError as exc:
            raise click.UsageError(str(exc)) from None
        if drones >= 1 and drone >= drones:
            raise click.UsageError(f"--drone-failure {text}: drone {drone} is not a drone of "
                                   f"this mission (drones are 0..{drones - 1})")
        if drone in pairs:
            raise click.UsageError(f"--drone-failure {pairs[drone][0]} and --drone-failure "
                                   f"{text}: drone {drone} fails twice; give one failure per "
                                   f"drone")
        pairs[drone] = (text, at)
    failures = tuple(sorted((d, at) for d, (_, at) in pairs.items()))
    failure = None if not failures else failures[0] if len(failures) == 1 else failures
    return {"beacon_loss": beacon_loss, "dead_sensors": dead_sensors,
            "drone_failure": failure, "battery_j": battery_j}


def _failure_texts(drone_failure: tuple[str, ...] | str | None) -> tuple[str, ...]:
    if drone_failure is None:
        return ()
    return (drone_failure,) if isinstance(drone_failure, str) else tuple(drone_failure)


def fault_scenario_keys(beacon_loss: float, dead_sensors: float,
                        drone_failure: tuple[str, ...] | str | None, battery_j: float | None,
                        drones: int) -> dict[str, Any]:
    """The study scenario keys (:data:`sedmag.study.tasks.SCENARIO_KEYS`) of the fault
    options, checked; only the faults that are on, so fault-free sweeps keep their task
    identities (one drone failure is the string ``"I@T"``, as before several were
    possible; several are a list of them)."""
    fault_fields(beacon_loss, dead_sensors, drone_failure, battery_j, drones)
    out: dict[str, Any] = {}
    if beacon_loss:
        out["beacon_loss"] = beacon_loss
    if dead_sensors:
        out["dead_sensors"] = dead_sensors
    texts = _failure_texts(drone_failure)
    if texts:
        out["drone_failure"] = texts[0] if len(texts) == 1 else list(texts)
    if battery_j is not None:
        out["battery_j"] = battery_j
    return out
