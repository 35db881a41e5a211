"""Digest of the CLI's outputs over seeds x planners, to show a change kept them byte-identical.

A refactoring (the layout of issue 19, say) must not change a single result. This runs
``sedmag run`` for every registered planner on a few seeds and drone counts, in separate
processes exactly as a user would, and records a SHA-256 of each output: the metrics JSON
(with its ``*_time_s`` wall-time fields and ``sedmag_version`` removed, the only fields
allowed to differ between two runs), the metrics table printed on stdout (without its
wall-time rows), the trace CSV and the WPL flight files (one per drone). Run it before and after::

    .venv/bin/python tools/output_digest.py --out before.json          # on the old commit
    .venv/bin/python tools/output_digest.py --against before.json      # on the new one

``--against`` exits 1 and names every case whose digest changed.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

SEEDS = (0, 1, 2, 3, 4)
DRONES = (1, 3)
SENSORS = 160


def _planners() -> list[str]:
    out = subprocess.run([sys.executable, "-m", "sedmag", "planners"], check=True,
                         capture_output=True, text=True).stdout
    return [line.strip() for line in out.splitlines() if line.strip()]


def _strip_wall_times(value: object) -> object:
    if isinstance(value, dict):
        return {k: _strip_wall_times(v) for k, v in value.items()
                if not k.endswith("_time_s") and k != "sedmag_version"}
    if isinstance(value, list):
        return [_strip_wall_times(v) for v in value]
    return value


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def run_case(planner: str, seed: int, drones: int) -> dict[str, str]:
    """Run one mission through the CLI; the digest of each of its outputs."""
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        cmd = [sys.executable, "-m", "sedmag", "run", "--planner", planner, "--seed", str(seed),
               "--drones", str(drones), "--sensors", str(SENSORS),
               "--json", str(d / "m.json"), "--trace", str(d / "t.csv"),
               "--origin", "48.0,11.0", "--wpl", str(d / "f.waypoints")]
        proc = subprocess.run(cmd, capture_output=True, env={**os.environ, "COLUMNS": "100"})
        if proc.returncode != 0:
            return {"exit": str(proc.returncode), "stderr": _sha(proc.stderr)}
        metrics = json.loads((d / "m.json").read_text())
        table = b"\n".join(line for line in proc.stdout.splitlines()
                           if b"time" not in line.lower())
        files = {f.name: _sha(f.read_bytes()) for f in sorted(d.iterdir())
                 if f.name not in ("m.json",)}
        return {"metrics": _sha(json.dumps(_strip_wall_times(metrics), sort_keys=True).encode()),
                "stdout": _sha(table), **files}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="write the digests here (JSON)")
    parser.add_argument("--against", type=Path, help="compare with digests written before")
    parser.add_argument("--jobs", type=int, default=2, help="missions run at once")
    args = parser.parse_args()
    cases = [(p, s, m) for p in _planners() for s in SEEDS for m in DRONES]
    with ThreadPoolExecutor(args.jobs) as pool:
        digests = dict(zip((f"{p} seed={s} drones={m}" for p, s, m in cases),
                           pool.map(lambda c: run_case(*c), cases), strict=True))
    print(f"{len(digests)} cases: {len(_planners())} planners x seeds {SEEDS} x drones {DRONES}")
    if args.out:
        args.out.write_text(json.dumps(digests, indent=1, sort_keys=True) + "\n")
    if args.against:
        before = json.loads(args.against.read_text())
        changed = sorted(k for k in before.keys() | digests.keys()
                         if before.get(k) != digests.get(k))
        for key in changed:
            print(f"changed: {key}: {before.get(key)} -> {digests.get(key)}")
        print("identical" if not changed else f"{len(changed)} of {len(before)} cases changed")
        sys.exit(1 if changed else 0)


if __name__ == "__main__":
    main()
