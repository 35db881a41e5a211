"""Faults (issue 11 part 3, :mod:`sedmag.world.faults`): lost beacons, dead sensors, a failing
drone and a battery. Off by default; each one injected by the simulator only, and coped
with by planners that are never told (docs/faults.md)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
from scipy.sparse import csr_matrix

from contract import assert_refused, run_in_process
from sedmag import ConfigError, DroneConfig, Scenario, get_planner, run_mission
from sedmag.checks import check_planner, check_result, without_wall_times
from sedmag.core.errors import ConfigTypeError
from sedmag.planners.sectors import reachable_from, reassign_lost
from sedmag.protocol import Gather, Hello, MoveTo, Post
from sedmag.study.tasks import build_scenario
from sedmag.world.faults import HEARTBEAT_TIMEOUT_S, parse_drone_failure

SQUARE60 = ((0.0, 0.0), (60.0, 0.0), (60.0, 60.0), (0.0, 60.0))
SMALL = Scenario(sensors=60, region=SQUARE60)
FIELD = Scenario()  # the paper's 240 sensors in 100 m x 100 m
SEDMAG_VARIANTS = ("sedmag", "ssedmag", "ssedmag-reduced", "ssedmag-reduced-balanced")


def _metrics(scenario: Scenario, planner: str, seed: int) -> dict:
    return run_mission(scenario, get_planner(planner), seed=seed).metrics()


# --- off by default; streams; reproducibility -------------------------------------------


def test_without_faults_the_metrics_have_no_faults_object_and_zeros_change_nothing():
    default = _metrics(SMALL, "ssedmag", 3)
    assert "faults" not in default
    zeros = _metrics(replace(SMALL, beacon_loss=0.0, dead_sensors=0.0), "ssedmag", 3)
    assert without_wall_times(zeros) == without_wall_times(default)


def test_beacon_loss_only_removes_receptions_the_radio_drew_anyway():
    """Zcurve flies the same route whatever it hears, so with loss every sensor holds a
    subset of the beacons it holds without: the fault stream is separate and the radio
    stream is not shifted."""
    clean = run_mission(FIELD, get_planner("zcurve"), seed=7)
    lossy = run_mission(replace(FIELD, beacon_loss=0.3), get_planner("zcurve"), seed=7)
    assert np.array_equal(clean.true_positions, lossy.true_positions)
    assert clean.trace_csv() == lossy.trace_csv()
    assert np.all(lossy.beacons_received <= clean.beacons_received)
    f = lossy.faults
    assert f is not None
    assert f["receptions_lost"] == int(clean.beacons_received.sum()
                                       - lossy.beacons_received.sum())
    # each reception is lost with probability 0.3: a binomial, within 5 sigma
    tries = int(clean.beacons_received.sum())
    assert abs(f["receptions_lost"] - 0.3 * tries) < 5 * math.sqrt(tries * 0.3 * 0.7)


def test_same_seed_same_bytes_with_every_fault():
    scenario = replace(SMALL, drones=3, beacon_loss=0.2, dead_sensors=0.05,
                       drone_failure=(1, 40.0), battery_j=60.0)
    runs = [run_mission(scenario, get_planner("ssedmag-reduced-balanced"), seed=11)
            for _ in range(2)]
    a, b = (json.dumps(without_wall_times(r.metrics())) for r in runs)
    assert a == b
    assert runs[0].trace_csv() == runs[1].trace_csv()


def test_sweep_rows_with_faults_are_the_same_on_one_and_two_workers(tmp_path):
    rows = []
    for workers in ("1", "2"):
        path = tmp_path / f"rows{workers}.jsonl"
        code, _, err = run_in_process(
            ["sweep", "--planner", "ssedmag", "--planner", "zcurve", "--sensors", "40",
             "--region-size", "50", "--seeds", "3", "--drones", "2", "--workers", workers,
             "--beacon-loss", "0.3", "--dead-sensors", "0.05", "--drone-failure", "1@30",
             "--battery-j", "80", "--quiet", "--rows", str(path)], tmp_path)
        assert code == 0, err
        rows.append([without_wall_times(json.loads(line))
                     for line in path.read_text().splitlines()])
    assert rows[0] == rows[1]
    assert all(r["faults"] is not None and r["dead_sensors"] == 2 for r in rows[0])


# --- beacon loss ------------------------------------------------------------------------


@pytest.mark.parametrize("name", [*SEDMAG_VARIANTS, "dreams"])
def test_with_beacon_loss_every_sedmag_variant_and_dreams_still_localize_everything(name):
    clean = _metrics(FIELD, name, 2)
    lossy = _metrics(replace(FIELD, beacon_loss=0.3), name, 2)
    assert lossy["faults"]["live_components"] == 1  # a connected field
    assert lossy["failure_ratio"] == 0.0
    assert lossy["faults"]["sensors_remaining"] == 0
    assert lossy["faults"]["receptions_lost"] > 0
    assert lossy["beacon_points"] > clean["beacon_points"]  # the price: more beacons


def test_a_drone_whose_root_search_failed_finds_a_new_anchor():
    """Seed 43 at P = 0.5: DREAMS's WSA search of its root fails (lost replies), so no
    sensor has a believed position; the final sweep starts afresh from a full-power
    beacon (``SensorVisits._reanchor``) instead of giving up on all 120 sensors."""
    scenario = Scenario(sensors=120, region=((0, 0), (70, 0), (70, 70), (0, 70)),
                        beacon_loss=0.5)
    m = _metrics(scenario, "dreams", 43)
    assert m["planner_info"]["backtracks"] == 0  # the traversal never started
    assert m["faults"]["sensors_remaining"] == 0


def test_a_failed_reanchor_is_retried_until_a_fix_passes_the_sensors_test():
    """Seed 4009 at P = 0.8: SEDMAG's three root searches and its first fresh search
    leave their sensors with too few, badly placed receptions for a fix that passes the
    sensor's consistency test, so no position is believed; the final sweep searches
    afresh again (``REANCHOR_ATTEMPTS``) instead of ending with 0 of 240 localized."""
    scenario = Scenario(sensors=240, region=((0, 0), (100, 0), (100, 100), (0, 100)),
                        beacon_loss=0.8)
    m = _metrics(scenario, "sedmag", 4009)
    assert m["localized_ratio"] == 1.0
    assert m["max_error_m"] < scenario.radio.sensor_range_m / 2


def test_beacon_loss_raises_zcurves_failure_ratio():
    seeds = range(3)
    clean = [_metrics(FIELD, "zcurve", s)["failure_ratio"] for s in seeds]
    lossy = [_metrics(replace(FIELD, beacon_loss=0.3), "zcurve", s)["failure_ratio"]
             for s in seeds]
    assert np.mean(lossy) > np.mean(clean)


# --- dead sensors -----------------------------------------------------------------------


def test_dead_sensors_are_silent_and_counted_apart():
    scenario = replace(FIELD, dead_sensors=0.05)
    result = run_mission(scenario, get_planner("zcurve"), seed=4)
    f = result.faults
    assert f is not None and f["dead_sensors"] == 12 and f["live_sensors"] == 228
    dead = np.isin(result.ids, f["dead_ids"])
    assert dead.sum() == 12
    assert not result.beacons_received[dead].any()
    assert not result.localized[dead].any()
    assert result.localized_ratio == pytest.approx(result.localized[~dead].mean())
    assert f["sensors_remaining"] == int((~dead & ~result.localized).sum())
    assert sorted(f["remaining_ids"]) == sorted(result.ids[~dead & ~result.localized].tolist())


@pytest.mark.parametrize("name", SEDMAG_VARIANTS)
def test_with_dead_sensors_every_sedmag_variant_localizes_every_live_sensor(name):
    m = _metrics(replace(FIELD, dead_sensors=0.05), name, 5)
    assert m["faults"]["dead_sensors"] == 12
    assert m["faults"]["live_components"] == 1
    assert m["faults"]["sensors_remaining"] == 0
    assert m["localized_ratio"] == 1.0


@dataclass(frozen=True)
class _HelloOnly:
    """Collects the neighbour tables and ends."""

    seen: list
    name: str = "hello-only"

    def plan(self, brief, rng):
        self.seen.append((yield Hello()))
        return {}


def test_dead_sensors_send_no_hello_and_the_live_links_are_unchanged():
    seen: list = []
    clean = run_mission(SMALL, _HelloOnly(seen), seed=9)
    faulty = run_mission(replace(SMALL, dead_sensors=0.1), _HelloOnly(seen), seed=9)
    before, after = seen
    dead = np.isin(clean.ids, faulty.faults["dead_ids"])
    assert dead.sum() == 6
    assert all(after.neighbours(i).size == 0 for i in np.flatnonzero(dead))
    live = np.flatnonzero(~dead)
    assert (after.links[live][:, live] != before.links[live][:, live]).nnz == 0


def test_a_lone_drone_serves_only_what_its_root_reaches():
    links = csr_matrix(np.array([[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 1], [0, 0, 1, 0]],
                                dtype=float))
    assert reachable_from(links, 0).tolist() == [0, 1]
    assert reachable_from(links, 3).tolist() == [2, 3]


# --- drone failure ----------------------------------------------------------------------


@pytest.mark.parametrize("name", [*SEDMAG_VARIANTS, "dreams"])
def test_six_drones_one_failing_at_60_s_still_localize_everything(name):
    scenario = replace(FIELD, drones=6, drone_failure=(0, 60.0))
    result = run_mission(scenario, get_planner(name), seed=1)
    check_result(result, scenario)
    m = result.metrics()
    assert m["faults"]["drones_failed"] == [0]
    assert m["faults"]["per_drone"][0]["ended"] == "failed"
    assert m["per_drone"][0]["latency_s"] <= 60.0 + 1e-9
    assert m["failure_ratio"] == 0.0 and m["faults"]["sensors_remaining"] == 0


def test_survivors_wait_for_the_heartbeat_timeout_not_forever():
    """The drones meet at the ground station after their sweeps; a drone that
    failed before it got there is counted once the station declares it lost."""
    scenario = replace(SMALL, drones=3, drone_failure=(2, 5.0))
    result = run_mission(scenario, get_planner("ssedmag"), seed=0)
    assert result.faults is not None and result.faults["sensors_remaining"] == 0
    assert result.per_drone[2].latency_s <= 5.0 + 1e-9
    assert all(d.latency_s >= 5.0 + HEARTBEAT_TIMEOUT_S for d in result.per_drone[:2])


@dataclass(frozen=True)
class _Meet:
    """Drone 0 waits at the ground station for both drones' posts; drone 1 flies 100 m
    (50 s) first. Records each drone's mailbox."""

    seen: list
    name: str = "meet"

    def plan(self, brief, rng):
        if brief.drone == 1:
            yield MoveTo(brief.start[0] + 100.0, brief.start[1])
        yield Post("x", brief.drone)
        self.seen.append((brief.drone, (yield Gather("x", 2))))
        return {}


def test_a_gather_counts_a_lost_drone_once_the_station_declares_it():
    seen: list = []
    scenario = replace(SMALL, drones=2, drone_failure=(1, 10.0))
    result = run_mission(scenario, _Meet(seen), seed=0)
    assert result.per_drone[1].latency_s == pytest.approx(10.0)  # cut mid-flight
    assert result.per_drone[1].path_length_m == pytest.approx(20.0)
    assert result.per_drone[0].latency_s == pytest.approx(10.0 + HEARTBEAT_TIMEOUT_S)
    (drone, mail), = seen
    assert drone == 0 and mail.lost == (1,) and mail.senders == (0,)


def test_a_drone_that_fails_while_it_waits_stops_at_the_failure_time():
    seen: list = []
    scenario = replace(SMALL, drones=2, drone_failure=(0, 10.0))
    result = run_mission(scenario, _Meet(seen), seed=0)
    assert result.per_drone[0].latency_s == pytest.approx(10.0)
    assert result.per_drone[0].wait_s == pytest.approx(10.0)
    assert result.faults is not None and result.faults["drones_failed"] == [0]
    (drone, mail), = seen  # drone 1 read both posts at 50 s; drone 0 read nothing
    assert drone == 1 and mail.senders == (0, 1) and mail.lost == (0,)


@dataclass(frozen=True)
class _Ask:
    """Drone 0 posts and waits for a post of drone 1, which never comes; drone 1 flies
    100 m (50 s) and asks the station who is lost."""

    seen: list
    name: str = "ask"

    def plan(self, brief, rng):
        if brief.drone == 0:
            yield Post("x", 0)
            yield Gather("x", 2)
            return {}
        yield MoveTo(brief.start[0] + 100.0, brief.start[1])
        self.seen.append((yield Post("y", 1)))
        yield Post("x", 1)
        return {}


def test_a_drone_failing_while_it_waits_is_declared_in_mission_time():
    seen: list = []
    run_mission(replace(SMALL, drones=2, drone_failure=(0, 10.0)), _Ask(seen), seed=0)
    (mail,) = seen
    assert mail.lost == (0,)  # at 50 s the station has known since 15 s


def test_the_coordinator_failing_at_take_off_is_replaced():
    scenario = replace(SMALL, drones=4, drone_failure=(0, 0.0))
    for name in ("ssedmag-reduced-balanced", "sedmag"):
        result = run_mission(scenario, get_planner(name), seed=2)
        assert result.per_drone[0].path_length_m == 0.0
        assert result.faults is not None and result.faults["sensors_remaining"] == 0


def test_a_lone_drone_that_fails_reports_what_was_left():
    scenario = replace(SMALL, drone_failure=(0, 30.0))
    result = run_mission(scenario, get_planner("sedmag"), seed=1)
    check_result(result, scenario)
    f = result.faults
    assert f is not None
    assert result.per_drone[0].latency_s == pytest.approx(30.0)  # cut mid-move at 30 s
    assert f["sensors_remaining"] > 0
    assert f["sensors_remaining"] == int((~result.localized).sum())
    assert result.failure_ratio == pytest.approx(f["sensors_remaining"] / 60)


def test_reassign_gives_a_lost_cell_to_the_nearest_survivors():
    # a path 0-1-2-3-4-5, cells: drone 0 {0, 1}, drone 1 {2, 3}, drone 2 {4, 5}
    n = 6
    rows = np.arange(n - 1)
    links = csr_matrix((np.ones(2 * (n - 1)), (np.r_[rows, rows + 1], np.r_[rows + 1, rows])),
                       shape=(n, n))
    owner = np.array([0, 0, 1, 1, 2, 2])
    assert reassign_lost(links, owner, (1,)).tolist() == [0, 0, 0, 2, 2, 2]
    assert reassign_lost(links, owner, (0, 1)).tolist() == [2, 2, 2, 2, 2, 2]
    assert reassign_lost(links, owner, ()).tolist() == owner.tolist()


# --- battery ----------------------------------------------------------------------------


@pytest.mark.parametrize("name,drones", [("sedmag", 1), ("ssedmag-reduced", 1),
                                         ("dreams", 1), ("zcurve", 1),
                                         ("ssedmag-reduced-balanced", 4), ("sedmag", 4)])
def test_a_short_battery_brings_every_drone_home_within_budget(name, drones):
    base = replace(SMALL, drones=drones)
    need = run_mission(base, get_planner(name), seed=6).per_drone
    budget = 0.4 * min(d.energy_j for d in need)
    scenario = replace(base, battery_j=budget)
    result = run_mission(scenario, get_planner(name), seed=6)
    check_result(result, scenario)
    f = result.faults
    assert f is not None
    for i, d in enumerate(result.per_drone):
        rows = [r for r in result.trace if r.drone == i]
        assert (rows[-1].x, rows[-1].y) == (rows[0].x, rows[0].y)  # back at take-off
        assert f["per_drone"][i]["distance_from_start_m"] == 0.0
        assert d.energy_j <= budget * (1 + 1e-9)
        assert f["per_drone"][i]["battery_left_j"] >= -1e-9
    assert f["drones_out_of_battery"]
    assert f["sensors_remaining"] == int((~result.localized).sum()) > 0
    assert len(f["remaining_ids"]) == f["sensors_remaining"]


def test_an_ample_battery_changes_only_the_flight_home():
    clean = run_mission(SMALL, get_planner("ssedmag"), seed=8)
    home = run_mission(replace(SMALL, battery_j=1e6), get_planner("ssedmag"), seed=8)
    last = clean.trace[-1]
    start = clean.trace[0]
    leg = math.hypot(last.x - start.x, last.y - start.y)
    assert home.trace[:len(clean.trace)] == clean.trace
    assert home.path_length_m == pytest.approx(clean.path_length_m + leg)
    assert home.localized_ratio == clean.localized_ratio == 1.0


# --- the conformance check still passes -------------------------------------------------


@pytest.mark.parametrize("name", ["ssedmag-reduced-balanced", "dreams"])
def test_check_planner_passes_with_faults(name):
    scenario = replace(SMALL, drones=3, beacon_loss=0.2, dead_sensors=0.05,
                       drone_failure=(1, 40.0), battery_j=70.0)
    check_planner(get_planner(name), scenario=scenario, seeds=(0,))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["sedmag", "ssedmag", "ssedmag-reduced", "zcurve", "scan"])
def test_check_planner_passes_with_faults_slow(name):
    scenario = replace(SMALL, drones=2, beacon_loss=0.3, dead_sensors=0.1,
                       drone_failure=(0, 20.0), battery_j=50.0)
    check_planner(get_planner(name), scenario=scenario, seeds=(0, 1))


@pytest.mark.slow
@pytest.mark.parametrize("name", [*SEDMAG_VARIANTS, "dreams"])
def test_faults_over_more_seeds(name):
    for seed in range(10, 15):
        assert _metrics(replace(FIELD, beacon_loss=0.3), name, seed)["failure_ratio"] == 0
        assert _metrics(replace(FIELD, drones=6, drone_failure=(0, 60.0)), name,
                        seed)["failure_ratio"] == 0
        if name != "dreams":
            m = _metrics(replace(FIELD, dead_sensors=0.05), name, seed)
            assert m["faults"]["live_components"] > 1 or m["failure_ratio"] == 0


# --- bad values -------------------------------------------------------------------------


_BAD_FAULTS = [
    (["--beacon-loss", "1"], "--beacon-loss 1: must be in [0, 1)"),
    (["--beacon-loss", "-0.1"], "--beacon-loss -0.1"),
    (["--beacon-loss", "nan"], "--beacon-loss nan"),
    (["--dead-sensors", "1"], "--dead-sensors 1: must be in [0, 1)"),
    (["--dead-sensors", "-1"], "--dead-sensors -1"),
    (["--drone-failure", "1@5"], "drone 1 is not a drone of this mission"),
    (["--drones", "2", "--drone-failure", "2@5"], "drones are 0..1"),
    (["--drone-failure", "-1@5"], "drone -1 is not a drone"),
    (["--drone-failure", "0@-1"], "must be a finite mission time >= 0 s"),
    (["--drone-failure", "0@1e999"], "must be a finite mission time"),
    (["--drone-failure", "0@"], "expected I@T"),
    (["--drone-failure", "x@5"], "expected I@T"),
    (["--drone-failure", "0-60"], "expected I@T"),
    (["--battery-j", "0"], "--battery-j 0: must be a finite energy > 0 J"),
    (["--battery-j", "-3"], "--battery-j -3"),
    (["--battery-j", "inf"], "--battery-j inf"),
    (["--battery-j", "10", "--energy-model", "rotary-wing"], "paper's energy model"),
]


@pytest.mark.parametrize("command,args,message", [
    (command, args, message) for command in ("run", "sweep") for args, message in _BAD_FAULTS
    if command == "run" or "--energy-model" not in args])  # sweep has no --energy-model
def test_bad_fault_values_give_one_clear_line(tmp_path, command, args, message):
    out = tmp_path / "m.json"
    extra = ["--json", str(out)] if command == "run" else ["--seeds", "1", "--quiet"]
    before = set()
    code, _, err = run_in_process([command, "--sensors", "20", "--region-size", "30",
                                   *args, *extra], tmp_path)
    assert_refused(code, err, before, tmp_path, message)


@pytest.mark.parametrize("kwargs,error", [
    ({"beacon_loss": 1.0}, ConfigError), ({"beacon_loss": -0.5}, ConfigError),
    ({"beacon_loss": math.nan}, ConfigError), ({"beacon_loss": "0.3"}, ConfigTypeError),
    ({"dead_sensors": 1.0}, ConfigError), ({"dead_sensors": -0.1}, ConfigError),
    ({"drone_failure": (1, 5.0)}, ConfigError), ({"drone_failure": (0, -1.0)}, ConfigError),
    ({"drone_failure": (0, math.inf)}, ConfigError), ({"drone_failure": "0@5"}, ConfigTypeError),
    ({"drone_failure": (0.5, 5.0)}, ConfigTypeError), ({"battery_j": 0.0}, ConfigError),
    ({"battery_j": -1.0}, ConfigError), ({"battery_j": math.inf}, ConfigError),
    ({"battery_j": 5.0, "drone": DroneConfig(energy_model="rotary-wing")}, ConfigError),
])
def test_bad_fault_values_raise_the_packages_errors(kwargs, error):
    with pytest.raises(error):
        Scenario(sensors=20, **kwargs)


def test_drone_failure_text_and_study_keys():
    assert parse_drone_failure("0@60") == (0, 60.0)
    assert parse_drone_failure(" 3 @ 1.5e1 ") == (3, 15.0)
    with pytest.raises(ConfigError, match="expected I@T"):
        parse_drone_failure("0@60s")
    sc = build_scenario({"drones": 2, "beacon_loss": 0.3, "dead_sensors": 0.05,
                         "drone_failure": "1@60", "battery_j": 500})
    assert (sc.beacon_loss, sc.dead_sensors, sc.drone_failure, sc.battery_j) == (
        0.3, 0.05, (1, 60.0), 500.0)
    with pytest.raises(ConfigError, match="drone_failure"):
        build_scenario({"drone_failure": "1@60"})  # one drone: no drone 1


def test_sedmag_searches_its_root_again_when_lost_replies_defeat_the_first_search():
    """Seed 1014 at P = 0.3 (a held-out field, found by docs/faults.md's table): the
    root's WSA search fails, and without a believed root no neighbour can be searched;
    with one try only, 5 sensors stayed unlocalized and the RMSE was 17.7 m."""
    m = _metrics(Scenario(sensors=240, beacon_loss=0.3), "sedmag", 1014)
    assert m["faults"]["live_components"] == 1
    assert m["faults"]["sensors_remaining"] == 0
    assert m["rmse_m"] < 0.5


# --- several drone failures (issue 20): one per drone, through to the fault model -----

def test_two_drone_failures_both_happen():
    """``--drone-failure 0@30 --drone-failure 1@30``: the last one used to win."""
    sc = Scenario(sensors=60, region=((0, 0), (60, 0), (60, 60), (0, 60)), drones=4,
                  drone_failure=[(1, 30.0), (0, 30.0)])
    assert sc.drone_failure == ((0, 30.0), (1, 30.0)) and sc.drone_failures == {0: 30.0,
                                                                                 1: 30.0}
    for name in ("ssedmag", "sedmag", "ssedmag-reduced"):
        r = run_mission(sc, get_planner(name), seed=2)
        m = r.metrics()
        assert m["faults"]["drones_failed"] == [0, 1], name
        assert m["faults"]["drone_failure"] == [[0, 30.0], [1, 30.0]]
        assert [d["ended"] for d in m["faults"]["per_drone"]][:2] == ["failed", "failed"]
        assert all(d["ended_at_s"] <= 30.0 + 1e-9 for d in m["faults"]["per_drone"][:2])
        assert m["faults"]["sensors_remaining"] == 0, name  # the two others take over
        check_result(r, sc)


def test_several_failures_at_different_times_and_a_waiting_drone():
    sc = Scenario(sensors=60, region=((0, 0), (60, 0), (60, 60), (0, 60)), drones=3,
                  drone_failure=((2, 0.0), (0, 45.0)))
    m = run_mission(sc, get_planner("ssedmag"), seed=4).metrics()
    ends = {i: d["ended_at_s"] for i, d in enumerate(m["faults"]["per_drone"])
            if d["ended"] == "failed"}
    assert set(ends) == {0, 2} and ends[2] == 0.0 and ends[0] <= 45.0


def test_one_failure_given_as_a_list_is_the_single_failure_and_unchanged():
    """Single-failure missions are unchanged: the numbers of main (re-pinned when issue
    25's consistency test of the sensors' fixes changed every mission's results, and
    again when its precision limit became r / 7.43)."""
    one = Scenario(sensors=120, drones=4, drone_failure=(1, 40.0))
    assert Scenario(sensors=120, drones=4, drone_failure=[(1, 40.0)]) == one
    want = {"ssedmag": (1669.4540646041778, 487.67922196387286, 171),
            "sedmag": (1834.9349727251729, 452.1154514300851, 251),
            "ssedmag-reduced": (1138.9565407334426, 320.7370085587846, 121)}
    for name, (length, latency, beacons) in want.items():
        m = run_mission(one, get_planner(name), seed=3).metrics()
        assert m["faults"]["drone_failure"] == [1, 40.0]
        assert m["failure_ratio"] == 0.0 and m["faults"]["drones_failed"] == [1]
        assert math.isclose(m["path_length_m"], length, rel_tol=1e-9), name
        assert math.isclose(m["latency_s"], latency, rel_tol=1e-9), name
        assert m["beacon_points"] == beacons


@pytest.mark.parametrize(("value", "error", "match"), [
    ([(0, 30.0), (0, 40.0)], ConfigError, "drone 0 fails twice"),
    ([(0, 30.0), (4, 40.0)], ConfigError, "drone 4: not a drone"),
    ([(0, 30.0), "1@30"], ConfigTypeError, "must be a pair"),
])
def test_bad_failure_lists_are_refused(value, error, match):
    with pytest.raises(error, match=match):
        Scenario(sensors=20, drones=4, drone_failure=value)


def test_the_cli_takes_one_failure_per_drone(tmp_path):
    code, _, err = run_in_process(["run", "--planner", "ssedmag", "--sensors", "60",
                                   "--region-size", "60", "--drones", "4", "--drone-failure",
                                   "0@30", "--drone-failure", "1@30", "--json", "m.json",
                                   "--quiet"], tmp_path)
    assert code == 0, err
    faults = json.loads((tmp_path / "m.json").read_text())["faults"]
    assert faults["drones_failed"] == [0, 1] and faults["drone_failure"] == [[0, 30.0],
                                                                             [1, 30.0]]
    (tmp_path / "m.json").unlink()
    for args, message in (
            (["--drone-failure", "0@30", "--drone-failure", "0@40"],
             "--drone-failure 0@30 and --drone-failure 0@40: drone 0 fails twice; give one "
             "failure per drone"),
            (["--drone-failure", "0@30", "--drone-failure", "7@40"],
             "--drone-failure 7@40: drone 7 is not a drone of this mission")):
        for command in (["run"], ["sweep", "--seeds", "1"]):
            code, _, err = run_in_process([*command, "--sensors", "60", "--drones", "4",
                                           *args, "--quiet"], tmp_path)
            assert_refused(code, err, set(), tmp_path, message)
            assert code == 2


def test_a_study_and_a_sweep_take_several_failures(tmp_path):
    from sedmag.study import load_study, run_study

    sc = build_scenario({"drones": 4, "drone_failure": ["1@30", "0@30"]})
    assert sc.drone_failure == ((0, 30.0), (1, 30.0))
    with pytest.raises(ConfigError, match="fails twice"):
        build_scenario({"drones": 4, "drone_failure": ["1@30", "1@40"]})
    f = tmp_path / "f.toml"
    f.write_text('[study]\nname = "f"\nseeds = 1\n[scenario]\nsensors = 30\nregion_size = 40\n'
                 'drones = 3\ndrone_failure = ["0@20", "2@20"]\n[[series]]\nplanner = '
                 '"ssedmag"\n')
    rows = run_study(load_study(str(f)), tmp_path / "s", workers=1, progress=False).rows
    assert rows[0]["drones_lost"] == 2
    assert json.loads(rows[0]["faults"])["drone_failure"] == [[0, 20.0], [2, 20.0]]
    code, out, err = run_in_process(["sweep", "--planner", "ssedmag", "--sensors", "30",
                                     "--region-size", "40", "--drones", "3", "--seeds", "1",
                                     "--drone-failure", "0@20", "--drone-failure", "2@20",
                                     "--rows", "r.jsonl", "--workers", "1", "--quiet"],
                                    tmp_path)
    assert code == 0, err
    swept = [json.loads(line) for line in (tmp_path / "r.jsonl").read_text().splitlines()]
    assert swept[0]["drones_lost"] == 2
