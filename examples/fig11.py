"""Paper Fig. 11: the split of a 6-drone field among drones before and after
localization-time balancing (``ssedmag-reduced-balanced``), with each sector's predicted
time and, after balancing, its simulated one.

Run: ``.venv/bin/python examples/fig11.py [OUT.png] [--seed S] [--sensors N]
[--layout L] [--predictor paper|tour]`` (default ``fig11.png``, a clustered field).
"""

from __future__ import annotations

import argparse

from sedmag import Scenario, get_planner, run_mission
from sedmag.io.plots import plot_split, save_figure


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="fig11.png")
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--sensors", type=int, default=240)
    parser.add_argument("--layout", default="clustered")
    parser.add_argument("--predictor", default="paper")
    args = parser.parse_args()
    scenario = Scenario(sensors=args.sensors, drones=6, layout=args.layout)
    balanced = run_mission(scenario, get_planner("ssedmag-reduced-balanced",
                                                 balance=args.predictor), seed=args.seed)
    plain = run_mission(scenario, get_planner("ssedmag-reduced"), seed=args.seed)
    fig, (left, right) = plt.subplots(1, 2, figsize=(15, 6.5), layout="constrained")
    plot_split(balanced, left, stage="initial",
               title=f"before balancing (ssedmag-reduced latency {plain.latency_s:.0f} s)")
    plot_split(balanced, right, stage="final",
               title=f"after balancing (latency {balanced.latency_s:.0f} s)")
    save_figure(fig, args.out)
    split = balanced.planner_info["drones"][0]["split"]
    print(f"moves {len(split['moves'])}, helpless {split['helpless']}, latency "
          f"{plain.latency_s:.1f} s -> {balanced.latency_s:.1f} s")


if __name__ == "__main__":
    main()
