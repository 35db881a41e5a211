"""What one beacon costs the simulator (issue 22 item 3): ``World.beacon`` in one compiled
call (:mod:`sedmag.world.truth_kernels`) against its numpy path (the code before it).

Run as::

    .venv/bin/python benchmarks/beacon_cost.py --sizes 480 10000 \
        --out benchmarks/results/beacon_cost.json

For each size a planner's mission is flown once (paper density 0.048 / m^2, seed 1000)
and its beacons (position, range, probe) recorded; the same beacons are then replayed,
``--repeats`` times each, on fresh worlds over the same field and radio seed, compiled
and numpy (``World(..., compiled=False)``) alternately, in this one process. The replies
are checked identical; the figure is the CPU time of the replay divided by the beacons
(microseconds per beacon, best of the repeats), plus the hearers per beacon.

Measured (2-core x86_64 machine, 2026-12-22 13:01 UTC, load average 7.3, ``--sizes 480
10000 --repeats 2``; docs/scale.md): 27.8 us compiled against 108.7 us numpy at 480
sensors (3.9x), 36.8 against 116.2 us at 10,000 (3.2x).
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import time
from pathlib import Path

import numpy as np

from sedmag import Scenario, get_planner, run_mission
from sedmag.field.build import build_deployment
from sedmag.world import truth
from sedmag.world.truth import World

DENSITY = 0.048
SEED = 1000


def _scenario(n: int) -> Scenario:
    side = math.sqrt(n / DENSITY)
    return Scenario(sensors=n, region=((0.0, 0.0), (side, 0.0), (side, side), (0.0, side)))


def record_beacons(n: int, planner: str) -> list[tuple[tuple[float, float], float, bool]]:
    """The beacons of one mission, in order."""
    beacons: list[tuple[tuple[float, float], float, bool]] = []
    original = truth.World.beacon

    def spy(self, position, range_m, *, probe=False):  # type: ignore[no-untyped-def]
        beacons.append(((float(position[0]), float(position[1])), float(range_m), probe))
        return original(self, position, range_m, probe=probe)

    truth.World.beacon = spy  # type: ignore[method-assign]
    try:
        run_mission(_scenario(n), get_planner(planner), seed=SEED)
    finally:
        truth.World.beacon = original  # type: ignore[method-assign]
    return beacons


def replay(n: int, beacons: list, compiled: bool) -> tuple[float, list[bytes], int]:
    """(CPU s of the beacons, their replies, hearers) on a fresh world."""
    scenario = _scenario(n)
    deploy_seq, radio_seq, _, _ = np.random.SeedSequence(SEED).spawn(4)  # as run_mission
    field = build_deployment(scenario, np.random.default_rng(deploy_seq))
    world = World(field, scenario, np.random.default_rng(radio_seq), compiled=compiled)
    replies = []
    c0 = time.process_time()
    for position, range_m, probe in beacons:
        replies.append(world.beacon(position, range_m, probe=probe))
    cpu = time.process_time() - c0
    blobs = [b for r in replies for b in (r.sensors.tobytes(), r.ground_distances_m.tobytes(),
                                          r.newly_localized.tobytes())]
    return cpu, blobs, sum(int(r.sensors.shape[0]) for r in replies)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[480, 10_000])
    ap.add_argument("--planner", default="ssedmag")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    rows = []
    for n in args.sizes:
        beacons = record_beacons(n, args.planner)
        replay(n, beacons[:50], True)  # load the cached kernels outside the timing
        best = {True: math.inf, False: math.inf}
        seen: dict[bool, list[bytes]] = {}
        hearers = 0
        for _ in range(args.repeats):
            for compiled in (True, False):
                cpu, blobs, hearers = replay(n, beacons, compiled)
                best[compiled] = min(best[compiled], cpu)
                seen[compiled] = blobs
        if seen[True] != seen[False]:
            raise SystemExit(f"{n} sensors: the compiled replies differ from numpy's")
        row = {"sensors": n, "planner": args.planner, "beacons": len(beacons),
               "hearers_per_beacon": hearers / len(beacons),
               "compiled_us": 1e6 * best[True] / len(beacons),
               "numpy_us": 1e6 * best[False] / len(beacons)}
        row["speedup"] = row["numpy_us"] / row["compiled_us"]
        rows.append(row)
        print(f"{n:>7} sensors, {len(beacons)} beacons ({row['hearers_per_beacon']:.1f} "
              f"hearers each): compiled {row['compiled_us']:.1f} us/beacon, numpy "
              f"{row['numpy_us']:.1f} us/beacon ({row['speedup']:.1f}x)")
    if args.out:
        meta = {"date": datetime.date.today().isoformat(), "machine": platform.processor()
                or platform.machine(), "cpus": os.cpu_count(),
                "load": os.getloadavg()[0]}
        Path(args.out).write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
