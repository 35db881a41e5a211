"""The path lower bounds of :mod:`sedmag.world.yardstick` on fields with known answers,
and the property that no explicit feasible path is shorter than the bound."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial import cKDTree, distance_matrix

from sedmag.world.yardstick import (
    covering_bound,
    covering_radius,
    emst_lengths,
    hole_covering_bound,
    path_lower_bound,
    spanning_tree_bound,
    union_area_lower,
)

SQUARE = shapely.box(0.0, 0.0, 100.0, 100.0)
L_SHAPE = shapely.Polygon([(0, 0), (20, 0), (20, 10), (10, 10), (10, 20), (0, 20)])


def _grid(n: int, side: float = 100.0) -> np.ndarray:
    s = side / n
    return np.array([(s / 2 + s * i, s / 2 + s * j) for i in range(n) for j in range(n)])


def test_covering_radius_of_a_square_grid_is_half_its_cell_diagonal():
    # cells of 10 m, a sensor at each centre: the farthest points are the cell corners
    assert covering_radius(_grid(10), SQUARE) == pytest.approx(5 * math.sqrt(2), rel=1e-7)
    assert covering_radius(_grid(10), SQUARE) >= 5 * math.sqrt(2)


def test_covering_radius_of_one_and_two_sensors_is_the_farthest_corner():
    assert covering_radius(np.array([[50.0, 50.0]]), SQUARE) == pytest.approx(50 * math.sqrt(2))
    # two sensors on the bottom edge: the top corners, and the bisector's top crossing
    two = np.array([[0.0, 0.0], [100.0, 0.0]])
    assert covering_radius(two, SQUARE) == pytest.approx(math.hypot(50, 100))
    # the same with a third sensor on the line (collinear: no Voronoi vertex)
    three = np.array([[0.0, 0.0], [50.0, 0.0], [100.0, 0.0]])
    assert covering_radius(three, SQUARE) == pytest.approx(math.hypot(25, 100))


def test_covering_radius_over_a_concave_region_peaks_at_an_edge_crossing():
    # two sensors in the arms of an L; their bisector y = x meets the boundary at (0, 0)
    # (and at the notch (10, 10)); the farthest point of the L from both is (0, 0)
    pts = np.array([[5.0, 15.0], [15.0, 5.0]])
    assert covering_radius(pts, L_SHAPE) == pytest.approx(math.hypot(5, 15))
    # one sensor in the notch corner: the far ends of both arms
    assert covering_radius(np.array([[10.0, 10.0]]), L_SHAPE) == pytest.approx(
        math.hypot(10, 10))


def test_covering_radius_sees_a_crossing_that_is_no_vertex_of_either():
    # three sensors near the bottom; the top edge is crossed by two bisectors, and the
    # farthest point (x = 25 or 75 on the top edge) is neither a region nor a Voronoi vertex
    pts = np.array([[0.0, 0.0], [50.0, 0.0], [100.0, 1.0]])
    best = max(cKDTree(pts).query(np.column_stack(
        [np.linspace(0, 100, 100001), np.full(100001, 100.0)]))[0])
    assert covering_radius(pts, SQUARE) == pytest.approx(best, rel=1e-6)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 40), st.integers(0, 2**32 - 1), st.booleans())
def test_covering_radius_is_never_below_a_dense_search(n, seed, concave):
    rng = np.random.default_rng(seed)
    region = L_SHAPE if concave else shapely.box(0, 0, 20, 20)
    pts = rng.uniform(-2, 22, size=(n, 2))
    xs = np.linspace(0, 20, 201)
    grid = np.array([(x, y) for x in xs for y in xs])
    grid = grid[shapely.intersects_xy(region, grid[:, 0], grid[:, 1])]
    edge = shapely.get_coordinates(shapely.segmentize(region.exterior, 0.01))
    probe = cKDTree(pts).query(np.concatenate([grid, edge]))[0].max()
    delta = covering_radius(pts, region)
    assert delta >= probe  # never short: a larger delta only weakens the bound
    assert delta <= probe + 0.1 * math.sqrt(2) + 1e-6  # and tight within the grid step


def test_covering_bound_is_the_sweep_width_bound_with_no_gaps():
    r = 12.59
    assert covering_bound(10_000.0, r, 0.0) == pytest.approx((10_000 - math.pi * r * r) / (2 * r))
    assert covering_bound(10_000.0, r, 0.0) == pytest.approx(377.4, abs=0.1)
    assert covering_bound(10_000.0, r, 6.0) == pytest.approx(239.8, abs=0.1)
    # k paths: k end disks
    assert covering_bound(10_000.0, r, 0.0, drones=4) == pytest.approx(
        (10_000 - 4 * math.pi * r * r) / (2 * r))
    assert covering_bound(100.0, 50.0, 0.0) == 0.0


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 80), st.integers(0, 2**32 - 1), st.floats(0.5, 20.0))
def test_the_union_of_disks_area_is_a_lower_bound_and_close(n, seed, d):
    pts = np.random.default_rng(seed).uniform(0, 60, size=(n, 2))
    exact = shapely.union_all(shapely.buffer(shapely.points(pts), d, quad_segs=256)).area
    exact *= (256 * 4 / (2 * math.pi) * math.sin(2 * math.pi / (256 * 4))) ** -1  # disks
    got = union_area_lower(pts, np.array([d]), cell_m=0.2)[0]
    assert got <= exact
    assert got >= exact - shapely.union_all(shapely.buffer(
        shapely.points(pts), d)).length * 0.3  # lost: a rim of about a cell's diagonal


def test_the_hole_bound_beats_the_region_bound_on_a_field_with_a_hole():
    # sensors on the left half only: the region's covering radius is half the field,
    # but the sensors' own neighbourhood still needs a long sweep
    left = _grid(10)[_grid(10)[:, 0] < 50]
    b = path_lower_bound(left, SQUARE, [(25.0, 50.0)], 5.0)
    assert b.covering_m < b.hole_covering_m == b.lower_bound_m
    # half the area of the full grid's sweep bound, give or take the cells' rim
    assert b.hole_covering_m == pytest.approx(covering_bound(5000, 5.0, 5 * math.sqrt(2)),
                                              rel=0.25)
    # one sensor: a disk needs no path
    assert hole_covering_bound(np.array([[0.0, 0.0]]), 5.0)[0] == 0.0


def test_emst_equals_the_complete_graphs_mst():
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 100, size=(200, 2))
    dense = minimum_spanning_tree(distance_matrix(pts, pts)).sum()
    assert emst_lengths(pts).sum() == pytest.approx(dense)
    assert emst_lengths(_grid(10)).sum() == pytest.approx(990.0)  # 99 edges of 10 m
    assert emst_lengths(np.array([[0.0, 0.0], [3.0, 4.0], [6.0, 8.0]])).sum() == pytest.approx(10)


def test_two_far_sensors_give_their_gap_minus_two_ranges():
    two = np.array([[0.0, 0.0], [100.0, 0.0]])
    # from a start already in range of one: 100 - 2 r, and a path of that length exists
    # (start (10, 0), fly to (90, 0))
    assert spanning_tree_bound(two, [(10.0, 0.0)], 10.0) == pytest.approx(80.0)
    # from the middle: first reach one (50 - r), then the other (100 - 2 r)
    assert spanning_tree_bound(two, [(50.0, 0.0)], 10.0) == pytest.approx(120.0)
    # from far away: the approach counts
    assert spanning_tree_bound(two, [(0.0, -60.0)], 10.0) == pytest.approx(50.0 + 80.0)
    # two drones, one beside each sensor: nothing to fly
    assert spanning_tree_bound(two, [(0.0, 0.0), (100.0, 0.0)], 10.0) == 0.0
    # two drones from the middle: each must fly 50 - r
    assert spanning_tree_bound(two, [(50.0, 0.0), (50.0, 0.0)], 10.0) == pytest.approx(80.0)
    # dense sensors (links shorter than 2 r): only the approach
    assert spanning_tree_bound(_grid(10), [(-20.0, 5.0)], 12.59) == pytest.approx(25 - 12.59)


def test_the_bound_is_the_larger_of_the_two():
    dense = path_lower_bound(_grid(10), SQUARE, [(50.0, 50.0)], 12.59)
    assert dense.lower_bound_m == max(dense.covering_m, dense.hole_covering_m)
    assert dense.covering_m > dense.spanning_tree_m
    assert dense.covering_m == pytest.approx(covering_bound(1e4, 12.59, 5 * math.sqrt(2)))
    sparse = path_lower_bound(_grid(3), SQUARE, [(50.0, 50.0)], 5.0)
    assert sparse.lower_bound_m == sparse.spanning_tree_m > sparse.covering_m
    assert sparse.spanning_tree_m > sparse.hole_covering_m


def _feasible_path(pts: np.ndarray, start: np.ndarray, r: float) -> float:
    """An explicit path from ``start`` that comes within ``r`` of every sensor: nearest
    sensor next, stopping as soon as it is in range (a point on the way to it)."""
    here, left, total = start.astype(float), list(range(len(pts))), 0.0
    while left:
        d = np.linalg.norm(pts[left] - here, axis=1)
        k = int(np.argmin(d))
        target = pts[left.pop(k)]
        if d[k] > r:
            step = d[k] - r
            here = here + (target - here) * step / d[k]
            total += step
        # every other sensor already within r of this point is served too
        left = [i for i in left if np.linalg.norm(pts[i] - here) > r]
    return total


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 60), st.integers(0, 2**32 - 1), st.floats(1.0, 30.0),
       st.integers(1, 3), st.booleans())
def test_no_feasible_path_is_shorter_than_the_bound(n, seed, r, drones, concave):
    rng = np.random.default_rng(seed)
    region = shapely.affinity.scale(L_SHAPE, 5, 5, origin=(0, 0)) if concave else SQUARE
    pts = rng.uniform(0, 100, size=(4 * n, 2))
    pts = pts[shapely.intersects_xy(region, pts[:, 0], pts[:, 1])][:n]
    if len(pts) == 0:
        pts = np.array([[5.0, 5.0]])
    starts = rng.uniform(0, 100, size=(drones, 2))
    owner = cKDTree(starts).query(pts)[1]
    total = sum(_feasible_path(pts[owner == j], starts[j], r) for j in range(drones))
    bound = path_lower_bound(pts, region, [tuple(s) for s in starts], r)
    assert bound.lower_bound_m <= total + 1e-6, bound
    # and one drone visiting every sensor itself (a path through the points) too
    tour = _feasible_path(pts, starts[0], 0.0)
    assert path_lower_bound(pts, region, [tuple(starts[0])], r).lower_bound_m <= tour + 1e-6
