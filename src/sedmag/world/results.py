"""Mission results: the metrics of SPEC section 6, the trace, and their files.

Every field whose name ends in ``_time_s`` is wall-clock time and varies between runs;
everything else is a pure function of the scenario, the planner and the seed.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix

from sedmag.core.version import __version__
from sedmag.world.yardstick import PathBound, path_lower_bound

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


def _ratio(value: float, bound: float | None) -> float | None:
    """``value / bound``, or None unless both are finite and the bound positive."""
    if bound is None or not (math.isfinite(value) and math.isfinite(bound) and bound > 0):
        return None
    return float(value / bound)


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
    path_bound : (a property, computed on first use) the lower bounds on the path of any
        mission that localizes every live sensor with beacons reaching at most the sensor
        range (:mod:`sedmag.world.yardstick`, docs/bounds.md), from the live sensors
        (``live``), the region (``bound_region``) and the drones' starts (``starts``); the
        metrics' ``path_lower_bound_m``. None without those.
    path_oracle_m : the length of the reference path of :mod:`sedmag.world.oracle`, m,
        when the scenario asked for it (``oracle=True``), else None.
    fence : with a geofence (``Scenario.fence_margin_m``), ``margin_m``, the moves the
        autopilot pulled back to it (``clipped_moves``) and the moves whose straight
        segment still leaves it, possible only around a non-convex region
        (``segments_outside``); None without a fence.
    fixes_rejected : fixes that failed the sensor's own consistency test
        (:mod:`sedmag.physics.consistency`) and were not counted: each such sensor stayed
        unlocalized and kept listening.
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
    path_oracle_m: float | None = None
    bound_region: Any = field(default=None, repr=False)
    starts: tuple[tuple[float, float], ...] = field(default=(), repr=False)
    live: np.ndarray | None = field(default=None, repr=False)
    fence: dict[str, Any] | None = None
    fixes_rejected: int = 0

    @functools.cached_property
    def path_bound(self) -> PathBound | None:
        """The path's lower bounds (see the class notes); computed once, on first use, so
        a mission whose metrics nobody reads (a timing run) does not pay for them."""
        if self.bound_region is None or not self.starts:
            return None
        truth = self.true_positions if self.live is None else self.true_positions[self.live]
        if truth.size == 0:
            return None
        return path_lower_bound(truth, self.bound_region, self.starts,
                                float(self.scenario["sensor_range_m"]))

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
        out["fixes_rejected"] = int(self.fixes_rejected)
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
        out.update(self._yardstick())
        out["sedmag_version"] = __version__
        if self.faults is not None:  # only with faults: fault-free metrics are unchanged
            out["faults"] = self.faults
        if self.fence is not None:  # only with a geofence, likewise
            out["fence"] = self.fence
        return out

    def _yardstick(self) -> dict[str, float | None]:
        """The lower bounds and the ratios to them (docs/bounds.md); null where undefined
        (no bound, a zero bound, no localized sensor, a zero CRLB without shadowing)."""
        bound = None if self.path_bound is None else self.path_bound.lower_bound_m
        return {
            "path_lower_bound_m": _clean(bound) if bound is not None else None,
            "path_over_bound": _ratio(self.path_length_m, bound),
            "path_oracle_m": _clean(self.path_oracle_m) if self.path_oracle_m is not None
            else None,
            "rmse_over_crlb": _ratio(self.rmse_m, self.crlb_rmse_m),
        }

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

    def flat_metrics(self) -> dict[str, Any]:
        """:meth:`metrics` with nested objects flattened into dotted keys:
        ``scenario.density_per_m2``, ``planner_info.<key>``, ``per_drone.0.energy_j``,
        ``beacons_per_sensor_by_range.base``, ``faults.<key>`` (lists of numbers, such
        as the region's vertices, stay one value)."""
        out: dict[str, Any] = {}

        def put(key: str, value: Any) -> None:
            if isinstance(value, dict) and value:
                for k, v in value.items():
                    put(f"{key}.{k}" if key else str(k), v)
            elif (isinstance(value, list) and value
                  and all(isinstance(v, dict) for v in value)):
                for i, v in enumerate(value):
                    put(f"{key}.{i}", v)
            else:
                out[key] = value

        put("", self.metrics())
        return out

    def to_frame(self) -> Any:
        """One-row ``pandas.DataFrame`` of :meth:`flat_metrics` (null becomes NaN or
        None); ``pandas.concat`` of many missions' frames is a table of results.

        Raises
        ------
        MissingDependency
            Without pandas (``pip install 'sedmag[pandas]'``).
        """
        from sedmag.core.optional import require

        pd = require("pandas", "pandas", "MissionResult.to_frame()")
        return pd.DataFrame([self.flat_metrics()])


def summarize_errors(errors: np.ndarray) -> tuple[float, float, float]:
    """(RMSE, mean, max) of finite errors (m); NaNs when there are none."""
    e = errors[np.isfinite(errors)]
    if e.size == 0:
        return math.nan, math.nan, math.nan
    return float(np.sqrt(np.mean(e * e))), float(e.mean()), float(e.max())
