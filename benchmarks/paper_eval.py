"""Time the paper's whole single-drone evaluation: 3,000 missions on this machine (issue 13).

The paper's Monte Carlo grid (Sec. IV, Table 1): 6 densities, 80 to 480 sensors in the
default 100 m x 100 m region, 100 seeds per point (1000-1099, the reported-results seeds),
and the planners sedmag, ssedmag, ssedmag-reduced, dreams and zcurve, each with one drone:
6 x 100 x 5 = 3,000 missions. They run through :func:`sedmag.study.sweep.run_sweep` (the
code path of ``sedmag sweep``) on ``--workers`` processes. Run as::

    .venv/bin/python benchmarks/paper_eval.py --workers 2 [--out benchmarks/results/paper_eval.json]

It prints the wall time, the missions per second, and the mean mission metrics per
planner (a cheap check that every mission localized its field).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import sys
import time
from collections import defaultdict

from sedmag.study.sweep import run_sweep, sweep_tasks

PLANNERS = ("sedmag", "ssedmag", "ssedmag-reduced", "dreams", "zcurve")
SENSORS = (80, 160, 240, 320, 400, 480)
FIRST_SEED = 1000


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=100, help="seeds per point (100: the paper's)")
    ap.add_argument("--out", help="write the timing and per-planner means here (JSON)")
    args = ap.parse_args(argv)
    tasks = sweep_tasks(PLANNERS, SENSORS, range(FIRST_SEED, FIRST_SEED + args.seeds))
    load = os.getloadavg()
    started = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    c0, w0 = time.process_time(), time.perf_counter()
    rows = run_sweep(tasks, workers=args.workers, progress=sys.stderr.isatty())
    wall = time.perf_counter() - w0
    parent_cpu = time.process_time() - c0
    by_planner: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        by_planner[r["planner"]].append(r)
    means = {p: {k: sum(float(r[k]) for r in rs) / len(rs)
                 for k in ("failure_ratio", "rmse_m", "wall_time_s")}
             for p, rs in by_planner.items()}
    out = {
        "started": started,
        "finished": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "machine": f"{platform.node()}: {os.cpu_count()} cores, {platform.machine()}, "
                   f"Python {platform.python_version()}",
        "load_average_at_start": [round(x, 1) for x in load],
        "missions": len(rows), "workers": args.workers, "wall_s": wall,
        "missions_per_s": len(rows) / wall, "parent_cpu_s": parent_cpu,
        "per_planner": means,
    }
    print(f"{len(rows)} missions on {args.workers} workers in {wall:.1f} s wall "
          f"({wall / 60:.2f} min), {len(rows) / wall:.2f} missions/s; {out['machine']}, "
          f"{out['started']} to {out['finished']}, load average at start "
          f"{out['load_average_at_start']}")
    for p, m in means.items():
        print(f"  {p:16s} failure {m['failure_ratio']:.4f}  RMSE {m['rmse_m']:.3f} m  "
              f"mission wall {m['wall_time_s']:.3f} s")
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as f:
            json.dump(out, f, indent=2)
        os.replace(tmp, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
