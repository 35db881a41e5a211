"""The cover planner against SEDMAG's variants (issue 24), on paired held-out fields.

For every sensor count and drone count, each planner flies the same fields (seeds
1000+, the paper's defaults: 100 m x 100 m, sigma sqrt(3) dB); the simulator also
computes the path bounds of :mod:`sedmag.world.yardstick` (``path_lower_bound_m``) and
:mod:`sedmag.world.oracle` (``path_oracle_m``, ``Scenario(oracle=True)``). The report
gives every target of the issue as met or missed with the measured number: localized
ratio (also under ``beacon_loss=0.3`` and ``dead_sensors=0.05``), the paired RMSE ratio
cover / SEDMAG (mean, Student-t 95 % interval), the energy ratio cover /
SSEDMAG-reduced (paper model) and cover against every SEDMAG variant under the
rotary-wing model, path over the oracle and over the bound, latency with 6 drones
against SSEDMAG-reduced-balanced, and planning time (the map and the placement, without
the flight) at 480 and up to 10,000 sensors. Run::

    .venv/bin/python benchmarks/cover.py --out benchmarks/results/cover.json > report.md
    .venv/bin/python benchmarks/cover.py --seeds 1000-1009 --sensors 160,480   # smaller
    .venv/bin/python benchmarks/cover.py --report benchmarks/results/cover.json \
        --figure docs/figures/cover_pareto.png                   # no missions
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
from scipy import stats

from sedmag import Scenario, get_planner, run_mission

SINGLE = ("cover", "sedmag", "ssedmag", "ssedmag-reduced")
MULTI = (*SINGLE, "ssedmag-reduced-balanced")
FAULTS = {"beacon-loss-0.3": {"beacon_loss": 0.3}, "dead-0.05": {"dead_sensors": 0.05}}
DENSITY = 0.048  # sensors per m^2 at 480 in 100 m x 100 m


def _one(task: tuple[str, int, int, int, str]) -> dict[str, Any]:
    name, sensors, drones, seed, fault = task
    scenario = Scenario(sensors=sensors, drones=drones, oracle=not fault,
                        **FAULTS.get(fault, {}))
    r = run_mission(scenario, get_planner(name), seed=seed)
    m = r.metrics()
    return {"planner": name, "sensors": sensors, "drones": drones, "seed": seed,
            "fault": fault, **{k: m[k] for k in (
                "localized_ratio", "rmse_m", "energy_paper_j", "energy_rotary_wing_j",
                "path_length_m", "path_lower_bound_m", "path_oracle_m", "latency_s")},
            "planning_time_s": r.planning_time_s}


def _plan_time(sensors: int) -> dict[str, Any]:
    """Wall time of the cover planner's map and placement on a field of ``sensors`` at
    the paper's density (one drone, seed 1000): a planner that stops after planning."""
    from sedmag.planners.base import first_contact
    from sedmag.planners.cover import CoverPlanner
    from sedmag.planners.cover.mapping import relative_map
    from sedmag.planners.cover.run import CoverDrone

    class _PlanOnly(CoverDrone):
        def run(self):  # type: ignore[override]
            yield from self.hello()
            n = self.tables.size
            self.est = np.full((n, 2), np.nan)
            self.localized = np.zeros(n, dtype=bool)
            self.flown, self.sent, self.counts = {}, [], {"cover_points": 0, "crlb_points": 0,
                                           "opening_beacons": 0}
            heard = yield from first_contact(self.drone)
            yield from self.claim(heard, np.ones(n, dtype=bool))
            t0 = time.perf_counter()
            sub = self.tables.links[self.mine][:, self.mine]
            rel = relative_map(sub)
            t_map = time.perf_counter() - t0
            yield from self._opening()
            anchored = self._anchor(sub, rel)
            t1 = time.perf_counter()
            route = self._plan(*anchored) if anchored is not None else np.zeros((0, 2))
            return {"map_s": t_map, "place_s": time.perf_counter() - t1,
                    "points": int(route.shape[0]), "anchored": anchored is not None}

    class _Planner(CoverPlanner):
        def plan(self, brief, rng):  # type: ignore[no-untyped-def]
            return _PlanOnly(self, brief, rng).run()

    side = math.sqrt(sensors / DENSITY)
    square = ((0.0, 0.0), (side, 0.0), (side, side), (0.0, side))
    r = run_mission(Scenario(sensors=sensors, region=square), _Planner(), seed=1000)
    info = r.planner_info
    return {"sensors": sensors, "map_s": info["map_s"], "place_s": info["place_s"],
            "total_s": info["map_s"] + info["place_s"], "points": info["points"],
            "anchored": info["anchored"]}


def _ci(x: np.ndarray) -> tuple[float, float, float]:
    mean = float(np.mean(x))
    if x.size < 2:
        return mean, float("nan"), float("nan")
    half = float(stats.t.ppf(0.975, x.size - 1) * np.std(x, ddof=1) / math.sqrt(x.size))
    return mean, mean - half, mean + half


def _verdict(ok: bool) -> str:
    return "met" if ok else "MISSED"


def report(data: dict[str, Any], out: Any) -> None:
    rows, scale = data["rows"], data.get("scale", [])
    by = {(r["planner"], r["sensors"], r["drones"], r["seed"], r["fault"]): r for r in rows}
    counts = sorted({r["sensors"] for r in rows})
    drones = sorted({r["drones"] for r in rows})
    seeds = sorted({r["seed"] for r in rows})
    out.write(f"Seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} fields per point, paired), "
              f"100 m x 100 m, sigma sqrt(3) dB. {data.get('machine', '')}\n\n")
    out.write("| drones | sensors | planner | localized (min) | RMSE m | energy J (paper) | "
              "energy kJ (rotary) | path m | path / oracle | path / bound | latency s |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|\n")
    for m in drones:
        for n in counts:
            for p in (SINGLE if m == 1 else MULTI):
                rs = [by.get((p, n, m, s, "")) for s in seeds]
                rs = [r for r in rs if r is not None]
                if not rs:
                    continue
                def f(k: str, rs: list[dict[str, Any]] = rs) -> np.ndarray:
                    return np.array([r[k] for r in rs], dtype=float)

                oracle = f("path_oracle_m")
                bound = f("path_lower_bound_m")
                over_bound = f("path_length_m")[bound > 0] / bound[bound > 0]
                out.write(f"| {m} | {n} | {p} | {f('localized_ratio').min():.3f} | "
                          f"{np.nanmean(f('rmse_m')):.3f} | {f('energy_paper_j').mean():.1f} | "
                          f"{f('energy_rotary_wing_j').mean() / 1000:.1f} | "
                          f"{f('path_length_m').mean():.0f} | "
                          f"{np.nanmean(f('path_length_m') / oracle):.2f} | "
                          f"{np.mean(over_bound) if over_bound.size else float('nan'):.2f} | "
                          f"{f('latency_s').mean():.0f} |\n")
    out.write("\n## Targets of issue 24\n\n")

    def paired(a: str, b: str, key: str, n: int, m: int) -> np.ndarray:
        pairs = [(by.get((a, n, m, s, "")), by.get((b, n, m, s, ""))) for s in seeds]
        return np.array([x[key] / y[key] for x, y in pairs if x and y], dtype=float)

    lines = []
    for fault in ("", *FAULTS):
        loc = [r["localized_ratio"] for r in rows if r["planner"] == "cover"
               and r["fault"] == fault]
        if loc:
            lines.append(f"- 100 % localized, {fault or 'fault-free'}: min {min(loc):.4f} "
                         f"over {len(loc)} missions: {_verdict(min(loc) == 1.0)}")
    for m in drones:
        for n in counts:
            mean, lo, hi = _ci(paired("cover", "sedmag", "rmse_m", n, m))
            tag = " (target at 320-480)" if n >= 320 else ""
            lines.append(f"- RMSE cover / SEDMAG, {m} drone(s), {n} sensors: {mean:.2f} "
                         f"[{lo:.2f}, {hi:.2f}]{tag}: {_verdict(mean <= 1.0)}")
    for m in drones:
        for n in counts:
            e = paired("cover", "ssedmag-reduced", "energy_paper_j", n, m)
            goal = 0.7 if n >= 320 else 1.0
            mean, lo, hi = _ci(e)
            lines.append(f"- energy (paper) cover / SSEDMAG-reduced, {m} drone(s), {n}: "
                         f"{mean:.2f} [{lo:.2f}, {hi:.2f}] (target <= {goal}): "
                         f"{_verdict(mean <= goal)}")
            worst = max(float(np.mean(paired("cover", p, "energy_rotary_wing_j", n, m)))
                        for p in SINGLE[1:])
            lines.append(f"- energy (rotary-wing) cover / each SEDMAG variant, worst "
                         f"ratio, {m} drone(s), {n}: {worst:.2f}: {_verdict(worst < 1.0)}")
    for n in counts:
        rs = [by.get(("cover", n, 1, s, "")) for s in seeds]
        rs = [r for r in rs if r]
        if rs and all(r["path_oracle_m"] for r in rs):
            ratio = float(np.mean([r["path_length_m"] / r["path_oracle_m"] for r in rs]))
            bound = float(np.mean([r["path_length_m"] / r["path_lower_bound_m"] for r in rs]))
            tag = f": {_verdict(ratio <= 1.3)}" if n == 480 else " (reported)"
            lines.append(f"- path / oracle, 1 drone, {n}: {ratio:.2f} (target <= 1.3 at "
                         f"480){tag}; path / lower bound {bound:.2f}")
    if 6 in drones:
        for n in counts:
            lat = paired("cover", "ssedmag-reduced-balanced", "latency_s", n, 6)
            if lat.size:
                mean, lo, hi = _ci(lat)
                lines.append(f"- latency 6 drones, cover / SSEDMAG-reduced-balanced, {n}: "
                             f"{mean:.2f} [{lo:.2f}, {hi:.2f}]: {_verdict(mean <= 1.0)}")
    for s in scale:
        tag = f": {_verdict(s['total_s'] < 1.0)}" if s["sensors"] == 480 else ""
        lines.append(f"- planning time (map + placement), {s['sensors']} sensors: "
                     f"{s['total_s']:.2f} s (map {s['map_s']:.2f} s, placement "
                     f"{s['place_s']:.2f} s, {s['points']} points){tag}")
    if len(scale) >= 2:
        x = np.log([s["sensors"] for s in scale])
        y = np.log([s["total_s"] for s in scale])
        lines.append(f"- planning time growth exponent (log-log slope): "
                     f"{float(np.polyfit(x, y, 1)[0]):.2f}")
    out.write("\n".join(lines) + "\n")


def figure(data: dict[str, Any], path: str) -> None:
    """The Pareto figure: mean energy (paper model) against mean RMSE per planner and
    sensor count, one drone, fault-free; the lower bound's and the oracle's paths, priced
    at the paper's 0.1 J/m, as dashed and dotted reference lines per sensor count."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in data["rows"] if r["drones"] == 1 and not r["fault"]]
    counts = sorted({r["sensors"] for r in rows})
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    markers = dict(zip(SINGLE, "o^sD", strict=True))
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, len(counts)))
    for colour, n in zip(colours, counts, strict=True):
        at = [r for r in rows if r["sensors"] == n]
        for p in SINGLE:
            rs = [r for r in at if r["planner"] == p]
            if rs:
                ax.scatter(np.nanmean([r["rmse_m"] for r in rs]),
                           np.mean([r["energy_paper_j"] for r in rs]), marker=markers[p],
                           color=colour, s=46, label=f"{p}, {n}")
        bound = 0.1 * np.mean([r["path_lower_bound_m"] for r in at])
        ax.axhline(bound, color=colour, ls="--", lw=0.8)
        oracle = [r["path_oracle_m"] for r in at if r["path_oracle_m"]]
        if oracle:
            ax.axhline(0.1 * np.mean(oracle), color=colour, ls=":", lw=0.8)
    ax.set_xlabel("RMSE (m)")
    ax.set_ylabel("energy, paper model (J)")
    ax.set_title("Energy against accuracy, 1 drone (dashed: path bound, dotted: oracle)",
                 fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=150)


def _seeds(text: str) -> list[int]:
    a, _, b = text.partition("-")
    return list(range(int(a), int(b or a) + 1))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1000-1029", help="held-out seeds, e.g. 1000-1029")
    ap.add_argument("--sensors", default="80,160,240,320,400,480")
    ap.add_argument("--drones", default="1,6")
    ap.add_argument("--scale", default="480,2000,5000,10000",
                    help="sensor counts of the planning-time rows ('' for none)")
    ap.add_argument("--no-faults", action="store_true", help="skip the fault missions")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", help="write the measured rows as JSON here")
    ap.add_argument("--report", help="only print the report of a JSON written by --out")
    ap.add_argument("--figure", help="with --report: also draw the Pareto figure here")
    args = ap.parse_args(argv)
    if args.report:
        with open(args.report) as fh:
            data = json.load(fh)
        report(data, sys.stdout)
        if args.figure:
            figure(data, args.figure)
        return 0
    seeds = _seeds(args.seeds)
    counts = [int(x) for x in args.sensors.split(",")]
    drone_counts = [int(x) for x in args.drones.split(",")]
    tasks = [(p, n, m, s, "") for m in drone_counts for n in counts
             for p in (SINGLE if m == 1 else MULTI) for s in seeds]
    if not args.no_faults:
        tasks += [("cover", n, m, s, f) for f in FAULTS for m in drone_counts
                  for n in counts for s in seeds]
    with ProcessPoolExecutor(args.jobs) as ex:
        rows = list(ex.map(_one, tasks, chunksize=1))
    scale = [_plan_time(int(n)) for n in args.scale.split(",") if n]
    import platform
    data = {"rows": rows, "scale": scale,
            "machine": f"{platform.machine()}, {platform.python_version()}, "
                       f"{time.strftime('%Y-%m-%d', time.gmtime())} UTC, jobs={args.jobs}"}
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as fh:
            json.dump(data, fh, indent=1)
        import os
        os.replace(tmp, args.out)
    report(data, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
