"""Wall and CPU time of 480-sensor missions with 6 drones against one drone, measured
in the same run (issue 7's target: under 2 s wall per 6-drone mission of any SEDMAG
variant, balancing under 0.5 s). Prints a markdown table. Run:

    .venv/bin/python benchmarks/bench_multidrone.py [--seeds 1000-1002]
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from sedmag import Scenario, get_planner, run_mission

PLANNERS = ("sedmag", "ssedmag", "ssedmag-reduced", "ssedmag-reduced-balanced")


def _timed(name: str, drones: int, seed: int) -> tuple[float, float, float]:
    wall, cpu = time.perf_counter(), time.process_time()
    r = run_mission(Scenario(sensors=480, drones=drones), get_planner(name), seed=seed)
    balance = 0.0
    if drones > 1:
        balance = r.planner_info["drones"][0].get("split", {}).get("balance_time_s", 0.0)
    return time.perf_counter() - wall, time.process_time() - cpu, balance


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1000-1002")
    args = parser.parse_args()
    lo, hi = (int(x) for x in args.seeds.split("-"))
    seeds = range(lo, hi + 1)
    print(f"{platform.node()}, {time.strftime('%Y-%m-%d %H:%M')}, seeds {lo}-{hi}, "
          f"median over seeds\n")
    print("| planner | 1 drone wall (s) | 6 drones wall (s) | 6 drones CPU (s) | "
          "ratio 6 / 1 (CPU) | balancing (s) |\n|---|---|---|---|---|---|")
    for name in PLANNERS:
        one = np.array([_timed(name, 1, s) for s in seeds])
        six = np.array([_timed(name, 6, s) for s in seeds])
        print(f"| {name} | {np.median(one[:, 0]):.2f} | {np.median(six[:, 0]):.2f} | "
              f"{np.median(six[:, 1]):.2f} | {np.median(six[:, 1]) / np.median(one[:, 1]):.2f} "
              f"| {np.median(six[:, 2]):.3f} |")


if __name__ == "__main__":
    main()
