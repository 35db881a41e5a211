"""Multi-drone scaling and balancing (issue 7), on paired fields.

For each SEDMAG variant and drone count M, over the given seeds and sensor counts:
the total path with M drones over the single drone's (flight wasted by splitting), the
latency with M drones over the single drone's latency / M (how close to an M-fold
speed-up), and for the balanced variant the paired latency gain over the unbalanced
one. Also the balancing predictors against the simulated per-drone times. Run:

    .venv/bin/python benchmarks/multidrone.py --seeds 1000-1009 > docs/multidrone-data.json
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from sedmag import Scenario, get_planner, run_mission

PLANNERS = ("sedmag", "ssedmag", "ssedmag-reduced", "ssedmag-reduced-balanced")


def _one(task: tuple[str, dict, int, int, int, str]) -> dict:
    name, options, sensors, drones, seed, layout = task
    r = run_mission(Scenario(sensors=sensors, drones=drones, layout=layout),
                    get_planner(name, **options), seed=seed)
    row = {"planner": name, "options": options, "sensors": sensors, "drones": drones,
           "seed": seed, "layout": layout, "localized_ratio": r.localized_ratio,
           "path_length_m": r.path_length_m, "latency_s": r.latency_s,
           "energy_j": r.energy_j, "per_drone_latency_s": [d.latency_s for d in r.per_drone],
           "per_drone_wait_s": [d.wait_s for d in r.per_drone],
           "planning_time_s": r.planning_time_s, "wall_time_s": r.wall_time_s}
    if drones > 1:
        split = r.planner_info["drones"][0].get("split", {})
        row["predicted_s"] = split.get("predicted_s")
        row["cells"] = split.get("cells")
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1000-1004")
    parser.add_argument("--sensors", default="80,240,480")
    parser.add_argument("--drones", default="1,2,4,6,9")
    parser.add_argument("--layouts", default="grown")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    lo, hi = (int(x) for x in args.seeds.split("-"))
    tasks = [(p, {}, n, m, s, lay) for lay in args.layouts.split(",")
             for n in map(int, args.sensors.split(",")) for m in map(int, args.drones.split(","))
             for s in range(lo, hi + 1) for p in PLANNERS]
    tasks += [("ssedmag-reduced-balanced", {"balance": "tour"}, n, m, s, lay)
              for lay in args.layouts.split(",") for n in map(int, args.sensors.split(","))
              for m in map(int, args.drones.split(",")) if m > 1 for s in range(lo, hi + 1)]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(_one, tasks, chunksize=2))
    json.dump(rows, sys.stdout)
    sys.stdout.write("\n")
    summary(rows, sys.stderr)


def summary(rows: list[dict], out) -> None:
    """Print the ratio tables (markdown) from the rows."""
    def key(r):
        return (r["planner"], json.dumps(r["options"]), r["sensors"], r["seed"], r["layout"])

    single = {key(r): r for r in rows if r["drones"] == 1}
    out.write("| planner | M | path M / path 1 | latency M / (latency 1 / M) | localized |\n")
    out.write("|---|---|---|---|---|\n")
    groups: dict[tuple, list] = {}
    for r in rows:
        base = single.get((r["planner"], "{}", r["sensors"], r["seed"], r["layout"]))
        if r["drones"] == 1 or base is None:
            continue
        name = r["planner"] + ("" if not r["options"] else f" {r['options']}")
        groups.setdefault((name, r["drones"]), []).append(
            (r["path_length_m"] / base["path_length_m"],
             r["latency_s"] / (base["latency_s"] / r["drones"]), r["localized_ratio"]))
    for (name, m), vals in sorted(groups.items()):
        a = np.array(vals)
        out.write(f"| {name} | {m} | {a[:, 0].mean():.3f} (max {a[:, 0].max():.3f}) | "
                  f"{a[:, 1].mean():.3f} (max {a[:, 1].max():.3f}) | {a[:, 2].min():.3f} |\n")


if __name__ == "__main__":
    main()
