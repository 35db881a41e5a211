"""The simulator's ball-query grid against scipy's KD-tree."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from sedmag.physics.grid import BallGrid


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 400), st.floats(0.5, 40.0),
       st.floats(0.0, 300.0))
def test_ball_grid_returns_the_kd_trees_points_in_its_order(seed, n, cell, r):
    """Same indices, same order as cKDTree.query_ball_point(return_sorted=True), for
    query points inside and outside the field, radii from 0 to the whole field, and
    radii equal to the exact distance of a point (the boundary is included)."""
    rng = np.random.default_rng(seed)
    side = rng.uniform(1.0, 200.0)
    pts = rng.uniform(0, side, (n, 2))
    if seed % 4 == 0:
        pts[: n // 2] = pts[0]  # duplicates
    tree, grid = cKDTree(pts), BallGrid(pts, cell)
    for _ in range(10):
        q = tuple(rng.uniform(-0.3 * side, 1.3 * side, 2))
        radii = [r, float(np.hypot(*(pts[rng.integers(n)] - q)))]
        for rad in radii:
            want = np.asarray(tree.query_ball_point(q, rad, return_sorted=True), dtype=np.int64)
            got = grid.query(q, rad)
            assert got.dtype == np.int64
            assert np.array_equal(got, want), (q, rad)


def test_ball_grid_handles_an_infinite_radius_and_a_single_point():
    grid = BallGrid(np.array([[3.0, 4.0]]), 10.0)
    assert grid.query((0.0, 0.0), float("inf")).tolist() == [0]
    assert grid.query((0.0, 0.0), 4.99).tolist() == []
    assert grid.query((0.0, 0.0), 5.0).tolist() == [0]
