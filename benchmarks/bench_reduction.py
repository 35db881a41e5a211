"""Hinge detection plus graph reduction on large unit-disk graphs (paper Sec. III-B-2).

Run: ``.venv/bin/python benchmarks/bench_reduction.py``

Graphs: uniform sensors at the paper's top density 0.048 /m^2, range 12.59 m, built with
``scipy.spatial.cKDTree.query_pairs``. Prints the time of each step (best of 3), the share
of sensors judged hinge, the share of global non-cut vertices the local rule calls hinge
(misses), the kept share, and how many components the paper's rule alone left.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.spatial import cKDTree

from sedmag.planning.graph import articulation_points, graph_reduction, hinge_sensors

DENSITY = 0.048
RANGE_M = 8 * 10 ** (6.5 / 33)


def unit_disk(n: int, seed: int) -> csr_matrix:
    side = np.sqrt(n / DENSITY)
    pts = np.random.default_rng(seed).uniform(0.0, side, (n, 2))
    pairs = cKDTree(pts).query_pairs(RANGE_M, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    return coo_matrix((np.ones(2 * i.size), (np.r_[i, j], np.r_[j, i])), shape=(n, n)).tocsr()


def main() -> None:
    print(f"{'N':>7} {'deg':>5} {'hinge_s':>8} {'reduce_s':>8} {'total_s':>8} {'hinge%':>7} "
          f"{'missed%':>8} {'kept%':>6} {'paper comps':>11} {'restored':>8}")
    for n in (10_000, 100_000):
        g = unit_disk(n, seed=n)
        best_h = best_r = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            hinge = hinge_sensors(g)
            t1 = time.perf_counter()
            red = graph_reduction(g, hinge=hinge)
            t2 = time.perf_counter()
            best_h, best_r = min(best_h, t1 - t0), min(best_r, t2 - t1)
        cut = articulation_points(g)
        missed = (hinge & ~cut).sum() / max((~cut).sum(), 1)
        print(f"{n:>7} {g.nnz / n:>5.1f} {best_h:>8.2f} {best_r:>8.2f} {best_h + best_r:>8.2f} "
              f"{100 * hinge.mean():>7.3f} {100 * missed:>8.3f} {100 * red.fixed.mean():>6.1f} "
              f"{red.paper_components:>11} {red.restored.size:>8}")


if __name__ == "__main__":
    main()
