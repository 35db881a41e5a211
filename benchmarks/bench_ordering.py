"""Benchmark of sedmag.planning.ordering: the exact DFT search (paper Sec. III-A-1) against
the scalable solver.

Run as ``python benchmarks/bench_ordering.py`` (about a minute). Graphs are random geometric:
uniform sensors, links up to the range, weights = true distance x lognormal(0, 0.1) (RSS
estimation noise), kept only when connected.

Prints
1. small graphs: mean planned-length ratio scalable / exact, split by whether the exact
   search proved optimality or ran out of budget, with mean run times;
2. the paper's field, 480 sensors in 100 m x 100 m (density 0.048 / m^2, range 12.59 m):
   scalable time and length, and the exact search with its default 10 s budget;
3. 10,000 sensors at the same density (a ~456 m square): scalable time and length;
4. against LKH-3 on the same problem (``--lkh``; about 4 minutes): the graph's shortest-path
   metric in integer millimetres, the same root, a free end (the dummy-node reduction of
   :func:`sedmag.planning.ordering.lkh_open_path`), LKH-3 at its defaults (one run of N trials, with
   its subgradient ascent) as the reference; the default solver (LKH-3, 50 trials, no
   ascent, up to 2,000 sensors) and the sparse solver (``dense_max_n=0``) beside it, at 480
   and 2,000 sensors.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree

from sedmag.planning.ordering import exact_dft_order, is_feasible, lkh_open_path, scalable_order

RANGE_M = 12.59
DENSITY_PER_M2 = 0.048


def geometric_graph(n: int, side_m: float, rng: np.random.Generator) -> csr_matrix:
    """A connected random geometric graph of ``n`` sensors in a square (weights in m)."""
    while True:
        pts = rng.uniform(0.0, side_m, size=(n, 2))
        pairs = cKDTree(pts).query_pairs(RANGE_M, output_type="ndarray")
        w = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1)
        w *= rng.lognormal(0.0, 0.1, size=w.size)
        rows = np.concatenate([pairs[:, 0], pairs[:, 1]])
        cols = np.concatenate([pairs[:, 1], pairs[:, 0]])
        g = csr_matrix((np.concatenate([w, w]), (rows, cols)), shape=(n, n))
        if connected_components(g, directed=False)[0] == 1:
            return g


def small_graph(n: int, mean_degree: float, rng: np.random.Generator) -> csr_matrix:
    """A connected geometric graph of ``n`` sensors with about ``mean_degree`` links each."""
    return geometric_graph(n, RANGE_M * math.sqrt(math.pi * n / mean_degree), rng)


def timed(fn, *args, **kwargs):
    """``(result, seconds)``."""
    start = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - start


def compare_small(rng: np.random.Generator) -> None:
    """Exact vs scalable on small graphs."""
    print("1. small graphs: exact DFT search vs scalable (ratio = scalable / exact length)")
    cases = [(n, 12, 10.0) for n in (8, 12, 16)] + [(n, 4, 2.0) for n in (30, 45, 60)]
    rows: dict[bool, list[tuple[int, float, float, float]]] = {True: [], False: []}
    print(f"{'N':>4} {'graphs':>6} {'proved':>6} {'mean ratio':>10} {'min':>6} {'max':>6} "
          f"{'t_exact s':>9} {'t_scal s':>8}")
    for n, count, limit in cases:
        ratios, te, ts, proved = [], [], [], 0
        for k in range(count):
            g = small_graph(n, 5.0, rng)
            root = int(rng.integers(0, n))
            ex, t_ex = timed(exact_dft_order, g, root, time_limit_s=limit)
            sc, t_sc = timed(scalable_order, g, root, rng=np.random.default_rng(k))
            assert is_feasible(g, sc.order) and is_feasible(g, ex.order)
            ratio = sc.planned_length_m / ex.planned_length_m
            ratios.append(ratio)
            te.append(t_ex)
            ts.append(t_sc)
            proved += ex.proved_optimal
            rows[ex.proved_optimal].append((n, ratio, t_ex, t_sc))
        print(f"{n:>4} {count:>6} {proved:>6} {np.mean(ratios):>10.4f} {min(ratios):>6.3f} "
              f"{max(ratios):>6.3f} {np.mean(te):>9.3f} {np.mean(ts):>8.3f}")
    for proved, label in ((True, "exact proved optimal"), (False, "exact budget exhausted")):
        data = rows[proved]
        if data:
            r = np.array([d[1] for d in data])
            print(f"   {label:<23}: {len(data):>3} graphs, mean ratio {r.mean():.4f}, "
                  f"scalable worse on {int(np.sum(r > 1 + 1e-9))}, "
                  f"mean t_exact {np.mean([d[2] for d in data]):.3f} s, "
                  f"mean t_scalable {np.mean([d[3] for d in data]):.3f} s")


def field(n: int, rng: np.random.Generator, repeats: int, with_exact: bool) -> None:
    """Scalable solver (and optionally the exact search) on the paper's sensor density."""
    side = math.sqrt(n / DENSITY_PER_M2)
    for k in range(repeats):
        (g, t_gen) = timed(geometric_graph, n, side, rng)
        degree = g.nnz / n
        sc, t_sc = timed(scalable_order, g, 0, rng=np.random.default_rng(k))
        assert is_feasible(g, sc.order)
        line = (f"   N={n:>5} ({side:.0f} m square, mean degree {degree:.1f}): scalable "
                f"{t_sc:.3f} s, L={sc.planned_length_m:.1f} m, {sc.expanded} moves")
        if with_exact:
            ex, t_ex = timed(exact_dft_order, g, 0)
            line += (f" | exact {t_ex:.1f} s (proved={ex.proved_optimal}, {ex.expanded} "
                     f"expanded), L={ex.planned_length_m:.1f} m, "
                     f"ratio {sc.planned_length_m / ex.planned_length_m:.3f}")
        print(line, flush=True)


def lkh_reference_m(g: csr_matrix, root: int) -> float:
    """LKH-3's open path (m) from ``root`` over ``g``'s shortest-path metric, in integer
    millimetres, free end; LKH at its defaults (one run, N trials, subgradient ascent)."""
    dist = dijkstra(g, directed=False)
    path = lkh_open_path(np.rint(dist * 1000.0).astype(np.int64), root, seed=1)
    return math.fsum(float(dist[a, b]) for a, b in zip(path, path[1:], strict=False))


def against_lkh(seeds_by_n: dict[int, int]) -> None:
    """Planned length of the two solvers / LKH-3's on the same problem, and their times."""
    print("4. against LKH-3 on the same problem (graph metric, mm, same root, free end)")
    print(f"{'N':>5} {'seed':>4} {'LKH-3 m':>9} {'t_LKH s':>7} {'default/LKH':>11} "
          f"{'t s':>6} {'sparse/LKH':>10} {'t s':>6}")
    for n, seeds in seeds_by_n.items():
        side = math.sqrt(n / DENSITY_PER_M2)
        ratios: tuple[list[float], list[float]] = ([], [])
        for seed in range(seeds):
            g = geometric_graph(n, side, np.random.default_rng(1000 + seed))
            ref, t_ref = timed(lkh_reference_m, g, 0)
            a, t_a = timed(scalable_order, g, 0, rng=np.random.default_rng(seed))
            b, t_b = timed(scalable_order, g, 0, rng=np.random.default_rng(seed), dense_max_n=0)
            assert is_feasible(g, a.order) and is_feasible(g, b.order)
            ratios[0].append(a.planned_length_m / ref)
            ratios[1].append(b.planned_length_m / ref)
            print(f"{n:>5} {seed:>4} {ref:>9.1f} {t_ref:>7.1f} {ratios[0][-1]:>11.4f} "
                  f"{t_a:>6.2f} {ratios[1][-1]:>10.4f} {t_b:>6.2f}", flush=True)
        print(f"{n:>5} mean {'':>17} {np.mean(ratios[0]):>11.4f} {'':>6} "
              f"{np.mean(ratios[1]):>10.4f}")


def main() -> None:
    if "--lkh" in sys.argv[1:]:
        against_lkh({480: 5, 2000: 2})
        return
    rng = np.random.default_rng(2020)
    start = time.perf_counter()
    compare_small(rng)
    print("2. 480 sensors, 100 m x 100 m, range 12.59 m (paper: 77.8 s for the exact search)")
    field(480, rng, repeats=1, with_exact=True)
    field(480, rng, repeats=4, with_exact=False)
    print("3. 10,000 sensors at the same density")
    field(10_000, rng, repeats=2, with_exact=False)
    print(f"total {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
