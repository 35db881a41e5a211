"""The yardstick in every result: ``path_lower_bound_m``, ``path_over_bound`` and
``rmse_over_crlb`` in the metrics, the paper's field against the formula, no planner
below the bound, and no planner able to see it."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest
import shapely
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial import cKDTree, distance_matrix

from sedmag import Scenario, get_planner, run_mission
from sedmag.planners import planner_names
from sedmag.protocol import MissionBrief
from sedmag.world.yardstick import covering_bound, hole_covering_bound, path_lower_bound

PAPER = Scenario(sensors=480)  # 100 m x 100 m, density 0.048: the paper's densest field
KEYS = ("path_lower_bound_m", "path_over_bound", "path_oracle_m", "rmse_over_crlb")


def test_the_metrics_carry_the_bounds_and_their_ratios():
    result = run_mission(Scenario(sensors=80), get_planner("ssedmag-reduced"), seed=3)
    m = result.metrics()
    assert all(k in m for k in KEYS)
    assert m["path_lower_bound_m"] > 0
    assert m["path_over_bound"] == pytest.approx(m["path_length_m"] / m["path_lower_bound_m"])
    assert m["rmse_over_crlb"] == pytest.approx(m["rmse_m"] / m["crlb_rmse_m"])
    assert m["path_oracle_m"] is None  # only when asked (Scenario(oracle=True), --oracle)
    lazy = run_mission(Scenario(sensors=40), get_planner("zcurve"), seed=3)
    assert "path_bound" not in vars(lazy)  # nobody asked yet: a timing run does not pay
    assert lazy.metrics()["path_lower_bound_m"] == vars(lazy)["path_bound"].lower_bound_m
    # no shadowing: the CRLB is 0, the ratio undefined
    exact = run_mission(Scenario(sensors=40, radio=dataclasses.replace(
        Scenario().radio, sigma_db=0.0)), get_planner("ssedmag-reduced"), seed=3).metrics()
    assert exact["crlb_rmse_m"] == 0.0 and exact["rmse_over_crlb"] is None


def test_the_paper_field_bound_equals_the_formula():
    result = run_mission(PAPER, get_planner("zcurve"), seed=0)
    pts, region = result.true_positions, shapely.Polygon(result.region)
    r, start = PAPER.radio.sensor_range_m, (50.0, 50.0)
    b = result.path_bound
    assert b is not None and b.range_m == r and b.drones == 1
    # delta from a dense search: the exact value is at least it and within a grid step
    xs = np.linspace(0.0, 100.0, 801)
    probe = cKDTree(pts).query(np.array([(x, y) for x in xs for y in xs]))[0].max()
    assert probe <= b.covering_radius_m <= probe + 0.125 / math.sqrt(2) + 1e-6
    cover = (region.area - math.pi * (r + b.covering_radius_m) ** 2) / (
        2 * (r + b.covering_radius_m))
    assert b.covering_m == pytest.approx(max(0.0, cover), rel=1e-12)
    # the spanning-tree bound from the complete graph's MST (no Delaunay)
    mst = minimum_spanning_tree(distance_matrix(pts, pts)).data
    tree = max(0.0, float(np.min(np.hypot(*(pts - start).T))) - r) + float(
        np.maximum(0.0, mst - 2 * r).sum())
    assert b.spanning_tree_m == pytest.approx(tree, rel=1e-9, abs=1e-9)
    holes = hole_covering_bound(pts, r)[0]
    assert result.metrics()["path_lower_bound_m"] == max(b.covering_m, holes, b.spanning_tree_m)
    assert covering_bound(region.area, r, b.covering_radius_m) == b.covering_m


def _over_bound(scenario: Scenario, seeds: range) -> list[tuple[str, int, float]]:
    out = []
    for name in planner_names():
        for seed in seeds:
            m = run_mission(scenario, get_planner(name), seed=seed).metrics()
            out.append((name, seed, m["path_over_bound"]))
    return out


def test_no_planner_flies_less_than_the_bound_on_three_fields():
    low = [x for x in _over_bound(Scenario(sensors=160), range(3)) if x[2] < 1]
    assert not low, f"a planner beat the lower bound (a bug in the bound): {low}"


@pytest.mark.slow
@pytest.mark.parametrize("scenario", [PAPER, Scenario(sensors=480, drones=2),
                                      Scenario(sensors=480, radio=dataclasses.replace(
                                          Scenario().radio, reception="disk"))],
                         ids=["paper", "two-drones", "disk"])
def test_no_planner_flies_less_than_the_bound_on_twenty_seeds(scenario):
    low = [x for x in _over_bound(scenario, range(20)) if x[2] < 1]
    assert not low, f"a planner beat the lower bound (a bug in the bound): {low}"


class _Spy:
    """Flies ``inner`` and keeps everything the simulator hands it."""

    def __init__(self, inner: Any) -> None:
        self.inner, self.seen = inner, []

    @property
    def name(self) -> str:
        return self.inner.name

    def plan(self, brief: MissionBrief, rng: np.random.Generator):
        self.seen.append(brief)
        gen = self.inner.plan(brief, rng)
        obs = None
        try:
            while True:
                action = gen.send(obs)
                obs = yield action
                self.seen.append(obs)
        except StopIteration as stop:
            return stop.value


def _leaves(obj: Any, out: list[Any], names: set[str]) -> None:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            names.add(f.name)
            _leaves(getattr(obj, f.name), out, names)
    elif isinstance(obj, dict):
        names.update(map(str, obj))
        for v in obj.values():
            _leaves(v, out, names)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            _leaves(v, out, names)
    elif isinstance(obj, np.ndarray):
        out.extend(np.asarray(obj, dtype=float).ravel().tolist() if obj.dtype.kind in "fiu"
                   else [])
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        out.append(float(obj))


def test_a_planner_never_sees_the_bounds():
    spy = _Spy(get_planner("ssedmag-reduced"))
    result = run_mission(Scenario(sensors=60), spy, seed=5)
    values: list[float] = []
    names: set[str] = set()
    _leaves(spy.seen, values, names)
    assert not {n for n in names if "bound" in n or "oracle" in n or "yardstick" in n}
    b = result.path_bound
    assert b is not None
    secrets = [b.lower_bound_m, b.covering_m, b.hole_covering_m, b.spanning_tree_m,
               b.covering_radius_m, b.hole_radius_m]
    for s in secrets:
        if s > 0:
            assert not any(math.isclose(v, s, rel_tol=1e-12) for v in values), s
    # and the brief has no field for them: what it holds is fixed
    assert {f.name for f in dataclasses.fields(MissionBrief)} == {
        "drone", "drone_count", "start", "region", "sector", "sensor_range_m", "max_range_m",
        "radio", "drone_config", "localization"}


def test_the_bound_is_over_the_live_sensors_and_all_drones():
    scenario = Scenario(sensors=120, drones=2, dead_sensors=0.3)
    result = run_mission(scenario, get_planner("ssedmag-reduced"), seed=2)
    assert result.faults is not None
    dead = np.isin(result.ids, result.faults["dead_ids"])
    assert 0 < dead.sum() < len(dead)
    sectors = [shapely.Polygon(s) for s in result.sectors]
    starts = [(c.x, c.y) for c in (p.centroid for p in sectors)]
    want = path_lower_bound(result.true_positions[~dead], shapely.Polygon(result.region),
                            starts, scenario.radio.sensor_range_m)
    assert result.path_bound == want and want.drones == 2
    every = path_lower_bound(result.true_positions, shapely.Polygon(result.region), starts,
                             scenario.radio.sensor_range_m)
    assert every != want  # the dead sensors would have counted
