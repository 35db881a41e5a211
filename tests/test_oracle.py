"""The oracle's reference path (``path_oracle_m``): a feasible cover, never below the
lower bound, only when asked, and invisible to the mission."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix

from sedmag import Scenario, get_planner, run_mission
from sedmag.checks import without_wall_times
from sedmag.study.tasks import build_scenario, check_scenario_options
from sedmag.world.oracle import _fix_collinear, beacon_cover, oracle_path
from sedmag.world.yardstick import path_lower_bound


def _covered(pts: np.ndarray, beacons: np.ndarray, r: float, k: int) -> None:
    for p in pts:
        mine = beacons[np.linalg.norm(beacons - p, axis=1) <= r]
        assert len(mine) >= k
        centred = mine - mine.mean(axis=0)
        s = np.linalg.svd(centred, compute_uv=False)
        assert s[1] > 1e-6 * s[0], f"collinear beacons for {p}"


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 60), st.integers(0, 2**32 - 1), st.floats(3.0, 20.0), st.integers(3, 4))
def test_every_sensor_hears_k_non_collinear_beacons(n, seed, r, k):
    pts = np.random.default_rng(seed).uniform(0, 80, size=(n, 2))
    _covered(pts, beacon_cover(pts, r, k=k), r, k)


def test_collinear_beacons_are_completed():
    # one sensor hearing five candidates; the cover chose three on a line
    cand = np.array([[-1.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 0.5], [0.0, -0.9]])
    a = csr_matrix(np.ones((1, 5)))
    chosen = [0, 1, 2]
    _fix_collinear(chosen, cand, a, np.zeros((1, 2)))
    assert chosen == [0, 1, 2, 4]  # the farthest from the line
    _covered(np.zeros((1, 2)), cand[chosen], 1.0, 3)


@settings(max_examples=20, deadline=None)
@given(st.integers(1, 50), st.integers(0, 2**32 - 1), st.integers(1, 2))
def test_the_bound_never_exceeds_the_oracle(n, seed, drones):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 100, size=(n, 2))
    starts = [tuple(s) for s in rng.uniform(0, 100, size=(drones, 2))]
    r = 12.59
    oracle = oracle_path(pts, starts, r, seed=seed % 1000)
    bound = path_lower_bound(pts, shapely.box(0, 0, 100, 100), starts, r)
    assert bound.lower_bound_m <= oracle.length_m + 1e-6
    # the oracle's paths start at the starts and hold every beacon once
    assert [tuple(p[0]) for p in oracle.paths] == starts
    assert sum(len(p) - 1 for p in oracle.paths) == len(oracle.beacons)
    legs = sum(float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) for p in oracle.paths)
    assert oracle.length_m == pytest.approx(legs)


def test_the_oracle_is_only_computed_when_asked_and_changes_nothing_else():
    base = Scenario(sensors=120)
    off = run_mission(base, get_planner("ssedmag-reduced"), seed=4)
    on = run_mission(Scenario(sensors=120, oracle=True), get_planner("ssedmag-reduced"), seed=4)
    assert off.metrics()["path_oracle_m"] is None
    m = on.metrics()
    assert m["path_lower_bound_m"] <= m["path_oracle_m"] < m["path_length_m"] * 10
    a, b = without_wall_times(off.metrics()), without_wall_times(m)
    a.pop("path_oracle_m"), b.pop("path_oracle_m")
    assert a == b
    assert on.trace_csv() == off.trace_csv()
    # deterministic
    again = run_mission(Scenario(sensors=120, oracle=True), get_planner("ssedmag-reduced"),
                        seed=4).metrics()["path_oracle_m"]
    assert again == m["path_oracle_m"]


def test_the_paper_field_oracle_is_a_few_hundred_metres():
    m = run_mission(Scenario(sensors=480, oracle=True), get_planner("zcurve"),
                    seed=1000).metrics()
    assert 500 < m["path_oracle_m"] < 900
    assert m["path_oracle_m"] > 2 * m["path_lower_bound_m"]


def test_run_and_study_files_take_the_oracle(tmp_path):
    out = tmp_path / "m.json"
    proc = subprocess.run([sys.executable, "-m", "sedmag", "run", "--sensors", "60",
                           "--oracle", "--json", str(out), "--quiet"], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    m = json.loads(out.read_text())
    assert math.isfinite(m["path_oracle_m"]) and m["path_oracle_m"] > 0
    check_scenario_options({"oracle": True}, "study.toml: [scenario]")
    assert build_scenario({"oracle": True}).oracle
    with pytest.raises(Exception, match="oracle: expected true or false"):
        check_scenario_options({"oracle": 1}, "study.toml: [scenario]")
