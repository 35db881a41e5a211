"""Predicted vs simulated mean drone path per target (paper eqs. 4-11, Fig. 4).

Run: ``.venv/bin/python benchmarks/path_model.py [--seeds 5]``

For each density 0.008 ... 0.048 /m^2 (80 ... 480 sensors in 100 m x 100 m): the paper's
model as written (averaged over k = 0 .. N-1), our corrected estimator
(:func:`sedmag.planning.analysis.expected_path_per_target`), and the simulated path / N of
``ssedmag`` (mean over seeds).
"""

from __future__ import annotations

import argparse

import numpy as np

from sedmag import Scenario, get_planner, run_mission
from sedmag.core.config import RadioConfig
from sedmag.planning.analysis import expected_path_per_target, paper_expected_path

AREA_M2 = 1e4


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    args = parser.parse_args()
    r = RadioConfig().sensor_range_m
    print(f"{'N':>4} {'density':>7} {'paper_m':>8} {'paper Y':>7} {'corrected_m':>11} "
          f"{'simulated_m':>11} {'sim sd':>6}")
    for n in (80, 160, 240, 320, 400, 480):
        delta = n / AREA_M2
        paper = [paper_expected_path(delta, r, n, k) for k in range(n)]
        paper_m = float(np.mean([p.expected_m for p in paper]))
        corrected = expected_path_per_target(delta, r, n, area_m2=AREA_M2)
        sim = [run_mission(Scenario(sensors=n), get_planner("ssedmag"), seed=s).path_length_m / n
               for s in range(args.seeds)]
        print(f"{n:>4} {delta:>7.3f} {paper_m:>8.2f} {paper[n // 2].y:>7.2f} {corrected:>11.2f} "
              f"{np.mean(sim):>11.2f} {np.std(sim):>6.2f}")


if __name__ == "__main__":
    main()
