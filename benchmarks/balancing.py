"""Localization-time balancing (paper Fig. 12): latency of ssedmag-reduced against
ssedmag-reduced-balanced with either predictor, 6 drones, on paired fields, and how well
each predictor foresees the simulated per-drone time. Writes a markdown report to
stdout and the Fig. 12-like figure. Run:

    .venv/bin/python benchmarks/balancing.py --seeds 1000-1039 --figure docs/figures/fig12.png
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from scipy import stats

from sedmag import Scenario, get_planner, run_mission

VARIANTS = {"unbalanced": ("ssedmag-reduced", {}),
            "paper": ("ssedmag-reduced-balanced", {"balance": "paper"}),
            "tour": ("ssedmag-reduced-balanced", {"balance": "tour"})}


def _one(task: tuple[str, str, int, int]) -> dict:
    variant, layout, sensors, seed = task
    name, options = VARIANTS[variant]
    r = run_mission(Scenario(sensors=sensors, drones=6, layout=layout),
                    get_planner(name, **options), seed=seed)
    split = r.planner_info["drones"][0]["split"]
    return {"variant": variant, "layout": layout, "sensors": sensors, "seed": seed,
            "localized_ratio": r.localized_ratio, "latency_s": r.latency_s,
            "path_length_m": r.path_length_m,
            "busy_s": [d.latency_s - d.wait_s for d in r.per_drone],
            "predicted_s": split.get("predicted_s"),
            "balance_time_s": split.get("balance_time_s", 0.0),
            "moves": len(split.get("moves", []))}


def _ci(values: np.ndarray) -> tuple[float, float]:
    mean = float(values.mean())
    if values.size < 2:
        return mean, float("nan")
    half = float(stats.t.ppf(0.975, values.size - 1) * values.std(ddof=1)
                 / np.sqrt(values.size))
    return mean, half


def report(rows: list[dict], out) -> None:
    by = {(r["variant"], r["layout"], r["sensors"], r["seed"]): r for r in rows}
    layouts = sorted({r["layout"] for r in rows})
    counts = sorted({r["sensors"] for r in rows})
    seeds = sorted({r["seed"] for r in rows})
    out.write(f"Seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} per point), 6 drones, "
              f"100 m x 100 m. Gain = 1 - balanced / unbalanced latency, paired by "
              f"field; mean with Student-t 95 % half-width; wins = missions where the "
              f"balanced latency is lower.\n\n")
    out.write("| layout | sensors | unbalanced (s) | paper (s) | gain, paper | wins | "
              "tour (s) | gain, tour | wins | localized |\n"
              "|---|---|---|---|---|---|---|---|---|---|\n")
    for layout in layouts:
        for n in counts:
            base = np.array([by[("unbalanced", layout, n, s)]["latency_s"] for s in seeds])
            cells = [layout, str(n), f"{base.mean():.1f}"]
            localized = min(by[(v, layout, n, s)]["localized_ratio"] for v in VARIANTS
                            for s in seeds)
            for variant in ("paper", "tour"):
                lat = np.array([by[(variant, layout, n, s)]["latency_s"] for s in seeds])
                gain, half = _ci(1.0 - lat / base)
                cells += [f"{lat.mean():.1f}", f"{100 * gain:.1f} ± {100 * half:.1f} %",
                          f"{int((lat < base).sum())}/{len(seeds)}"]
            cells.append(f"{localized:.3f}")
            out.write("| " + " | ".join(cells) + " |\n")
    out.write("\nPooled over the densities (every paired field of the layout):\n\n"
              "| layout | fields | gain, paper | wins | gain, tour | wins |\n"
              "|---|---|---|---|---|---|\n")
    for layout in layouts:
        base = np.array([by[("unbalanced", layout, n, s)]["latency_s"]
                         for n in counts for s in seeds])
        cells = [layout, str(base.size)]
        for variant in ("paper", "tour"):
            lat = np.array([by[(variant, layout, n, s)]["latency_s"]
                            for n in counts for s in seeds])
            gain, half = _ci(1.0 - lat / base)
            cells += [f"{100 * gain:.1f} ± {100 * half:.1f} %",
                      f"{int((lat < base).sum())}/{base.size}"]
        out.write("| " + " | ".join(cells) + " |\n")
    out.write("\nPredictors against the simulated per-drone time (latency less ground-"
              "station waits), after balancing: mean |predicted - simulated| / simulated "
              "and Pearson r over all drones.\n\n| layout | sensors | paper: error | "
              "paper: r | tour: error | tour: r |\n|---|---|---|---|---|---|\n")
    for layout in layouts:
        for n in counts:
            cells = [layout, str(n)]
            for variant in ("paper", "tour"):
                pred = np.concatenate([by[(variant, layout, n, s)]["predicted_s"]
                                       for s in seeds])
                busy = np.concatenate([by[(variant, layout, n, s)]["busy_s"] for s in seeds])
                ok = busy > 0
                err = np.abs(pred[ok] - busy[ok]) / busy[ok]
                r = stats.pearsonr(pred[ok], busy[ok])[0] if ok.sum() > 2 else float("nan")
                cells += [f"{100 * err.mean():.0f} %", f"{r:.2f}"]
            out.write("| " + " | ".join(cells) + " |\n")
    times = [r["balance_time_s"] for r in rows if r["variant"] != "unbalanced"]
    out.write(f"\nBalancing wall time: median {1000 * np.median(times):.0f} ms, max "
              f"{1000 * max(times):.0f} ms over {len(times)} missions.\n")


def figure(rows: list[dict], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sedmag.io.plots import save_figure

    layouts = sorted({r["layout"] for r in rows})
    fig, axes = plt.subplots(1, len(layouts), figsize=(5.5 * len(layouts), 4),
                             layout="constrained", squeeze=False)
    styles = {"unbalanced": ("o", "-"), "paper": ("s", "--"), "tour": ("^", ":")}
    for ax, layout in zip(axes[0], layouts, strict=True):
        for variant, (marker, ls) in styles.items():
            pts = sorted({r["sensors"] for r in rows})
            means, halves = [], []
            for n in pts:
                lat = np.array([r["latency_s"] for r in rows if r["variant"] == variant
                                and r["layout"] == layout and r["sensors"] == n])
                m, h = _ci(lat)
                means.append(m)
                halves.append(h)
            x = np.array(pts) / 1e4
            label = {"unbalanced": "ssedmag-reduced", "paper": "balanced (paper predictor)",
                     "tour": "balanced (tour predictor)"}[variant]
            ax.errorbar(x, means, yerr=halves, marker=marker, ls=ls, capsize=3, label=label)
        ax.set_xlabel("density (sensors / m$^2$)")
        ax.set_ylabel("localization latency (s)")
        ax.set_title(f"{layout} fields, 6 drones", fontsize=10)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    n = len({r["seed"] for r in rows})
    fig.suptitle(f"Fig. 12: mean latency, n = {n} paired fields per point, "
                 f"Student-t 95 % intervals", fontsize=10)
    save_figure(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1000-1009")
    parser.add_argument("--sensors", default="80,160,240,320,400,480")
    parser.add_argument("--layouts", default="grown,clustered,hotspot")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--figure", default=None)
    parser.add_argument("--rows", default=None, help="write the rows (JSON) here")
    args = parser.parse_args()
    lo, hi = (int(x) for x in args.seeds.split("-"))
    tasks = [(v, lay, n, s) for lay in args.layouts.split(",")
             for n in map(int, args.sensors.split(",")) for s in range(lo, hi + 1)
             for v in VARIANTS]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(_one, tasks, chunksize=2))
    if args.rows:
        with open(args.rows, "w") as f:
            json.dump(rows, f)
    report(rows, sys.stdout)
    if args.figure:
        figure(rows, args.figure)


if __name__ == "__main__":
    main()
