"""Markdown tables for docs/results.md from sweep rows (``sedmag sweep --rows``): per
sensor count and planner, means with Student-t 95 % intervals, the failure ratio pooled
over sensors with its Clopper-Pearson interval (:mod:`sedmag.study.stats`). Run:

    .venv/bin/python benchmarks/results_tables.py ROWS.jsonl [--planners a,b,...]
"""

from __future__ import annotations

import argparse
import json

from sedmag.study.stats import mean_interval, proportion_interval

METRICS = (("rmse_m", "RMSE (m)", 3), ("crlb_rmse_m", "CRLB (m)", 3),
           ("beacons_per_sensor", "beacons/sensor", 1), ("path_length_m", "path (m)", 0),
           ("energy_j", "energy (J)", 1), ("latency_s", "latency (s)", 0))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rows")
    parser.add_argument("--planners", default=None)
    args = parser.parse_args()
    with open(args.rows) as f:
        rows = [json.loads(line) for line in f if line.strip()]
    planners = args.planners.split(",") if args.planners else sorted({r["planner"] for r in rows})
    seeds = sorted({r["seed"] for r in rows})
    print(f"Seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} missions per cell); mean and "
          f"Student-t 95 % interval; failure pooled over sensors, Clopper-Pearson 95 %.\n")
    print("| sensors | planner | failure (%) | " + " | ".join(h for _, h, _ in METRICS) + " |")
    print("|---|---|---|" + "---|" * len(METRICS))
    for n in sorted({r["sensors"] for r in rows}):
        for name in planners:
            cell = [r for r in rows if r["sensors"] == n and r["planner"] == name]
            if not cell:
                continue
            failed = sum(round(r["failure_ratio"] * r["sensors"]) for r in cell)
            total = sum(r["sensors"] for r in cell)
            p = proportion_interval(failed, total)
            parts = [f"{100 * p.estimate:.2f} [{100 * p.low:.2f}, {100 * p.high:.2f}]"]
            for key, _, digits in METRICS:
                m = mean_interval([r[key] for r in cell])
                half = (m.high - m.low) / 2
                parts.append(f"{m.estimate:.{digits}f} ± {half:.{digits}f}")
            print(f"| {n} | {name} | " + " | ".join(parts) + " |")


if __name__ == "__main__":
    main()
