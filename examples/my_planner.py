"""Your own planner against SEDMAG: a complete planner, registered, swept, compared.

``LatticePlanner`` beacons on a triangular lattice of side ``spacing * r`` over its
sector (r: the sensor range), lane by lane. Every point of a triangle of side at most r
is within r of its three corners, so each sensor can hear three non-collinear beacons.
It is registered as ``lattice``, swept with SEDMAG on the same fields (same sensor
count and seed), and compared seed by seed (paired differences, 95 % intervals).

Run: ``.venv/bin/python examples/my_planner.py [--sensors 80 160] [--seeds 5]``
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

from sedmag import register_planner, sweep
from sedmag.protocol import Beacon, Hello, MoveTo
from sedmag.study.stats import paired_comparison


@dataclass(frozen=True)
class LatticePlanner:
    """Beacons on a triangular lattice (side ``spacing`` x the sensor range)."""

    name: str = "lattice"
    spacing: float = 0.9

    def plan(self, brief, rng):
        yield Hello()  # the protocol's first exchange (this planner ignores the tables)
        xs, ys = zip(*brief.sector, strict=True)
        side = self.spacing * brief.sensor_range_m
        lane = side * math.sqrt(3) / 2
        for row in range(math.ceil((max(ys) - min(ys)) / lane) + 1):
            y = min(ys) + row * lane
            offset = side / 2 if row % 2 else 0.0
            points = [min(xs) + offset + k * side
                      for k in range(math.ceil((max(xs) - min(xs)) / side) + 1)]
            for x in points if row % 2 == 0 else reversed(points):  # boustrophedon
                yield MoveTo(x, y)
                yield Beacon(brief.sensor_range_m)
        return {"lattice_side_m": side}  # reported in the metrics' planner_info


METRICS = ("failure_ratio", "rmse_m", "beacon_points", "path_length_m", "energy_j")


def comparison_table(rows, a="lattice", b="sedmag"):
    """Markdown: per sensor count and metric, the mean of ``a`` and ``b`` and their paired
    difference ``a - b`` with its 95 % interval over the shared seeds."""
    lines = [f"| sensors | metric | {a} | {b} | {a} - {b} [95 % CI] | {a} lower |",
             "|---|---|---|---|---|---|"]
    for n in sorted({r["sensors"] for r in rows}):
        for m in METRICS:
            by = {p: {r["seed"]: r[m] for r in rows if r["sensors"] == n and r["planner"] == p}
                  for p in (a, b)}
            c = paired_comparison(by[a], by[b])
            d, pairs = c.difference, c.a_lower + c.a_higher + c.ties
            lines.append(f"| {n} | {m} | {c.mean_a:.4g} | {c.mean_b:.4g} | {d.estimate:+.4g} "
                         f"[{d.low:+.4g}, {d.high:+.4g}] | {c.a_lower}/{pairs} |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sensors", type=int, nargs="+", default=[80, 160])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    register_planner("lattice", LatticePlanner, overwrite=True)
    rows = sweep(["lattice", "sedmag"], sensors=args.sensors, seeds=args.seeds,
                 workers=args.workers)
    print(comparison_table(rows))
    return rows


if __name__ == "__main__":  # needed with workers > 1: they start by importing this file
    main()
