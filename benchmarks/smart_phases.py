"""Where the smart planners' receptions come from: beacons received per sensor split by
the mission phase that sent the beacon and its range class (issue 9).

    .venv/bin/python benchmarks/smart_phases.py --sensors 240 --drones 1 --seeds 10 \\
        --first-seed 100 [--sigma 1.7320508] [--planner ssedmag-reduced] [-o KEY=VALUE ...]

Phases: ``launch`` (the launch beacon of a search, at the parent or aimed), ``probe``
(WSA probes and their repeats), ``candidate`` (two-beacon candidates), ``adopt`` (the
beacon at an indirectly localized target), ``geometry`` (removed sensors' geometry
beacons), ``served`` (``serve_removed``), ``sweep`` (the final sweeps), ``first`` (first
contact). Range classes as the metrics' ``beacons_per_sensor_by_range``: ``base``,
``probe``, ``ramp`` (wider than the base range: repeats after silence).
It wraps the planner's private steps to tag each beacon (diagnostics only; the planner is
unchanged), so it follows ``planners/ssedmag.py``'s method names. Tuning seeds only
(100-119, docs/testing.md). Also prints the mean energy (J), RMSE (m) and the metrics'
own split by range class.
"""

from __future__ import annotations

import argparse
import json
import math
from collections import Counter
from collections.abc import Callable, Generator
from typing import Any

import numpy as np

from sedmag import RadioConfig, Scenario, get_planner, run_mission
from sedmag.planners.ssedmag.log import LoggingDrone
from sedmag.planners.ssedmag.run import SsedmagDrone

# method -> phase it starts (the innermost tagged method wins, except the sweeps)
STEPS = {"_first_contact": "first", "reach": "launch", "_reach_from": "probe",
         "_visit_candidate": "candidate", "_adopt": "adopt", "_check_geometry": "geometry",
         "final_sweep": "sweep"}


def _tagged(fn: Callable[..., Any], phase: str) -> Callable[..., Any]:
    def step(self: Any, *args: Any, **kwargs: Any) -> Generator[Any, Any, Any]:
        stack = self.__dict__.setdefault("_phases", [])
        stack.append(phase)
        try:
            return (yield from fn(self, *args, **kwargs))
        finally:
            stack.pop()
    return step


def _install() -> None:
    for name, phase in STEPS.items():
        setattr(SsedmagDrone, name, _tagged(getattr(SsedmagDrone, name), phase))
    plain = LoggingDrone.beacon

    def beacon(self: Any, range_m: float, target: int | None = None, *,
               probe: bool = False) -> Generator[Any, Any, Any]:
        heard = yield from plain(self, range_m, target, probe=probe)
        owner = self._on_beacon.__self__
        stack = owner.__dict__.get("_phases", [])
        phase = stack[-1] if stack else "other"
        if "sweep" in stack and phase != "geometry":
            phase = "sweep"
        wide = min(range_m, self.brief.max_range_m) > self.range_covering(0.0) * (1 + 1e-9)
        kind = "probe" if probe else ("ramp" if wide else "base")  # as the simulator counts
        counts = owner.__dict__.setdefault("_receptions", Counter())
        counts[f"{phase}/{kind}"] += int(heard.sensors.size)
        counts[f"#{phase}"] += 1
        return heard
    LoggingDrone.beacon = beacon

    run = SsedmagDrone.run

    def counted_run(self: Any) -> Generator[Any, Any, Any]:
        info = yield from run(self)
        return {**info, "_receptions": dict(self.__dict__.get("_receptions", {}))}
    SsedmagDrone.run = counted_run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planner", default="ssedmag-reduced")
    ap.add_argument("--sensors", type=int, default=240)
    ap.add_argument("--drones", type=int, default=1)
    ap.add_argument("--sigma", type=float, default=math.sqrt(3.0))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=100)
    ap.add_argument("-o", "--option", action="append", default=[],
                    help="planner option KEY=VALUE (JSON value)")
    args = ap.parse_args()
    options = {k: json.loads(v) for k, v in (o.split("=", 1) for o in args.option)}
    _install()
    total: Counter[str] = Counter()
    energy, rmse, split = [], [], Counter()
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        scenario = Scenario(sensors=args.sensors, drones=args.drones,
                            radio=RadioConfig(sigma_db=args.sigma))
        result = run_mission(scenario, get_planner(args.planner, **options), seed=seed)
        info = result.planner_info
        for one in info["drones"] if "drones" in info else [info]:
            total.update(one.get("_receptions", {}))
        energy.append(result.energy_j)
        rmse.append(result.rmse_m)
        split.update(result.beacons_per_sensor_by_range)
    n = args.seeds * args.sensors
    print(f"{args.planner} {options} sensors={args.sensors} drones={args.drones} "
          f"sigma={args.sigma:.3g} seeds={args.first_seed}-{args.first_seed + args.seeds - 1}")
    print(f"energy {np.mean(energy):.0f} J, RMSE {np.mean(rmse):.3f} m, beacons/sensor "
          f"{sum(split.values()) / args.seeds:.2f} "
          + " ".join(f"{k} {v / args.seeds:.2f}" for k, v in split.items()))
    kinds = ("base", "probe", "ramp")
    print(f"{'phase':<10} " + " ".join(f"{k + ' rec/sensor':>16}" for k in kinds)
          + f" {'beacons/mission':>16}")
    phases = sorted({k.split("/")[0] for k in total if not k.startswith("#")},
                    key=lambda p: -sum(total[f"{p}/{k}"] for k in kinds))
    for phase in phases:
        print(f"{phase:<10} " + " ".join(f"{total[f'{phase}/{k}'] / n:>16.2f}" for k in kinds)
              + f" {total[f'#{phase}'] / args.seeds:>16.1f}")

if __name__ == "__main__":
    main()
