"""How time and memory grow with the field: every planner against N (issue 13).

Run as::

    .venv/bin/python benchmarks/scale.py --out benchmarks/results/scale.json \
        --old-src /tmp/sedmag-1b2fa73/src          # optional: the code before issue 13
    .venv/bin/python benchmarks/scale.py --plot benchmarks/results/scale.json \
        --figure docs/figures/scale.png --table     # figure + markdown table, no missions

Each mission runs in a fresh Python process (one at a time), at the paper's density
(0.048 sensors / m^2, a square of side sqrt(N / 0.048) m), seed 1000: the process
reports the CPU seconds and wall seconds of ``run_mission`` itself (imports and
interpreter start-up excluded) and its peak resident memory (``ru_maxrss``, which
includes the interpreter and imported libraries, about 150-200 MB). ``--old-src`` runs
the same missions on another source tree (e.g. ``git worktree add /tmp/sedmag-1b2fa73
1b2fa73``) for ratios measured in the same run; the old code only at the sizes listed in
``--old-sizes``. A mission over ``--timeout`` seconds is recorded as such. Up to
``--warm-max-n`` sensors the process also flies the same mission a second time
(``warm_cpu_s``): the first pays the one-off loading of numba's cached kernels. The fitted
exponent is the slope of log(CPU s) against log(N) by least squares over the sizes that
finished. Each source tree's numba start-up is measured once, in a process of its own
(the first call of one small cached kernel after the imports), so the first mission's
time can be split into that one-off cost and the mission. ``--drones`` and ``--layout``
set the scenario (the 1,000,000-sensor stretch of issue 13 flies 100 drones over a
uniform field).
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import subprocess
import sys
from pathlib import Path

DENSITY = 0.048
SEED = 1000
PLANNERS = ("sedmag", "ssedmag", "ssedmag-reduced", "zcurve")

_CHILD = r"""
import json, resource, sys, time
from sedmag import Scenario, get_planner, run_mission
planner, n, side, seed = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
drones, layout = int(sys.argv[6]), sys.argv[7]
square = ((0.0, 0.0), (side, 0.0), (side, side), (0.0, side))
scenario = Scenario(sensors=n, region=square, drones=drones, layout=layout)
p = get_planner(planner)
c0, w0 = time.process_time(), time.perf_counter()
r = run_mission(scenario, p, seed=seed)
cpu, wall = time.process_time() - c0, time.perf_counter() - w0
peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
out = {"cpu_s": cpu, "wall_s": wall, "peak_mb": peak_mb,
       "localized_ratio": r.localized_ratio, "rmse_m": r.rmse_m,
       "path_length_m": r.path_length_m, "sensors": r.sensors}
if n <= int(sys.argv[5]):  # the same mission again in this process: no one-off loading
    c0, w0 = time.process_time(), time.perf_counter()
    run_mission(scenario, p, seed=seed)
    out.update(warm_cpu_s=time.process_time() - c0, warm_wall_s=time.perf_counter() - w0)
print(json.dumps(out))
"""


# numba's one-off start-up in a fresh process, after the imports a mission makes: the
# first call of one small cached kernel (the first mission of a process pays this once)
_NUMBA_STARTUP = r"""
import json, time
import numpy as np
from sedmag import Scenario, get_planner, run_mission
from sedmag.physics.localization import can_localize_ragged
c0, w0 = time.process_time(), time.perf_counter()
can_localize_ragged(np.array([0, 3]), np.zeros((3, 2)), 3, 0.05)
print(json.dumps({"cpu_s": time.process_time() - c0, "wall_s": time.perf_counter() - w0}))
"""


def numba_startup(src: str) -> dict:
    """:data:`_NUMBA_STARTUP` in a fresh process on the source tree ``src``."""
    proc = subprocess.run([sys.executable, "-c", _NUMBA_STARTUP], capture_output=True,
                          text=True, env=dict(os.environ, PYTHONPATH=src), check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def run_one(src: str, planner: str, n: int, timeout_s: float, warm_max_n: int = 0,
            drones: int = 1, layout: str = "grown") -> dict:
    """One mission in a fresh process on the source tree ``src`` (and, up to
    ``warm_max_n`` sensors, the same mission again in that process: ``warm_cpu_s``)."""
    env = dict(os.environ, PYTHONPATH=src)
    side = math.sqrt(n / DENSITY)
    try:
        proc = subprocess.run([sys.executable, "-c", _CHILD, planner, str(n), str(side),
                               str(SEED), str(warm_max_n), str(drones), layout],
                              capture_output=True, text=True, env=env, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return {"status": f"over {timeout_s:.0f} s"}
    if proc.returncode != 0:
        return {"status": "failed: " + proc.stderr.strip().splitlines()[-1][:200]}
    return {"status": "ok", **json.loads(proc.stdout.strip().splitlines()[-1])}


def exponent(rows: list[dict]) -> float | None:
    """Least-squares slope of log(cpu_s) against log(N) over finished rows."""
    pts = [(math.log(r["n"]), math.log(r["cpu_s"])) for r in rows if r["status"] == "ok"]
    if len(pts) < 2:
        return None
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    return sum((x - mx) * (y - my) for x, y in pts) / sxx


def measure(args: argparse.Namespace) -> None:
    here = str(Path(__file__).resolve().parent.parent / "src")
    out: dict = {"date_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
                 "machine": f"{platform.node()}: {os.cpu_count()} cores, "
                            f"{platform.processor() or platform.machine()}, "
                            f"Python {platform.python_version()}",
                 "load_average_at_start": os.getloadavg(), "density": DENSITY,
                 "seed": SEED, "drones": args.drones, "layout": args.layout, "rows": []}
    trees = [("new", here, args.sizes)]
    if args.old_src:
        trees.append(("old", args.old_src, [n for n in args.sizes if n in args.old_sizes]))
    out["numba_startup"] = {label: numba_startup(src) for label, src, _ in trees}
    for planner in args.planners:
        for label, src, sizes in trees:
            for n in sizes:
                if n > args.max_n.get(planner, 10**9):
                    continue
                row = {"code": label, "planner": planner, "n": n,
                       **run_one(src, planner, n, args.timeout, args.warm_max_n,
                                 args.drones, args.layout)}
                out["rows"].append(row)
                print(json.dumps(row), flush=True)
                if row["status"] != "ok":
                    break  # larger fields will not finish either
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")


def report(path: str, figure: str | None, table: bool) -> None:
    data = json.loads(Path(path).read_text())
    rows = data["rows"]
    planners = list(dict.fromkeys(r["planner"] for r in rows))
    if table:
        sizes = sorted({r["n"] for r in rows})
        print(f"Measured {data['date_utc']} on {data['machine']} (load average at start "
              f"{', '.join(f'{x:.1f}' for x in data['load_average_at_start'])}); "
              f"{data.get('drones', 1)} drone(s), {data.get('layout', 'grown')} layout.\n")
        print("| planner | code | " + " | ".join(f"{n:,}" for n in sizes)
              + " | exponent (CPU) |")
        print("|---|---|" + "---|" * len(sizes) + "---|")
        for p in planners:
            for code in ("new", "old"):
                mine = [r for r in rows if r["planner"] == p and r["code"] == code]
                if not mine:
                    continue
                cells = []
                for n in sizes:
                    r = next((r for r in mine if r["n"] == n), None)
                    cells.append("" if r is None else
                                 (f"{r['cpu_s']:.2f} s, {r['wall_s']:.2f} s wall, "
                                  f"{r['peak_mb']:.0f} MB") if r["status"] == "ok"
                                 else r["status"])
                k = exponent(mine)
                print(f"| {p} | {code} | " + " | ".join(cells) + " | "
                      + ("" if k is None else f"{k:.2f}") + " |")
        print("\nRatios old / new (CPU s, peak MB), same run:\n")
        print("| planner | N | CPU old / new | peak MB old / new |")
        print("|---|---|---|---|")
        for p in planners:
            for n in sizes:
                a = next((r for r in rows if r["planner"] == p and r["n"] == n
                          and r["code"] == "old" and r["status"] == "ok"), None)
                b = next((r for r in rows if r["planner"] == p and r["n"] == n
                          and r["code"] == "new" and r["status"] == "ok"), None)
                if a and b:
                    print(f"| {p} | {n:,} | {a['cpu_s'] / b['cpu_s']:.1f} | "
                          f"{a['peak_mb'] / b['peak_mb']:.1f} |")
        warm = [r for r in rows if r["status"] == "ok" and "warm_cpu_s" in r]
        if warm:
            print("\nThe first mission in a fresh process (it loads the compiled kernels "
                  "from numba's cache) and the same mission again in that process, CPU s:\n")
            print("| planner | code | N | first | again |")
            print("|---|---|---|---|---|")
            for r in warm:
                print(f"| {r['planner']} | {r['code']} | {r['n']:,} | {r['cpu_s']:.2f} | "
                      f"{r['warm_cpu_s']:.2f} |")
        for code, t in data.get("numba_startup", {}).items():
            print(f"\nnumba's start-up in a fresh process ({code} code; the first call of "
                  f"one small cached kernel after the imports): {t['cpu_s']:.2f} CPU s, "
                  f"{t['wall_s']:.2f} s wall.")
    if figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        for i, p in enumerate(planners):
            for code, style in (("new", "-o"), ("old", ":x")):
                mine = sorted((r for r in rows if r["planner"] == p and r["code"] == code
                               and r["status"] == "ok"), key=lambda r: r["n"])
                if not mine:
                    continue
                label = f"{p} ({code} code)"
                axes[0].loglog([r["n"] for r in mine], [r["cpu_s"] for r in mine], style,
                               color=f"C{i}", label=label)
                axes[1].loglog([r["n"] for r in mine], [r["peak_mb"] for r in mine], style,
                               color=f"C{i}", label=label)
        axes[0].set(xlabel="sensors N", ylabel="CPU time of run_mission, s",
                    title="time against N (density 0.048 / m^2)")
        axes[1].set(xlabel="sensors N", ylabel="peak resident memory, MB",
                    title="memory against N")
        axes[0].legend(fontsize=7)
        fig.suptitle(f"{data['machine']}, {data['date_utc']}", fontsize=8)
        fig.tight_layout()
        Path(figure).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(figure, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="benchmarks/results/scale.json")
    ap.add_argument("--sizes", type=int, nargs="+",
                    default=[480, 2000, 10_000, 50_000, 100_000])
    ap.add_argument("--planners", nargs="+", default=list(PLANNERS))
    ap.add_argument("--old-src", default=None)
    ap.add_argument("--old-sizes", type=int, nargs="+", default=[480, 2000, 10_000])
    ap.add_argument("--timeout", type=float, default=300.0)
    ap.add_argument("--warm-max-n", type=int, default=480,
                    help="up to this N, also time the same mission again in the process")
    ap.add_argument("--max-n", type=json.loads, default={},
                    help='largest N per planner, JSON, e.g. \'{"ssedmag": 10000}\'')
    ap.add_argument("--plot", default=None, help="report on this results file instead")
    ap.add_argument("--figure", default=None)
    ap.add_argument("--table", action="store_true")
    ap.add_argument("--drones", type=int, default=1)
    ap.add_argument("--layout", default="grown", help="deployment layout (e.g. uniform)")
    args = ap.parse_args()
    if args.plot:
        report(args.plot, args.figure, args.table)
    else:
        measure(args)


if __name__ == "__main__":
    main()
