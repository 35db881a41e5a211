"""Mission results: the metrics of SPEC section 6, the trace, and their files.

Every field whose name ends in ``_time_s`` is wall-clock time and varies between runs;
everything else is a pure function of the scenario, the planner and the seed.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix

from sedmag.core.version import __version__

__all__ = [
    "DroneStats",
    "MissionResult",
    "TraceRow",
    "TRACE_HEADER",
]

TRACE_HEADER = ("drone", "step", "x", "y", "event", "target")


@dataclass(frozen=True)
class TraceRow:
    """One waypoint-log row: ``event`` is ``move`` (arrived at x, y) or ``beacon``."""

    drone: int
    step: int
    x: float
    y: float
    event: str
    target: int | None


@dataclass(frozen=True)
class DroneStats:
    """One drone's totals (paper eqs. 3 and 13).

    Attributes
    ----------
    path_length_m : distance flown L, m.
    beacon_points : beacons broadcast N_B.
    energy_j : the chosen energy model's energy, J (default: the paper's).
    latency_s : ``N_B * t_b + L / v + wait_s``, s (eq. 3 plus the time spent waiting
        for other drones at the ground station, zero for a lone drone).
    energy_paper_j : ``L * e_tp + N_B * e_b`` (paper eq. 13), J.
    energy_rotary_wing_j : the rotary-wing model's energy (:mod:`sedmag.physics.energy`), J.
    wait_s : time hovering for ground-station messages, s.
    sensors_assigned : sensors this drone was responsible for, as its planner reports
        (None if the planner does not split the field).
    """

    path_length_m: float
    beacon_points: int
    energy_j: float
    latency_s: float
    energy_paper_j: float | None = None
    energy_rotary_wing_j: float | None = None
    wait_s: float = 0.0
    sensors_assigned: int | None = None


def _clean(value: float) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


@dataclass(frozen=True, eq=False)
class MissionResult:
    """Everything measured in one mission.

    The scalar fields are those of the metrics JSON (:meth:`metrics`). The arrays are the
    evaluation's view, after the mission: they include the truth, which planners never saw.

    Attributes
    ----------
    rmse_m, mean_error_m, max_error_m : location error over localized sensors, m (NaN
        when none localized).
    crlb_rmse_m : the Cramer-Rao bound on that RMSE from the beacons the localized
        sensors heard (:mod:`sedmag.physics.bounds`), m: how close the estimates are to the limit.
    beacons_per_sensor : mean number of beacons each sensor received.
    beacons_per_sensor_by_range : the same split by the beacon's range class: ``base``
        (at most the range covering the sensor range), ``probe`` (WSA probes, ``2 d0``),
        ``ramp`` (any wider beacon); the three sum to ``beacons_per_sensor``.
    latency_s : mission latency, the maximum over drones (paper eq. 2), s.
    planning_time_s : wall time spent inside the planner, s.
    wall_time_s : wall time of the whole mission, s, up to and including the final
        localization of every sensor and the Cramer-Rao bound.
    planner_info : what the planner reported (e.g. planned length of its order).
    sectors : each drone's sector (polygon vertices, m), where it started.
    crlb_m : (N,) each sensor's Cramer-Rao bound at its true position from the beacons it
        heard, m (infinite where fewer than enough beacons).
    fence : with a geofence (``Scenario.fence_margin_m``), ``margin_m``, the moves the
        autopilot pulled back to it (``clipped_moves``) and the moves whose straight
        segment still leaves it, possible only around a non-convex region
        (``segments_outside``); None without a fence.
    faults : with any fault on (:mod:`sedmag.world.faults`), what the faults did and what was
        left (the metrics' ``faults`` object, docs/faults.md); None without faults. With
        dead sensors, ``localized_ratio``, ``failure_ratio`` and ``beacons_per_sensor``
        are over the live sensors.
    """

    planner: str
    sensors: int
    drones: int
    seed: int
    localized_ratio: float
    failure_ratio: float
    rmse_m: float
    mean_error_m: float
    max_error_m: float
    crlb_rmse_m: float
    beacons_per_sensor: float
    beacons_per_sensor_by_range: dict[str, float]
    beacon_points: int
    path_length_m: float
    energy_j: float
    latency_s: float
    planning_time_s: float
    wall_time_s: float
    per_drone: tuple[DroneStats, ...]
    scenario: dict[str, Any]
    planner_info: dict[str, Any]
    ids: np.ndarray = field(repr=False)
    true_positions: np.ndarray = field(repr=False)
    estimates: np.ndarray = field(repr=False)
    localized: np.ndarray = field(repr=False)
    beacons_received: np.ndarray = field(repr=False)
    links: csr_matrix = field(repr=False)
    region: tuple[tuple[float, float], ...] = field(repr=False)
    trace: tuple[TraceRow, ...] = field(repr=False)
    sectors: tuple[tuple[tuple[float, float], ...], ...] = field(default=(), repr=False)
    crlb_m: np.ndarray | None = field(repr=False, default=None)
    faults: dict[str, Any] | None = None
    fence: dict[str, Any] | None = None

    def metrics(self) -> dict[str, Any]:
        """The metrics JSON object (SPEC section 7), JSON-safe (NaN becomes null)."""
        out: dict[str, Any] = {
            "planner": self.planner,
            "sensors": self.sensors,
            "drones": self.drones,
            "seed": self.seed,
        }
        for name in ("localized_ratio", "failure_ratio", "rmse_m", "mean_error_m",
                     "max_error_m", "crlb_rmse_m", "beacons_per_sensor"):
            out[name] = _clean(getattr(self, name))
        out["beacons_per_sensor_by_range"] = {
            k: _clean(v) for k, v in self.beacons_per_sensor_by_range.items()}
        out["beacon_points"] = int(self.beacon_points)
        for name in ("path_length_m", "energy_j", "latency_s", "planning_time_s",
                     "wall_time_s"):
            out[name] = _clean(getattr(self, name))
        out["per_drone"] = [asdict(d) for d in self.per_drone]
        out["scenario"] = self.scenario
        out["planner_info"] = self.planner_info
        out["energy_model"] = self.scenario.get("energy_model", "paper")
        for name in ("energy_paper_j", "energy_rotary_wing_j"):
            values = [getattr(d, name) for d in self.per_drone]
            out[name] = None if None in values else _clean(sum(values))
        out["sedmag_version"] = __version__
        if self.faults is not None:  # only with faults: fault-free metrics are unchanged
            out["faults"] = self.faults
        if self.fence is not None:  # only with a geofence, likewise
            out["fence"] = self.fence
        return out

    def metrics_json(self) -> str:
        """:meth:`metrics` as indented JSON text with a trailing newline."""
        return json.dumps(self.metrics(), indent=2, sort_keys=False) + "\n"

    def trace_csv(self) -> str:
        """The trace as CSV text (header ``drone,step,x,y,event,target``)."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(TRACE_HEADER)
        for r in self.trace:
            writer.writerow((r.drone, r.step, f"{r.x:.6f}", f"{r.y:.6f}", r.event,
                             "" if r.target is None else r.target))
        return buf.getvalue()

    @property
    def errors_m(self) -> np.ndarray:
        """Per-sensor location error (m), NaN where not localized."""
        return np.linalg.norm(self.estimates - self.true_positions, axis=1)


def summarize_errors(errors: np.ndarray) -> tuple[float, float, float]:
    """(RMSE, mean, max) of finite errors (m); NaNs when there are none."""
    e = errors[np.isfinite(errors)]
    if e.size == 0:
        return math.nan, math.nan, math.nan
    return float(np.sqrt(np.mean(e * e))), float(e.mean()), float(e.max())
