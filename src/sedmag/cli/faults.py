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
        click.option("--drone-failure", default=None, metavar="I@T",
                     help="Fault: drone I stops for good at mission time T s (e.g. 0@60)."),
        click.option("--battery-j", type=float, default=None, metavar="E",
                     help="Fault: each drone's energy budget, J (paper model); drones "
                          "fly home before it runs out."),
    ]
    for option in reversed(options):
        command = option(command)
    return command


def fault_fields(beacon_loss: float, dead_sensors: float, drone_failure: str | None,
                 battery_j: float | None, drones: int) -> dict[str, Any]:
    """The :class:`~sedmag.core.config.Scenario` fields of the fault options, named by option
    in errors (the Scenario checks ranges and the drone index)."""
    from sedmag.world.faults import parse_drone_failure

    for option, value, ok in (("--beacon-loss", beacon_loss, 0 <= beacon_loss < 1),
                              ("--dead-sensors", dead_sensors, 0 <= dead_sensors < 1)):
        if not ok:
            raise click.UsageError(f"{option} {value:g}: must be in [0, 1)")
    if battery_j is not None and not (math.isfinite(battery_j) and battery_j > 0):
        raise click.UsageError(f"--battery-j {battery_j:g}: must be a finite energy > 0 J")
    try:
        failure = None if drone_failure is None else parse_drone_failure(drone_failure)
    except ConfigError as exc:
        raise click.UsageError(str(exc)) from None
    if failure is not None and drones >= 1 and failure[0] >= drones:
        raise click.UsageError(f"--drone-failure {drone_failure}: drone {failure[0]} is not a "
                               f"drone of this mission (drones are 0..{drones - 1})")
    return {"beacon_loss": beacon_loss, "dead_sensors": dead_sensors,
            "drone_failure": failure, "battery_j": battery_j}


def fault_scenario_keys(beacon_loss: float, dead_sensors: float, drone_failure: str | None,
                        battery_j: float | None, drones: int) -> dict[str, Any]:
    """The study scenario keys (:data:`sedmag.study.tasks.SCENARIO_KEYS`) of the fault
    options, checked; only the faults that are on, so fault-free sweeps keep their task
    identities."""
    fault_fields(beacon_loss, dead_sensors, drone_failure, battery_j, drones)
    out: dict[str, Any] = {}
    if beacon_loss:
        out["beacon_loss"] = beacon_loss
    if dead_sensors:
        out["dead_sensors"] = dead_sensors
    if drone_failure is not None:
        out["drone_failure"] = drone_failure
    if battery_j is not None:
        out["battery_j"] = battery_j
    return out
