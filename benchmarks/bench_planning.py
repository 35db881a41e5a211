"""Planning and mission benchmark (issue 2's targets), printed in one run.

Run as ``python benchmarks/bench_planning.py`` (or ``make bench``); about 3 minutes.

1. Exact DFT search vs the scalable solver on small graphs (planned-length ratio, time).
2. The scalable solver on 480 sensors (paper: 77.8 s for its exhaustive search on a
   2.7 GHz Core i7). Target: under 0.5 s.
3. Full-mission wall time at 480 and 10,000 sensors. Targets: under 2 s and under 60 s.
4. Flown path length against an LKH-3 open path (``elkai``) over the true positions of the
   same sensors, from the planner's root with a free end, in integer millimetres: how far
   "visit every sensor with WSA" is from the best "visit every sensor" route. (The planned
   order against LKH-3 on the same problem, the graph metric: ``bench_ordering.py --lkh``.)

Every time is also printed as a ratio to a yardstick measured in the same run (an
all-pairs Dijkstra on the 480-sensor graph), so runs on other machines compare.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.sparse.csgraph import dijkstra

sys.path.insert(0, str(Path(__file__).parent))

from bench_ordering import compare_small  # noqa: E402
from sedmag import Scenario, build_deployment, get_planner, run_mission  # noqa: E402
from sedmag.field.deployment import unit_disk_graph  # noqa: E402
from sedmag.planning.ordering import lkh_open_path, scalable_order  # noqa: E402

RANGE_M = Scenario().radio.sensor_range_m


def square(side_m: float) -> tuple[tuple[float, float], ...]:
    return ((0.0, 0.0), (side_m, 0.0), (side_m, side_m), (0.0, side_m))


def lkh_open_path_m(points: np.ndarray, root: int) -> float:
    """Length (m) of LKH-3's open path through ``points`` from ``root`` with a free end,
    on integer millimetres (elkai's LKH on float metres gave 0.6-1.0 % longer tours)."""
    d = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    path = lkh_open_path(np.rint(d * 1000.0).astype(np.int64), root, seed=1)
    return float(sum(d[a, b] for a, b in zip(path, path[1:], strict=False)))


def yardstick_s() -> float:
    """Median time (s) of all-pairs Dijkstra on a 480-sensor field: the machine's unit."""
    dep = build_deployment(Scenario(sensors=480), np.random.default_rng(0))
    g = unit_disk_graph(dep.positions, RANGE_M)
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        dijkstra(g, directed=False)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def ordering_480(unit: float) -> None:
    print("\n2. scalable visiting order, 480 sensors (paper: 77.8 s; target < 0.5 s)")
    times = []
    for seed in range(5):
        scenario = Scenario(sensors=480)
        dep = build_deployment(scenario, np.random.default_rng(seed))
        g = unit_disk_graph(dep.positions, RANGE_M)
        t0 = time.perf_counter()
        order = scalable_order(g, 0, rng=np.random.default_rng(seed))
        times.append(time.perf_counter() - t0)
        print(f"   seed {seed}: {times[-1]:.3f} s, planned {order.planned_length_m:.0f} m")
    print(f"   median {statistics.median(times):.3f} s = {statistics.median(times) / unit:.1f} "
          f"yardsticks; {77.8 / statistics.median(times):.0f}x faster than the paper")


def missions(unit: float) -> None:
    print("\n3. full SEDMAG missions (targets: 480 sensors < 2 s, 10,000 sensors < 60 s)")
    print("4. flown path vs LKH-3 open path over the true sensor positions")
    cases = [(480, 100.0, 5), (10_000, math.sqrt(10_000 / 0.048), 1)]
    for n, side, repeats in cases:
        walls, ratios, planning = [], [], []
        for seed in range(repeats):
            scenario = Scenario(sensors=n, region=square(side))
            r = run_mission(scenario, get_planner("sedmag"), seed=seed)
            walls.append(r.wall_time_s)
            planning.append(r.planning_time_s)
            line = (f"   N={n:>6} seed {seed}: wall {r.wall_time_s:6.2f} s (planner "
                    f"{r.planning_time_s:5.2f} s), localized {r.localized_ratio:.3f}, "
                    f"RMSE {r.rmse_m:.3f} m, flown {r.path_length_m:8.0f} m, planned "
                    f"{r.planner_info['planned_length_m']:8.0f} m")
            if n <= 2000:
                root = int(np.flatnonzero(r.ids == r.planner_info["root"])[0])
                lkh = lkh_open_path_m(r.true_positions, root)
                ratios.append(r.path_length_m / lkh)
                line += f", LKH {lkh:6.0f} m, flown/LKH {ratios[-1]:.2f}"
            print(line, flush=True)
        med = statistics.median(walls)
        print(f"   N={n:>6}: median wall {med:.2f} s = {med / unit:.0f} yardsticks"
              + (f"; mean flown/LKH {statistics.mean(ratios):.2f}" if ratios else ""))


def main() -> None:
    unit = yardstick_s()
    print(f"yardstick: all-pairs Dijkstra on 480 sensors = {unit * 1e3:.1f} ms\n")
    compare_small(np.random.default_rng(2026))
    ordering_480(unit)
    missions(unit)


if __name__ == "__main__":
    main()
