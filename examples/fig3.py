"""Paper Fig. 3: one 15-sensor deployment, the drone's path on the original graph
(``ssedmag``) and on the reduced graph (``ssedmag-reduced``), waypoints numbered.

Run: ``.venv/bin/python examples/fig3.py [OUT.png] [--seed S]`` (default ``fig3.png``).
"""

from __future__ import annotations

import argparse

import numpy as np

from sedmag import Scenario, build_deployment, get_planner, run_mission
from sedmag.io.plots import plot_mission, save_figure
from sedmag.planning.graph import graph_reduction

REGION = ((0.0, 0.0), (30.0, 0.0), (30.0, 30.0), (0.0, 30.0))


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="fig3.png")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    scenario = Scenario(sensors=15, region=REGION)
    deployment = build_deployment(scenario, np.random.default_rng(args.seed))
    fig, axes = plt.subplots(1, 2, figsize=(16, 7), layout="constrained")
    for ax, name, label in zip(axes, ("ssedmag", "ssedmag-reduced"),
                               ("(a) original graph", "(b) reduced graph"), strict=True):
        result = run_mission(scenario, get_planner(name), seed=args.seed,
                             deployment=deployment)
        plot_mission(result, ax, number_waypoints=True,
                     title=f"{label}: {name}, {result.beacon_points} waypoints, path "
                           f"{result.path_length_m:.0f} m, RMSE {result.rmse_m:.2f} m")
        truth = result.true_positions
        for i, (x, y) in enumerate(truth):
            ax.annotate(f"s{i}", (x, y), textcoords="offset points", xytext=(-12, -10),
                        fontsize=7, color="darkgreen")
        if name == "ssedmag-reduced":
            fixed = graph_reduction(result.links).fixed
            ax.scatter(truth[fixed, 0], truth[fixed, 1], s=90, facecolors="none",
                       edgecolors="tab:olive", linewidths=1.5, label="fixed sensor", zorder=4)
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7,
                      framealpha=0.9, borderaxespad=0.0)  # off the data, as plot_mission
    save_figure(fig, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
