"""The yardstick table of docs/bounds.md: every planner's path / lower bound, path /
oracle and RMSE / CRLB at 80 to 480 sensors on held-out seeds.

    .venv/bin/python benchmarks/bounds_table.py --seeds 10 --first-seed 1000 --out FILE.md

For each sensor count (the paper's 100 m x 100 m field, grown layout, one drone, the
default measured reception) and seed, every registered planner flies the same field; the
first mission of a field also computes the oracle's path (``oracle=True``; the field and
so the oracle do not depend on the planner). Prints, per count, the field's mean bound
parts and oracle, then per planner the mean over the seeds of ``path_over_bound``,
path / oracle, ``rmse_over_crlb`` and ``localized_ratio``. One process (the numbers do
not depend on it).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path
from typing import Any

from sedmag import Scenario, get_planner, run_mission
from sedmag.planners import planner_names

COUNTS = (80, 160, 320, 480)


def _mean(values: list[float | None]) -> float:
    v = [x for x in values if x is not None]
    return statistics.fmean(v) if v else float("nan")


def measure(counts: tuple[int, ...], seeds: range) -> dict[int, dict[str, Any]]:
    out: dict[int, dict[str, Any]] = {}
    for n in counts:
        fields: list[dict[str, float]] = []
        per: dict[str, list[dict[str, Any]]] = {p: [] for p in planner_names()}
        for seed in seeds:
            oracle = None
            for i, name in enumerate(planner_names()):
                result = run_mission(Scenario(sensors=n, oracle=i == 0), get_planner(name),
                                     seed=seed)
                m = result.metrics()
                if i == 0:
                    oracle = m["path_oracle_m"]
                    b = result.path_bound
                    assert b is not None
                    fields.append({"bound": b.lower_bound_m, "covering": b.covering_m,
                                   "holes": b.hole_covering_m, "tree": b.spanning_tree_m,
                                   "delta": b.covering_radius_m, "oracle": oracle})
                m["path_over_oracle"] = m["path_length_m"] / oracle if oracle else None
                per[name].append(m)
            print(f"n={n} seed={seed} done", file=sys.stderr, flush=True)
        out[n] = {"fields": fields, "planners": per}
    return out


def table(data: dict[int, dict[str, Any]]) -> str:
    counts = list(data)
    lines = ["| field | " + " | ".join(f"N = {n}" for n in counts) + " |",
             "|---|" + "---|" * len(counts)]
    for key, label in (("delta", "covering radius delta, m"),
                       ("covering", "covering bound over the region, m"),
                       ("holes", "covering bound over the sensors' disks, m"),
                       ("tree", "spanning-tree bound, m"),
                       ("bound", "`path_lower_bound_m`, m"),
                       ("oracle", "`path_oracle_m`, m")):
        lines.append(f"| {label} | " + " | ".join(
            f"{_mean([f[key] for f in data[n]['fields']]):.0f}" if key != "delta" else
            f"{_mean([f[key] for f in data[n]['fields']]):.1f}" for n in counts) + " |")
    for key, label, fmt in (("path_over_bound", "path / `path_lower_bound_m`", ".2f"),
                            ("path_over_oracle", "path / `path_oracle_m`", ".2f"),
                            ("rmse_over_crlb", "RMSE / CRLB (`rmse_over_crlb`)", ".2f"),
                            ("localized_ratio", "localized ratio", ".3f")):
        lines += ["", f"| {label} | " + " | ".join(f"N = {n}" for n in counts) + " |",
                  "|---|" + "---|" * len(counts)]
        for name in planner_names():
            lines.append(f"| {name} | " + " | ".join(
                format(_mean([m[key] for m in data[n]["planners"][name]]), fmt)
                for n in counts) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--sensors", type=int, nargs="*", default=list(COUNTS))
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    text = table(measure(tuple(args.sensors), range(args.first_seed,
                                                     args.first_seed + args.seeds)))
    sys.stdout.write(text)
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
