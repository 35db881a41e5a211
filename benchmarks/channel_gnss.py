"""The channel and GNSS table of docs/real-world.md: every planner's localization and RMSE
under the air-to-ground channel at several altitudes and drone position errors.

    .venv/bin/python benchmarks/channel_gnss.py --fields 20 --first-seed 1000 --workers 2

A real drone's radio (``cc2420-0dbm``: 0 dBm, a 72.05 m range) over 240 sensors on a
square of side 570 m, which gives the paper's mean degree (about 12 neighbours: 240 x pi
r^2 / A), suburban ``--channel a2g``, altitudes 5, 20 and 40 m, ``--gnss-sigma`` 0, 1 and
3 m; one drone. Each cell is the mean over the fields (seeds first-seed ..) of the
localized ratio and the RMSE, with the RMSE's 95 % t half-width. A mission is a pure
function of its arguments, so the table is the same on any number of workers.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from itertools import product
from pathlib import Path

from scipy import stats

from sedmag import Scenario, get_planner, run_mission
from sedmag.core.config import DroneConfig, radio_preset
from sedmag.core.errors import PlannerError
from sedmag.planners import planner_names

SIDE_M = 570.0
ALTITUDES_M = (5.0, 20.0, 40.0)
GNSS_SIGMAS_M = (0.0, 1.0, 3.0)


def mission(planner: str, altitude: float, gnss: float, seed: int) -> tuple[float, float]:
    """(localized ratio, RMSE m) of one mission; (NaN, NaN) if the planner broke the
    protocol (counted in the table as a crash, a planner bug to fix)."""
    region = ((0.0, 0.0), (SIDE_M, 0.0), (SIDE_M, SIDE_M), (0.0, SIDE_M))
    scenario = Scenario(sensors=240, region=region,
                        radio=radio_preset("cc2420-0dbm", channel="a2g"),
                        drone=DroneConfig(altitude_m=altitude, gnss_sigma_m=gnss))
    try:
        result = run_mission(scenario, get_planner(planner), seed=seed)
    except PlannerError:
        return math.nan, math.nan
    return result.localized_ratio, result.rmse_m


def _cell(values: list[tuple[float, float]]) -> str:
    crashed = sum(math.isnan(v[0]) for v in values)
    if crashed:
        return f"{crashed} crashed" + (", " + _cell([v for v in values if not math.isnan(v[0])])
                                       if crashed < len(values) else "")
    loc = statistics.mean(v[0] for v in values)
    rmse = [v[1] for v in values if math.isfinite(v[1])]
    if not rmse:
        return f"{100 * loc:.1f} %, n/a"
    half = stats.t.ppf(0.975, len(rmse) - 1) * statistics.stdev(rmse) / math.sqrt(len(rmse)) \
        if len(rmse) > 1 else float("nan")
    return f"{100 * loc:.1f} %, {statistics.mean(rmse):.2f} ± {half:.2f} m"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fields", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--planners", nargs="*", default=None)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    planners = args.planners or [p for p in planner_names()
                                 if p != "ssedmag-reduced-balanced"]  # = reduced, 1 drone
    seeds = range(args.first_seed, args.first_seed + args.fields)
    grid = list(product(planners, ALTITUDES_M, GNSS_SIGMAS_M, seeds))
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(mission, *zip(*grid, strict=True), chunksize=4))
    by: dict[tuple[str, float, float], list[tuple[float, float]]] = {}
    for (p, h, g, _), r in zip(grid, results, strict=True):
        by.setdefault((p, h, g), []).append(r)
    head = [f"h {h:g} m, GNSS {g:g} m" for h, g in product(ALTITUDES_M, GNSS_SIGMAS_M)]
    lines = ["| planner | " + " | ".join(head) + " |", "|---" * (len(head) + 1) + "|"]
    for p in planners:
        lines.append(f"| {p} | " + " | ".join(_cell(by[p, h, g]) for h, g in
                                              product(ALTITUDES_M, GNSS_SIGMAS_M)) + " |")
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if args.out is not None:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
