"""What the sensors' consistency test costs (issue 25 item 5): CPU seconds and path of
three 480-sensor one-drone missions (seeds 1000-1002) per planner, with the paper's rule
(``fix_test="none"``) and with the test (the default), in the same process and run.

    .venv/bin/python benchmarks/fix_test_cost.py
"""

import time
from dataclasses import replace

from sedmag import Scenario, get_planner, run_mission
from sedmag.core.config import LocalizationConfig


def main() -> None:
    base = Scenario(sensors=480)
    for p in ["sedmag", "ssedmag", "ssedmag-reduced", "zcurve"]:
        run_mission(Scenario(sensors=60), get_planner(p), seed=1)  # compile and warm
        out = []
        for ft in ["none", "consistency"]:
            sc = replace(base, localization=LocalizationConfig(fix_test=ft))
            t = time.process_time()
            path = 0.0
            for seed in (1000, 1001, 1002):
                path += run_mission(sc, get_planner(p), seed=seed).metrics()["path_length_m"]
            out.append((ft, time.process_time() - t, path / 3))
        print(p, " | ".join(f"{ft}: {c:.2f} CPU s, path {pa:.0f} m" for ft, c, pa in out),
              f"| CPU ratio {out[1][1] / out[0][1]:.2f}")


if __name__ == "__main__":
    main()
