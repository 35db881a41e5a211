"""Where a sweep's CPU goes beyond its missions (issue 22 item 4).

Run as::

    .venv/bin/python benchmarks/sweep_overhead.py --out benchmarks/results/sweep_overhead.json
    .venv/bin/python benchmarks/sweep_overhead.py --old-src /tmp/sedmag-main/src  # + main

One sweep (``--planner``, ``--sensors``, ``--seeds`` missions; 40 by default) three ways:

* ``missions``: the same tasks one after the other in one warm process
  (:func:`~sedmag.study.tasks.run_task`, after one mission that loads the kernels): the
  CPU the missions themselves need, the floor;
* ``sedmag sweep --workers 1`` and ``--workers 2`` (a temporary store), each as a process
  of its own: its CPU split into the driver (the ``sedmag`` process itself: imports, the
  study, the store, the runner; with ``--workers 1`` also the missions) and the rest of
  its process tree (workers, and a forkserver if any: this process is made the reaper
  of orphans, Linux ``PR_SET_CHILD_SUBREAPER``, and waits for them all).

``overhead`` is a sweep's total CPU less the missions' floor, as a share of its total;
``driver share`` the driver's CPU (less the missions it ran itself) over the total.
Every source tree (``--old-src`` for main, measured in the same run) uses the same
interpreter and the same numba cache state (warm: ``sedmag warmup`` first).

Measured (2-core x86_64 machine, 2026-12-22, load average 4-8 from other jobs;
docs/scale.md): with ``--sensors 20 --seeds 4`` (the workers' start-up alone) a
2-worker sweep's processes besides the driver took 5.76 CPU s on the base (434e7e9),
3.80 with the lazy ``sedmag.study`` package and 2.54 with the forkserver preload; the
default 40-mission sweep: driver share 8-10 %, overhead 27-39 % (noisy under load).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

_FLOOR = r"""
import json, sys, time
from sedmag.study.sweep import sweep_tasks
from sedmag.study.tasks import run_task
planner, sensors, seeds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
tasks = sweep_tasks([planner], [sensors], range(seeds))
run_task(tasks[0])  # load the cached kernels
c0 = time.process_time()
for t in tasks:
    run_task(t)
print(json.dumps({"cpu_s": time.process_time() - c0}))
"""

_SWEEP = r"""
import atexit, json, resource, sys
out = sys.argv.pop(1)
def report():
    me, kids = (resource.getrusage(w) for w in (resource.RUSAGE_SELF,
                                                resource.RUSAGE_CHILDREN))
    with open(out, "w") as f:
        json.dump({"driver_cpu_s": me.ru_utime + me.ru_stime,
                   "workers_cpu_s": kids.ru_utime + kids.ru_stime,
                   "driver_peak_mb": me.ru_maxrss / 1024.0,
                   "worker_peak_mb": kids.ru_maxrss / 1024.0}, f)
atexit.register(report)
sys.argv[0] = "sedmag"
from sedmag._entry import main
main()
"""


def _env(src: str | None) -> dict[str, str]:
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = src
    return env


def floor(src: str | None, planner: str, sensors: int, seeds: int) -> float:
    """CPU s of the sweep's missions in one warm process."""
    out = subprocess.run([sys.executable, "-c", _FLOOR, planner, str(sensors), str(seeds)],
                         capture_output=True, text=True, check=True, env=_env(src))
    return float(json.loads(out.stdout.splitlines()[-1])["cpu_s"])


def _subreaper() -> bool:
    """Make this process the reaper of its descendants' orphans (Linux), so that a
    worker-starting process that outlives the sweep (a forkserver ends after it) is
    counted too."""
    try:
        import ctypes

        return ctypes.CDLL(None).prctl(36, 1, 0, 0, 0) == 0  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        return False


def _reap() -> None:
    """Wait for every remaining descendant (orphans reparented to this process)."""
    while True:
        try:
            os.waitpid(-1, 0)
        except ChildProcessError:
            return


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def sweep(src: str | None, planner: str, sensors: int, seeds: int, workers: int) -> dict:
    """The CPU of one ``sedmag sweep`` process tree, its driver apart."""
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "rusage.json"
        cmd = [sys.executable, "-c", _SWEEP, str(report), "sweep", "--planner", planner,
               "--sensors", str(sensors), "--seeds", str(seeds), "--workers", str(workers),
               "--store", str(Path(tmp) / "store")]
        before = _children_cpu()
        subprocess.run(cmd, capture_output=True, text=True, check=True, env=_env(src))
        _reap()
        tree = _children_cpu() - before
        out = dict(json.loads(report.read_text()))
        out["tree_cpu_s"] = tree
        out["workers_cpu_s"] = tree - out["driver_cpu_s"]  # every process but the driver
        return out


def measure(src: str | None, planner: str, sensors: int, seeds: int) -> dict:
    missions = floor(src, planner, sensors, seeds)
    row: dict = {"missions": seeds, "missions_cpu_s": missions}
    for workers in (1, 2):
        s = sweep(src, planner, sensors, seeds, workers)
        total = s["tree_cpu_s"]
        driver_own = s["driver_cpu_s"] - (missions if workers == 1 else 0.0)
        row[f"workers{workers}"] = {**s, "total_cpu_s": total,
                                    "overhead_share": (total - missions) / total,
                                    "driver_share": driver_own / total}
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planner", default="sedmag")
    ap.add_argument("--sensors", type=int, default=240)
    ap.add_argument("--seeds", type=int, default=40)
    ap.add_argument("--old-src", nargs="*", default=[],
                    help="also measure these source trees (main, ...), named by their path")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    _subreaper()
    trees = {"this": None, **{src: src for src in args.old_src}}
    rows = {}
    for name, src in trees.items():
        rows[name] = row = measure(src, args.planner, args.sensors, args.seeds)
        for w in (1, 2):
            r = row[f"workers{w}"]
            print(f"{name}: {args.seeds} missions {row['missions_cpu_s']:.2f} CPU s; "
                  f"--workers {w}: total {r['total_cpu_s']:.2f} CPU s (driver "
                  f"{r['driver_cpu_s']:.2f}, workers {r['workers_cpu_s']:.2f}), overhead "
                  f"{100 * r['overhead_share']:.0f} %, driver share "
                  f"{100 * r['driver_share']:.0f} %")
    if args.out:
        meta = {"date": datetime.datetime.now(datetime.UTC).isoformat(timespec="minutes"),
                "machine": platform.processor() or platform.machine(),
                "cpus": os.cpu_count(), "load": os.getloadavg(), "planner": args.planner,
                "sensors": args.sensors, "seeds": args.seeds}
        Path(args.out).write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
