"""Measure the spread behind the behavioural tests' tolerances (docs/testing.md).

Runs each dynamic planner on the *tuning* seeds (100-119, never used by a test's
assertions or by docs/results.md) and prints, per planner and metric, the mean and
sample sd of the per-mission value, and the band that tests apply to their own ``k``
missions: for spend metrics, to the mean of the k, mean +- 4 sd / sqrt(k); for the
accuracy ratio RMSE / CRLB, which has a heavy right tail (a mission in twenty or so has
one sensor metres off), to the median of the k, the range of the tuning missions widened
by one sd **on the log scale**, ``[min / e^s, max * e^s]`` with ``s`` the sd of
``log(ratio)``. A positive ratio's band on the linear scale, ``[min - sd, max + sd]``, had
a lower end below zero for SSEDMAG (-0.044), which no mission can cross; on the log scale
the lower end stays positive and near the smallest tuning ratio (about 0.83-0.90), so a
bound computed too large fails. Run:

    .venv/bin/python tests/calibration/calibrate.py > tests/calibration/bands.json
"""

from __future__ import annotations

import json
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from sedmag import Scenario, get_planner, run_mission

PLANNERS = ("sedmag", "ssedmag", "ssedmag-reduced", "dreams")
SENSORS = 240
TUNING_SEEDS = range(100, 120)
TEST_MISSIONS = 3  # the k of the tests that use the bands
ROBUST = {"rmse_over_crlb"}  # heavy-tailed: tests take the median of their k missions


def _metrics(task: tuple[str, int]) -> dict[str, float]:
    name, seed = task
    r = run_mission(Scenario(sensors=SENSORS), get_planner(name), seed=seed)
    return {"path_per_sensor_m": r.path_length_m / r.sensors,
            "energy_per_sensor_j": r.energy_j / r.sensors,
            "beacons_per_sensor": r.beacons_per_sensor,
            "rmse_over_crlb": r.rmse_m / r.crlb_rmse_m}


def main() -> None:
    tasks = [(p, s) for p in PLANNERS for s in TUNING_SEEDS]
    with ProcessPoolExecutor(max_workers=2) as pool:
        rows = list(pool.map(_metrics, tasks))
    out: dict[str, dict[str, dict[str, float]]] = {}
    for (name, _), row in zip(tasks, rows, strict=True):
        for key, value in row.items():
            out.setdefault(name, {}).setdefault(key, {}).setdefault("values", []).append(value)
    for metrics in out.values():
        for key, stats in metrics.items():
            v = np.asarray(stats.pop("values"))
            mean, sd = float(v.mean()), float(v.std(ddof=1))
            if key in ROBUST:  # positive and heavy-tailed: widen on the log scale
                s = float(np.log(v).std(ddof=1))
                low, high, statistic = v.min() * np.exp(-s), v.max() * np.exp(s), "median"
            else:
                half = 4.0 * sd / np.sqrt(TEST_MISSIONS)
                low, high, statistic = mean - half, mean + half, "mean"
            stats.update(statistic=statistic, mean=round(mean, 6), sd=round(sd, 6),
                         low=round(float(low), 6), high=round(float(high), 6))
    json.dump({"sensors": SENSORS, "tuning_seeds": [TUNING_SEEDS.start, TUNING_SEEDS.stop - 1],
               "test_missions": TEST_MISSIONS, "bands": out}, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
