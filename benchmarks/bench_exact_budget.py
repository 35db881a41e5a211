"""How long the exact visiting-order search's default budget takes (CPU seconds).

The search stops after ``SedmagPlanner.exact_max_expansions`` expanded states (500,000),
not after a wall-clock deadline, so its result does not depend on the machine's load;
this prints what that budget costs here, in CPU time (load-independent too).

    python benchmarks/bench_exact_budget.py
"""

from __future__ import annotations

import time

import numpy as np

from sedmag import Scenario, build_deployment
from sedmag.planners.sedmag import SedmagPlanner
from sedmag.planning.ordering import exact_dft_order
from sedmag.world.truth import World


def main() -> None:
    budget = SedmagPlanner().exact_max_expansions
    print(f"budget: {budget} expansions")
    print("sensors  region(m)  expanded  proved  cpu(s)  expansions/cpu-s")
    for n, side in ((20, 30), (40, 40), (80, 60), (240, 100)):
        sc = Scenario(sensors=n, region=((0, 0), (side, 0), (side, side), (0, side)))
        seqs = np.random.SeedSequence(0).spawn(3)
        world = World(build_deployment(sc, np.random.default_rng(seqs[0])), sc,
                      np.random.default_rng(seqs[1]))
        t0 = time.process_time()
        order = exact_dft_order(world.hello().links, 0, max_expansions=budget)
        cpu = time.process_time() - t0
        print(f"{n:7d}  {side:9d}  {order.expanded:8d}  {order.proved_optimal!s:6}  "
              f"{cpu:6.1f}  {order.expanded / max(cpu, 1e-9):16.0f}")


if __name__ == "__main__":
    main()
