"""The fault table of docs/faults.md: each fault at two levels, per planner.

    .venv/bin/python benchmarks/faults_table.py --seeds 20 --first-seed 1000 --workers 2

Prints a markdown table (and writes it with ``--out FILE``): for every fault level and
planner, the mean over the seeds of the failure ratio (over live sensors), the live
sensors left, RMSE, energy (paper eq. 13), latency and beacons sent, with the fault-free
missions on the same seeds as the reference rows. Every mission is a
:class:`~sedmag.study.tasks.MissionTask` (the study runner's unit), so a row is a pure
function of its task: the table is the same on any number of workers.

``--grid consistency`` is issue 25's fault grid instead (240 sensors; beacon loss 0.5 and
0.8, dead sensors 0.2 and 0.5, loss 0.5 + dead 0.2 + a 150 J battery; single drone),
with ``--unchecked`` the same missions without the sensors' consistency test of their
fixes (:mod:`sedmag.physics.consistency`), as before it: the table of docs/faults.md's
"No silently wrong sensor". Every table has the largest location error of a localized
sensor over the runs, the runs with a localized sensor more than half the radio range
off, and the mean number of fixes the sensors rejected. ``--compare BEFORE AFTER``
prints the before/after table of docs/faults.md from the two tables' files.

Single-drone rows leave out SSEDMAG-reduced-balanced: with one drone it is
SSEDMAG-reduced (the same missions). The drone-failure rows fly 6 drones (the paper's
multi-drone scenario), where Zcurve and the balanced variant are the paper's planners.
"""

from __future__ import annotations

import argparse
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from sedmag.study.tasks import MissionTask

SINGLE = ("sedmag", "ssedmag", "ssedmag-reduced", "dreams", "zcurve")
MULTI = ("sedmag", "ssedmag", "ssedmag-reduced", "ssedmag-reduced-balanced", "dreams",
         "zcurve")
BASE: dict[str, Any] = {"sensors": 240, "region_size": 100}

#: (fault, level label, extra scenario keys, drones, planners)
LEVELS: tuple[tuple[str, str, dict[str, Any], int, tuple[str, ...]], ...] = (
    ("none", "-", {}, 1, SINGLE),
    ("beacon loss", "P = 0.1", {"beacon_loss": 0.1}, 1, SINGLE),
    ("beacon loss", "P = 0.3", {"beacon_loss": 0.3}, 1, SINGLE),
    ("dead sensors", "F = 0.05", {"dead_sensors": 0.05}, 1, SINGLE),
    ("dead sensors", "F = 0.1", {"dead_sensors": 0.1}, 1, SINGLE),
    ("battery", "E = 200 J", {"battery_j": 200.0}, 1, SINGLE),
    ("battery", "E = 100 J", {"battery_j": 100.0}, 1, SINGLE),
    ("none (6 drones)", "-", {}, 6, MULTI),
    ("drone failure (6 drones)", "0@120", {"drone_failure": "0@120"}, 6, MULTI),
    ("drone failure (6 drones)", "0@60", {"drone_failure": "0@60"}, 6, MULTI),
)

#: issue 25's fault grid (docs/faults.md, "No silently wrong sensor")
CONSISTENCY: tuple[tuple[str, str, dict[str, Any], int, tuple[str, ...]], ...] = (
    ("beacon loss", "P = 0.5", {"beacon_loss": 0.5}, 1, SINGLE),
    ("beacon loss", "P = 0.8", {"beacon_loss": 0.8}, 1, SINGLE),
    ("dead sensors", "F = 0.2", {"dead_sensors": 0.2}, 1, SINGLE),
    ("dead sensors", "F = 0.5", {"dead_sensors": 0.5}, 1, SINGLE),
    ("loss + dead + battery", "P = 0.5, F = 0.2, E = 150 J",
     {"beacon_loss": 0.5, "dead_sensors": 0.2, "battery_j": 150.0}, 1, SINGLE),
)
GRIDS = {"faults": LEVELS, "consistency": CONSISTENCY}


def tasks(seeds: range, grid: str = "faults", *, unchecked: bool = False) -> list[MissionTask]:
    """Every mission of the table, in table order (``unchecked``: every fix counts, the
    paper's rule, ``fix_test = "none"``)."""
    check = {"fix_test": "none"} if unchecked else {}
    out = []
    for fault, label, extra, drones, planners in GRIDS[grid]:
        for planner in planners:
            for seed in seeds:
                out.append(MissionTask("faults", len(out), f"{fault}|{label}|{planner}",
                                       planner, {}, {**BASE, **extra, **check, "drones": drones},
                                       seed))
    return out


def run(task: MissionTask) -> dict[str, Any]:
    """One mission's row (:func:`~sedmag.study.tasks.run_task`) plus what the study row
    leaves out: the fixes rejected and the localized sensors more than half the radio
    range off."""
    from sedmag.planners.registry import build, from_portable
    from sedmag.study.tasks import build_scenario
    from sedmag.world.mission import run_mission

    planner = build(task.planner, from_portable(task.planner, task.factory), task.options)
    result = run_mission(build_scenario(task.scenario), planner, seed=task.seed)
    m = result.metrics()
    half = result.scenario["sensor_range_m"] / 2
    return {"series": task.series, "failure_ratio": m["failure_ratio"],
            "unlocalized": m["faults"]["sensors_remaining"] if "faults" in m
            else int(round(m["failure_ratio"] * m["sensors"])),
            **{k: m[k] for k in ("rmse_m", "max_error_m", "energy_j", "latency_s",
                                 "beacon_points", "fixes_rejected")},
            "far_off": int((result.errors_m[result.localized] > half).sum())}


def _mean(values: list[float | None]) -> float:
    finite = [v for v in values if v is not None and math.isfinite(v)]
    return sum(finite) / len(finite) if finite else math.nan


def _max(values: list[float | None]) -> float:
    finite = [v for v in values if v is not None and math.isfinite(v)]
    return max(finite) if finite else math.nan


def table(rows: list[dict[str, Any]]) -> str:
    """The markdown table of the missions' rows (means over seeds)."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(r["series"], []).append(r)
    lines = ["| fault | level | planner | runs | failure (%) | live sensors left | "
             "RMSE (m) | max error (m) | runs off > r/2 | rejected fixes | energy (J) | "
             "latency (s) | beacons sent |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for series, group in groups.items():
        fault, label, planner = series.split("|")
        left = _mean([r["unlocalized"] for r in group])
        lines.append(
            f"| {fault} | {label} | {planner} | {len(group)} | "
            f"{100 * _mean([r['failure_ratio'] for r in group]):.2f} | {left:.2f} | "
            f"{_mean([r['rmse_m'] for r in group]):.3f} | "
            f"{_max([r['max_error_m'] for r in group]):.2f} | "
            f"{sum(1 for r in group if r['far_off'])} | "
            f"{_mean([r['fixes_rejected'] for r in group]):.1f} | "
            f"{_mean([r['energy_j'] for r in group]):.1f} | "
            f"{_mean([r['latency_s'] for r in group]):.1f} | "
            f"{_mean([r['beacon_points'] for r in group]):.0f} |")
    return "\n".join(lines) + "\n"


def _parse(text: str) -> dict[tuple[str, str, str], dict[str, str]]:
    """The rows of a :func:`table`, by (fault, level, planner)."""
    lines = [line for line in text.splitlines() if line.startswith("|")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    out = {}
    for line in lines[2:]:
        cells = dict(zip(head, (c.strip() for c in line.strip("|").split("|")), strict=True))
        out[(cells["fault"], cells["level"], cells["planner"])] = cells
    return out


def compare(before: str, after: str) -> str:
    """The before/after table of docs/faults.md from two :func:`table` texts of the same
    grid: without the sensors' test (``--unchecked``) and with it."""
    old, new = _parse(before), _parse(after)
    lines = ["| fault | level | planner | failure (%) before | after | change (points) | "
             "max error (m) before | after | runs off > r/2 before | after | "
             "beacons before | after |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for key, a in new.items():
        b = old[key]
        change = float(a["failure (%)"]) - float(b["failure (%)"])
        lines.append(f"| {' | '.join(key)} | {b['failure (%)']} | {a['failure (%)']} | "
                     f"{change:+.2f} | {b['max error (m)']} | {a['max error (m)']} | "
                     f"{b['runs off > r/2']} | {a['runs off > r/2']} | "
                     f"{b['beacons sent']} | {a['beacons sent']} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--grid", choices=sorted(GRIDS), default="faults")
    parser.add_argument("--unchecked", action="store_true",
                        help="fixes count without the sensors' consistency test")
    parser.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"),
                        help="print the before/after table of two tables' files "
                             "(--unchecked, then checked) instead of running missions")
    args = parser.parse_args(argv)
    if args.compare is not None:
        sys.stdout.write(compare(args.compare[0].read_text(), args.compare[1].read_text()))
        return 0
    todo = tasks(range(args.first_seed, args.first_seed + args.seeds), args.grid,
                 unchecked=args.unchecked)
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(run, todo, chunksize=4))
    text = table(rows)
    if args.out is not None:
        tmp = args.out.with_name(args.out.name + ".tmp")
        tmp.write_text(text)
        tmp.replace(args.out)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
