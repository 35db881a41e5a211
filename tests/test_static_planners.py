"""Static-path baselines: route geometry (inside the region, closed-form lengths, LMAT's
triangles), Z-power's power rule, beacon schedules, and full missions."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.conftest import ActionSpy

from sedmag import DroneConfig, Scenario, get_planner, run_mission
from sedmag.core.errors import SedmagError
from sedmag.physics.localization import line_spread
from sedmag.planners.static import (
    beacon_schedule,
    circles_route,
    double_scan_route,
    hilbert_order,
    hilbert_route,
    lmat_lattice,
    lmat_route,
    morton_order,
    route_length,
    scan_route,
    zcurve_route,
    zpower_ranges,
)

ROUTES = {
    "zcurve": zcurve_route,
    "scan": scan_route,
    "double-scan": double_scan_route,
    "hilbert": hilbert_route,
    "circles": circles_route,
    "lmat": lmat_route,
}
STATIC = tuple(ROUTES)

SQUARE = shapely.box(0.0, 0.0, 100.0, 100.0)
PENTAGON = shapely.Polygon([(0, 0), (70, -10), (90, 40), (40, 80), (-10, 50)])
L_SHAPE = shapely.Polygon([(0, 0), (60, 0), (60, 30), (30, 30), (30, 60), (0, 60)])
REGIONS = {"square": SQUARE, "pentagon": PENTAGON, "l-shape": L_SHAPE}

#: This module's hypothesis settings, applied per test so that no profile leaks into
#: other modules.
STATIC_SETTINGS = settings(max_examples=25, deadline=None)


def _inside(route: np.ndarray, polygon: shapely.Polygon) -> bool:
    grown = polygon.buffer(1e-6)
    if route.shape[0] == 1:
        return grown.covers(shapely.Point(route[0]))
    return grown.covers(shapely.LineString(route))


# --- inside the region ----------------------------------------------------------------


@pytest.mark.parametrize("region", REGIONS, ids=str)
@pytest.mark.parametrize("name", STATIC)
@STATIC_SETTINGS
@given(resolution=st.floats(4.0, 40.0))
def test_route_stays_inside_region(name: str, region: str, resolution: float) -> None:
    route = ROUTES[name](REGIONS[region], resolution)
    assert route.ndim == 2 and route.shape[1] == 2 and route.shape[0] >= 1
    assert np.isfinite(route).all()
    assert _inside(route, REGIONS[region])


@STATIC_SETTINGS
@given(angle=st.floats(0.0, math.pi), scale=st.floats(0.3, 2.0),
       resolution=st.floats(5.0, 25.0), name=st.sampled_from(STATIC))
def test_route_inside_rotated_scaled_l_shape(angle: float, scale: float, resolution: float,
                                             name: str) -> None:
    from shapely import affinity

    poly = affinity.rotate(affinity.scale(L_SHAPE, scale, scale), angle, use_radians=True)
    assert _inside(ROUTES[name](poly, resolution), poly)


# --- closed forms on a square ---------------------------------------------------------


@STATIC_SETTINGS
@given(side=st.floats(20.0, 200.0), lines=st.integers(1, 12))
def test_scan_length_closed_form(side: float, lines: int) -> None:
    # m lines of length L spanning the square, d = L / m apart, m - 1 joins of length d
    d = side / lines
    route = scan_route(shapely.box(0, 0, side, side), d)
    assert route_length(route) == pytest.approx(lines * side + (lines - 1) * d, rel=1e-9)
    assert route[0, 1] == pytest.approx(d / 2)  # outer lines d/2 from the border


def test_scan_length_at_paper_defaults() -> None:
    # 100 m square, resolution = sensor range 12.59 m: ceil(100/12.59) = 8 lines 12.5 m apart
    assert route_length(scan_route(SQUARE, 12.59)) == pytest.approx(8 * 100 + 7 * 12.5)


@STATIC_SETTINGS
@given(side=st.floats(20.0, 200.0), lines=st.integers(1, 12))
def test_double_scan_length_closed_form(side: float, lines: int) -> None:
    d = side / lines
    one = lines * side + (lines - 1) * d
    route = double_scan_route(shapely.box(0, 0, side, side), d)
    assert route_length(route) == pytest.approx(2 * one + d / math.sqrt(2), rel=1e-9)


@STATIC_SETTINGS
@given(side=st.floats(10.0, 200.0), order=st.integers(0, 5))
def test_hilbert_length_closed_form(side: float, order: int) -> None:
    cell = side / 2**order
    route = hilbert_route(shapely.box(0, 0, side, side), cell)
    assert route.shape[0] == 4**order
    assert route_length(route) == pytest.approx((4**order - 1) * cell, rel=1e-9)


def _z_steps(n: int) -> float:
    """Z(n) of zcurve_route's docstring, in cell sides."""
    if n == 0:
        return 0.0
    return (4 * _z_steps(n - 1) + 2 * math.sqrt(1 + (2 ** (n - 1) - 1) ** 2)
            + math.sqrt(1 + (2**n - 1) ** 2))


def test_z_steps_small_cases_by_hand() -> None:
    assert _z_steps(1) == pytest.approx(2 + math.sqrt(2))
    assert _z_steps(2) == pytest.approx(4 * (2 + math.sqrt(2)) + 2 * math.sqrt(2)
                                        + math.sqrt(10))


@STATIC_SETTINGS
@given(side=st.floats(10.0, 200.0), order=st.integers(0, 5))
def test_zcurve_length_closed_form(side: float, order: int) -> None:
    cell = side / 2**order
    route = zcurve_route(shapely.box(0, 0, side, side), cell)
    assert route.shape[0] == 4**order
    assert route_length(route) == pytest.approx(cell * _z_steps(order), rel=1e-9)


def test_zcurve_paper_default_grid() -> None:
    # resolution 12.59 m over 100 m: 100 -> 50 -> 25 -> 12.5, an 8 x 8 grid of centres
    route = zcurve_route(SQUARE, 12.59)
    assert route.shape == (64, 2)
    assert route_length(route) == pytest.approx(12.5 * _z_steps(3))
    np.testing.assert_allclose(route[:4], [[6.25, 6.25], [18.75, 6.25], [6.25, 18.75],
                                           [18.75, 18.75]])


def test_orders_visit_every_cell_once() -> None:
    for order in (morton_order, hilbert_order):
        cells = order(3)
        assert len({tuple(c) for c in cells.tolist()}) == 64
    steps = np.abs(np.diff(hilbert_order(3), axis=0)).sum(axis=1)
    assert (steps == 1).all()  # Hilbert: consecutive cells share a side


def test_morton_never_three_collinear_in_a_row() -> None:
    z = morton_order(4).astype(float)
    a, b, c = z[:-2], z[1:-1], z[2:]
    cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    assert (np.abs(cross) > 0).all()


@STATIC_SETTINGS
@given(k=st.integers(1, 6), resolution=st.floats(3.0, 20.0))
def test_circles_length_closed_form(k: int, resolution: float) -> None:
    # a 256-gon of circumradius k * resolution holds every circle: no clipping
    radius = k * resolution
    a = 2 * math.pi * np.arange(256) / 256
    poly = shapely.Polygon(np.column_stack([radius * np.cos(a), radius * np.sin(a)]))
    route = circles_route(poly, resolution)
    expected = (k - 1) * resolution
    for j in range(1, k + 1):
        r = (j - 0.5) * resolution
        n = max(3, math.ceil(2 * math.pi * r / resolution - 1e-12))
        expected += 2 * n * r * math.sin(math.pi / n)
    assert route_length(route) == pytest.approx(expected, rel=1e-6)
    # beacons every at most `resolution` of arc: consecutive vertices on a circle
    steps = np.linalg.norm(np.diff(route, axis=0), axis=1)
    assert steps.max() <= resolution * (1 + 1e-9)


@STATIC_SETTINGS
@given(side=st.floats(20.0, 150.0), resolution=st.floats(4.0, 20.0))
def test_lmat_length_closed_form(side: float, resolution: float) -> None:
    bounds = (0.0, 0.0, side, side)
    lattice = lmat_lattice(bounds, resolution)
    rows = max(2, math.ceil(side / (resolution * math.sqrt(3) / 2) - 1e-12) + 1)
    cols = math.ceil(side / resolution - 1e-12) + 2
    assert lattice.shape == (rows * cols, 2)
    expected = rows * (cols - 1) * resolution + (rows - 1) * resolution
    assert route_length(lattice) == pytest.approx(expected, rel=1e-9)
    # snapping into a convex region never lengthens the route
    assert route_length(lmat_route(shapely.box(*bounds), resolution)) <= expected + 1e-6


@pytest.mark.parametrize("region", ["square", "pentagon"])
@STATIC_SETTINGS
@given(resolution=st.floats(4.0, 25.0), u=st.floats(0, 1), v=st.floats(0, 1))
def test_lmat_every_interior_point_has_three_noncollinear_beacons(
        region: str, resolution: float, u: float, v: float) -> None:
    poly = REGIONS[region]
    minx, miny, maxx, maxy = poly.bounds
    p = np.array([minx + u * (maxx - minx), miny + v * (maxy - miny)])
    if not poly.contains(shapely.Point(p)):
        return
    points = lmat_route(poly, resolution)
    near = points[np.linalg.norm(points - p, axis=1) <= resolution * (1 + 1e-9)]
    assert near.shape[0] >= 3
    assert line_spread(near[None], np.ones((1, near.shape[0]), dtype=bool))[0] > 0.05


# --- Z-power and beacon schedules -----------------------------------------------------


def test_zpower_ranges_small_case() -> None:
    # one Z of side 10 m: steps 10, 14.14, 10; each point reaches its farther neighbour
    z = 10.0 * morton_order(1).astype(float)
    ranges = zpower_ranges(z, altitude_m=0.0, floor_m=0.0, ceiling_m=100.0)
    np.testing.assert_allclose(ranges, [10.0, 10 * math.sqrt(2), 10 * math.sqrt(2), 10.0])
    # slant at altitude 1 m; floor and ceiling clip
    with_h = zpower_ranges(z, altitude_m=1.0, floor_m=12.0, ceiling_m=14.0)
    np.testing.assert_allclose(with_h, [12.0, 14.0, 14.0, 12.0])
    lifted = zpower_ranges(z, altitude_m=1.0, floor_m=0.0, ceiling_m=100.0)
    assert lifted[0] == pytest.approx(math.sqrt(101.0))
    assert zpower_ranges(z[:1], 1.0, 5.0, 9.0).tolist() == [5.0]


def test_beacon_schedule_spacing_and_vertices() -> None:
    route = np.array([[0.0, 0.0], [15.0, 0.0], [15.0, 10.0]])
    stops, beacon = beacon_schedule(route, 10.0, "spacing")
    np.testing.assert_allclose(stops[beacon], [[0, 0], [10, 0], [15, 5], [15, 10]])
    assert route_length(stops) == pytest.approx(25.0)  # the schedule flies the route
    stops, beacon = beacon_schedule(route, 10.0, "vertices")
    assert beacon.all() and stops.shape == (3, 2)
    with pytest.raises(SedmagError):
        beacon_schedule(route, 10.0, "everywhere")


# --- missions -------------------------------------------------------------------------


@pytest.mark.parametrize("name", STATIC)
def test_static_mission_flies_its_route(name: str, small_scenario: Scenario) -> None:
    spy = ActionSpy(get_planner(name))
    result = run_mission(small_scenario, spy, seed=3)
    info = result.planner_info
    assert result.beacon_points == info["planned_beacon_points"]
    assert result.path_length_m == pytest.approx(info["route_length_m"] + info["approach_m"])
    assert max(spy.beacon_ranges) <= small_scenario.drone_max_range_m
    assert sum(r.event == "beacon" for r in result.trace) == result.beacon_points
    region = shapely.Polygon(result.region).buffer(1e-6)
    assert all(region.covers(shapely.Point(r.x, r.y)) for r in result.trace)


@pytest.mark.parametrize("name", STATIC)
def test_static_energy_does_not_depend_on_density(name: str) -> None:
    region = ((0.0, 0.0), (60.0, 0.0), (60.0, 60.0), (0.0, 60.0))
    e = {n: run_mission(Scenario(sensors=n, region=region), get_planner(name), seed=1).energy_j
         for n in (40, 90)}
    assert e[40] == e[90]


def test_multi_drone_static_stays_in_sectors() -> None:
    from sedmag.core.config import DEFAULT_REGION
    from sedmag.field.regions import grid_sectors, make_region

    result = run_mission(Scenario(sensors=120, drones=6), get_planner("zcurve"), seed=0)
    sectors = grid_sectors(make_region(DEFAULT_REGION), 6)
    for row in result.trace:
        assert sectors[row.drone].buffer(1e-6).covers(shapely.Point(row.x, row.y))
    assert len(result.per_drone) == 6


def test_options_and_validation(small_scenario: Scenario) -> None:
    coarse = run_mission(small_scenario, get_planner("scan", resolution_m=20.0), seed=0)
    fine = run_mission(small_scenario, get_planner("scan", resolution_m=6.0), seed=0)
    assert fine.path_length_m > coarse.path_length_m
    assert fine.localized_ratio >= coarse.localized_ratio
    vertices = run_mission(small_scenario, get_planner("scan", beacons="vertices"), seed=0)
    assert vertices.beacon_points == 2 * math.ceil(60.0 / 12.59)  # two ends per line
    fixed = run_mission(small_scenario, get_planner("zcurve", power_control=False), seed=0)
    zpow = run_mission(small_scenario, get_planner("zcurve"), seed=0)
    assert zpow.localized_ratio >= fixed.localized_ratio
    assert zpow.path_length_m == fixed.path_length_m
    for bad in ({"resolution_m": 0.0}, {"beacons": "sometimes"}, {"beacon_range_m": -1.0}):
        with pytest.raises(SedmagError):
            get_planner("lmat", **bad)


def test_beacon_range_never_above_drone_maximum(small_scenario: Scenario) -> None:
    from dataclasses import replace

    low = replace(small_scenario, drone=DroneConfig(max_range_m=15.0))
    for name in STATIC:
        spy = ActionSpy(get_planner(name, beacon_range_m=40.0))
        run_mission(low, spy, seed=0)
        assert max(spy.beacon_ranges) <= 15.0
