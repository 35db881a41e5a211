"""Start-up benchmark (issue 22): what a fresh process costs before and while it flies.

Each command runs in its own process, from the checkout's ``src`` (``PYTHONPATH``) with
the checkout's interpreter (``CHECKOUT/.venv/bin/python``, or ``--python``):

- ``import``: ``python -c "import sedmag.cli"``;
- ``--version``: ``python -m sedmag --version``;
- ``run cold``: a first ``sedmag run --planner sedmag --sensors 480`` with an empty numba
  cache (a fresh ``NUMBA_CACHE_DIR``): it compiles the kernels it needs;
- ``run warm``: the same mission again, on the cache the cold one filled;
- ``warmup cold`` / ``run after warmup``: ``sedmag warmup`` on an empty cache, then the
  mission (only where the checkout has the command).

CPU seconds are the child's user + system time (``resource.getrusage(RUSAGE_CHILDREN)``
before and after), peak RSS the child's own (``os.wait4``); the table gives the median
of ``--repeat`` runs (cold runs: ``--repeat-cold``), and with ``--baseline CHECKOUT``
(e.g. ``/work/main``) the same commands on that checkout in the same run, interleaved,
with this checkout's CPU over the baseline's. The load average is printed at the start
and the end.

    .venv/bin/python benchmarks/startup.py --baseline /work/main
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


def measure(cmd: list[str], env: dict[str, str]) -> dict[str, Any]:
    """Run ``cmd``: its CPU s, wall s, peak RSS (MB), exit status and stderr."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)
    assert proc.stderr is not None
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - wall
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"cpu_s": cpu, "wall_s": wall, "peak_mb": usage.ru_maxrss / 1024.0,
            "status": proc.returncode, "stderr": err.strip()[-300:]}


class Checkout:
    """One checkout's interpreter and source, and the commands run on it."""

    def __init__(self, path: Path, python: str | None) -> None:
        self.path = path
        self.python = python or str(path / ".venv" / "bin" / "python")
        self.env = {**os.environ, "PYTHONPATH": str(path / "src")}

    def run(self, args: list[str], cache: str | None = None) -> dict[str, Any]:
        env = dict(self.env)
        if cache is not None:
            env["NUMBA_CACHE_DIR"] = cache
        return measure([self.python, *args], env)

    def has_warmup(self) -> bool:
        out = subprocess.run([self.python, "-m", "sedmag", "warmup", "--help"], env=self.env,
                             capture_output=True)
        return out.returncode == 0


def commands(checkout: Checkout, mission: list[str], repeat: int, repeat_cold: int,
             tmp: Path) -> dict[str, list[dict[str, Any]]]:
    out: dict[str, list[dict[str, Any]]] = {}

    def add(name: str, row: dict[str, Any]) -> None:
        if row["status"] != 0:
            raise SystemExit(f"{checkout.path}: {name} failed ({row['status']}): "
                             f"{row['stderr']}")
        out.setdefault(name, []).append(row)

    for _ in range(repeat):
        add("import sedmag.cli", checkout.run(["-c", "import sedmag.cli"]))
        add("sedmag --version", checkout.run(["-m", "sedmag", "--version"]))
    for _ in range(repeat_cold):
        cache = tempfile.mkdtemp(dir=tmp)
        add("run cold", checkout.run(mission, cache))
        for _ in range(repeat):
            add("run warm", checkout.run(mission, cache))
    if checkout.has_warmup():
        for _ in range(repeat_cold):
            cache = tempfile.mkdtemp(dir=tmp)
            add("warmup cold", checkout.run(["-m", "sedmag", "warmup"], cache))
            add("run after warmup", checkout.run(mission, cache))
    return out


def summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    return {key: statistics.median(r[key] for r in rows) for key in ("cpu_s", "wall_s",
                                                                     "peak_mb")} | {
        "runs": len(rows)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkout", default=str(ROOT), help="the checkout measured (default: "
                    "this one)")
    ap.add_argument("--python", default=None, help="its interpreter (default: "
                    "CHECKOUT/.venv/bin/python)")
    ap.add_argument("--baseline", default=None, help="a second checkout (e.g. /work/main), "
                    "measured in the same run with its own .venv")
    ap.add_argument("--sensors", type=int, default=480)
    ap.add_argument("--seed", type=int, default=5000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--repeat-cold", type=int, default=1)
    ap.add_argument("--out", default=None, help="also write the results here (JSON)")
    args = ap.parse_args()
    mission = ["-m", "sedmag", "run", "--planner", "sedmag", "--sensors", str(args.sensors),
               "--seed", str(args.seed)]
    load_start = os.getloadavg()
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    this = Checkout(Path(args.checkout).resolve(), args.python)
    base = Checkout(Path(args.baseline).resolve(), None) if args.baseline else None
    with tempfile.TemporaryDirectory(prefix="sedmag-startup-") as tmp:
        results = {"this": summaries(commands(this, mission, args.repeat, args.repeat_cold,
                                              Path(tmp)))}
        if base is not None:
            results["baseline"] = summaries(commands(base, mission, args.repeat,
                                                     args.repeat_cold, Path(tmp)))
    load_end = os.getloadavg()
    print(f"# sedmag start-up, {started}, {os.cpu_count()} cores, load average "
          f"{' '.join(f'{x:.2f}' for x in load_start)} at the start, "
          f"{' '.join(f'{x:.2f}' for x in load_end)} at the end")
    print(f"# this: {this.path}" + (f"; baseline: {base.path}" if base else "")
          + f"; mission: sedmag, {args.sensors} sensors, seed {args.seed}")
    head = "| command | CPU s | wall s | peak MB |"
    if base is not None:
        head += " baseline CPU s | baseline wall s | baseline peak MB | CPU ratio |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for name, row in results["this"].items():
        cells = [name, f"{row['cpu_s']:.2f}", f"{row['wall_s']:.2f}", f"{row['peak_mb']:.0f}"]
        if base is not None:
            old = results["baseline"].get(name)
            cells += (["-"] * 4 if old is None else
                      [f"{old['cpu_s']:.2f}", f"{old['wall_s']:.2f}", f"{old['peak_mb']:.0f}",
                       f"{row['cpu_s'] / old['cpu_s']:.2f}"])
        print("| " + " | ".join(cells) + " |")
    if args.out:
        Path(args.out).write_text(json.dumps({"started": started, "load_start": load_start,
                                              "load_end": load_end, **results}, indent=1))


def summaries(rows: dict[str, list[dict[str, Any]]]) -> dict[str, dict[str, Any]]:
    return {name: summary(r) for name, r in rows.items()}


if __name__ == "__main__":
    sys.exit(main())
