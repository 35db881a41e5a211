"""The simulator: energy and latency formulas, determinism, the information boundary."""

import ast
import json
import math
import pathlib
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sedmag
from sedmag import Scenario, get_planner, run_mission
from sedmag.checks import check_planner
from sedmag.core.errors import PlannerError
from sedmag.protocol import Beacon, MoveTo

SRC = pathlib.Path(sedmag.__file__).parent


def _strip_wall_times(metrics):
    out = {k: v for k, v in metrics.items() if not k.endswith("_time_s")}
    out["planner_info"] = {k: v for k, v in out["planner_info"].items()
                           if not k.endswith("_time_s")}
    return out


def test_energy_and_latency_follow_eqs_3_and_13(small_scenario):
    r = run_mission(small_scenario, get_planner("sedmag"), seed=3)
    for d in r.per_drone:
        assert d.energy_j == pytest.approx(0.1 * d.path_length_m + 0.001 * d.beacon_points)
        assert d.latency_s == pytest.approx(d.beacon_points * 0.00064 + d.path_length_m / 2)
    assert r.energy_j == pytest.approx(0.1 * r.path_length_m + 0.001 * r.beacon_points)
    assert r.latency_s == pytest.approx(r.beacon_points * 0.00064 + r.path_length_m / 2)


def test_same_seed_same_metrics_json_except_wall_times(small_scenario):
    a = run_mission(small_scenario, get_planner("sedmag"), seed=11).metrics()
    b = run_mission(small_scenario, get_planner("sedmag"), seed=11).metrics()
    assert json.dumps(_strip_wall_times(a)) == json.dumps(_strip_wall_times(b))
    c = run_mission(small_scenario, get_planner("sedmag"), seed=12).metrics()
    assert _strip_wall_times(a) != _strip_wall_times(c)


def _metrics_text(seed):
    r = run_mission(Scenario(sensors=60, region=((0, 0), (60, 0), (60, 60), (0, 60))),
                    get_planner("sedmag"), seed=seed)
    return json.dumps(_strip_wall_times(r.metrics())) + r.trace_csv()


def test_same_bytes_in_worker_processes():
    here = [_metrics_text(s) for s in (1, 2)]
    with ProcessPoolExecutor(max_workers=2) as pool:
        there = list(pool.map(_metrics_text, (1, 2)))
    assert here == there


def test_trace_is_in_mission_order_and_recomputes_the_metrics(small_scenario):
    r = run_mission(small_scenario, get_planner("sedmag"), seed=4)
    lines = r.trace_csv().splitlines()
    assert lines[0] == "drone,step,x,y,event,target"
    rows = [line.split(",") for line in lines[1:]]
    assert {row[4] for row in rows} <= {"move", "beacon"}
    assert [int(row[1]) for row in rows] == list(range(len(rows)))
    xy = np.array([(float(row[2]), float(row[3])) for row in rows])
    assert np.linalg.norm(np.diff(xy, axis=0), axis=1).sum() == pytest.approx(
        r.path_length_m, abs=1e-3)
    assert sum(row[4] == "beacon" for row in rows) == r.beacon_points
    targets = {int(row[5]) for row in rows if row[5]}
    assert targets <= set(r.ids.tolist())


def test_metrics_json_has_the_contract_fields(small_scenario):
    m = run_mission(small_scenario, get_planner("sedmag"), seed=0).metrics()
    for key in ("planner", "sensors", "drones", "seed", "localized_ratio", "failure_ratio",
                "rmse_m", "mean_error_m", "beacons_per_sensor", "beacon_points",
                "path_length_m", "energy_j", "latency_s", "planning_time_s", "per_drone"):
        assert key in m
    for key in ("path_length_m", "beacon_points", "energy_j", "latency_s"):
        assert key in m["per_drone"][0]
    json.dumps(m, allow_nan=False)


def test_sedmag_passes_the_conformance_check():
    check_planner(get_planner("sedmag"))


def _imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


#: Packages that hold or reach the truth (the world and the field it reads) or sit above
#: the planners (the conformance check, studies, files, the CLI). A KD-tree library is not
#: among them: a planner may index its own estimates and beacon points (cover does).
TRUTH_PACKAGES = ("sedmag.world", "sedmag.field", "sedmag.checks", "sedmag.study", "sedmag.io",
                  "sedmag.cli")


@pytest.mark.parametrize("path", sorted((SRC / "planners").rglob("*.py")) + [SRC / "protocol.py"],
                         ids=lambda p: str(p.relative_to(SRC)))
def test_planner_code_cannot_import_the_truth(path):
    reached = {m for m in _imports(path)
               if any(m == t or m.startswith(t + ".") for t in TRUTH_PACKAGES)}
    assert not reached


def test_the_brief_and_observations_hold_no_positions(small_scenario):
    """The protocol's types: no field of any observation is named like a truth."""
    from dataclasses import fields

    from sedmag import protocol

    for kind in (protocol.MissionBrief, protocol.NeighbourTables, protocol.BeaconHeard,
                 protocol.Estimates, protocol.Arrived):
        names = {f.name for f in fields(kind)}
        assert not names & {"true_positions", "truth", "deployment", "world"}


def test_out_of_range_beacon_is_a_planner_error(small_scenario):
    class Loud:
        name = "loud"

        def plan(self, brief, rng):
            yield Beacon(brief.max_range_m * 2)

    with pytest.raises(PlannerError, match="beacon range"):
        run_mission(small_scenario, Loud(), seed=0)


def test_a_planner_that_never_ends_is_stopped(small_scenario):
    class Forever:
        name = "forever"

        def plan(self, brief, rng):
            while True:
                yield MoveTo(1.0, 1.0)

    with pytest.raises(PlannerError, match="did not finish"):
        run_mission(small_scenario, Forever(), seed=0, max_actions=100)


def test_unknown_action_is_rejected(small_scenario):
    class Odd:
        name = "odd"

        def plan(self, brief, rng):
            yield "fly!"

    with pytest.raises(PlannerError, match="unknown action"):
        run_mission(small_scenario, Odd(), seed=0)


def test_drones_interleave_in_time_order():
    """Two drones: the trace's global order follows each drone's clock."""

    class Walker:
        name = "walker"

        def plan(self, brief, rng):
            for k in range(1, 4):
                yield MoveTo(brief.start[0] + k * (1 + brief.drone), brief.start[1])

    r = run_mission(Scenario(sensors=30, drones=2, region=((0, 0), (60, 0), (60, 30), (0, 30))),
                    Walker(), seed=0)
    moves = [(row.drone, row.step) for row in r.trace if row.step > 0]
    # drone 0 flies 1 m a step (0.5 s), drone 1 2 m (1 s): in time order drone 1's first
    # move (t = 1 s) comes before drone 0's third (t = 1.5 s), which one-drone-after-the-
    # other execution would not give.
    assert moves.index((1, 1)) < moves.index((0, 3)) < moves.index((1, 2))
    assert r.latency_s == pytest.approx(max(d.latency_s for d in r.per_drone))
    assert r.per_drone[1].path_length_m == pytest.approx(2 * r.per_drone[0].path_length_m)


def test_nan_metrics_become_null_in_json(small_scenario):
    class Idle:
        name = "idle"

        def plan(self, brief, rng):
            return
            yield

    m = run_mission(small_scenario, Idle(), seed=0).metrics()
    assert m["rmse_m"] is None and m["localized_ratio"] == 0.0
    assert m["failure_ratio"] == 1.0
    assert not math.isnan(m["energy_j"])


def test_hello_link_lengths_carry_the_shadowing_noise():
    """Each link's length is the mean of two RSS estimates: log(est / true) is the log of
    the mean of two independent 10**(-X / 33) factors. Its sd, computed from 10**6 draws
    of that law, is compared with the sd over a 480-sensor field's links, within 5
    standard errors (1 / sqrt(2 m) relative for m links). Noise-free tables (sd 0) or
    one draw per link (sd 0.121 instead of 0.085) fail."""
    from sedmag.field.build import build_deployment
    from sedmag.world.truth import World

    scenario = Scenario(sensors=480)
    field = build_deployment(scenario, np.random.default_rng(0))
    world = World(field, scenario, np.random.default_rng(1))
    est, true = world.hello().links.tocoo(), world.true_links.tocoo()
    assert (est.row == true.row).all() and (est.col == true.col).all()
    upper = est.row < est.col
    logs = np.log(est.data[upper] / true.data[upper])
    factors = 10 ** (-np.random.default_rng(2).normal(0, math.sqrt(3), (2, 10**6)) / 33)
    expected = np.std(np.log(factors.mean(axis=0)))
    assert np.std(logs) == pytest.approx(expected, rel=5 / math.sqrt(2 * logs.size))
    assert abs(np.mean(logs) - np.mean(np.log(factors.mean(axis=0)))) < 5 * expected / math.sqrt(
        logs.size)


@pytest.mark.parametrize("slow_step", ["crlb", "estimates"])
def test_wall_time_covers_the_final_localization_and_the_bound(small_scenario, monkeypatch,
                                                                 slow_step):
    """wall_time_s runs to the end of the mission's result: the final localization of
    every sensor and the Cramer-Rao bound are inside it (issue 13)."""
    import time

    import sedmag.world.truth as sim

    base = run_mission(small_scenario, get_planner("zcurve"), seed=2).wall_time_s
    original = getattr(sim.World, slow_step)
    calls = []

    def slowed(self, *args):
        calls.append(1)
        out = original(self, *args)
        if slow_step == "crlb" or len(args[0]) == self.size:  # the final calls only
            time.sleep(0.3)
        return out

    monkeypatch.setattr(sim.World, slow_step, slowed)
    r = run_mission(small_scenario, get_planner("zcurve"), seed=2)
    assert calls
    assert r.wall_time_s >= 0.3 + 0.5 * base


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 60))
def test_flat_reception_store_keeps_every_sensors_beacons_in_order(seed, beacons):
    """The World keeps receptions in flat arrays chained per sensor (a compiled walk
    gathers them): after random beacons, each sensor's list (beacon_lists, received,
    the trilateration input) is exactly what it heard, in the order heard, as a plain
    per-sensor list built from the BeaconHeard observations says."""
    from sedmag.field.build import build_deployment
    from sedmag.world.truth import World

    rng = np.random.default_rng(seed)
    scenario = Scenario(sensors=80)
    world = World(build_deployment(scenario, rng), scenario, np.random.default_rng(seed))
    want: list[list[tuple[float, float, float]]] = [[] for _ in range(world.size)]
    for _ in range(beacons):
        heard = world.beacon(tuple(rng.uniform(0, 100, 2)), float(rng.uniform(2, 40)))
        for s, d in zip(heard.sensors.tolist(), heard.ground_distances_m.tolist(),
                        strict=True):
            want[s].append((*heard.position, d))
    order = rng.permutation(world.size)
    lists = world.beacon_lists(tuple(order.tolist()))
    assert lists.indices.tolist() == order.tolist()
    for s, rows in zip(order.tolist(), lists.beacons, strict=True):
        assert rows.shape == (len(want[s]), 3)
        assert [tuple(r) for r in rows.tolist()] == want[s]
    assert world.received().tolist() == [len(x) for x in want]
    # the compiled CRLB walk gives the bits of the ragged numpy bound on the same lists
    from sedmag.physics.bounds import position_crlb_ragged

    offsets, w, _ = world._gather(np.arange(world.size))
    at = rng.uniform(0, 100, (world.size, 2))
    assert np.array_equal(world.crlb(at), position_crlb_ragged(
        at, offsets, w, scenario.drone.altitude_m, scenario.radio), equal_nan=True)
