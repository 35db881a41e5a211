"""Tests written for mutants of the issue-25 modules that survived the sampled mutation run
(docs/mutation.md: sectors, balancing, energy, validation, faults, the study's aggregate /
claims / figures, io). Behaviour with reference values, each checked to fail on its mutant
(``MUTANT_UNDER_TEST=<name> PYTHONPATH=mutants/src``) and to pass on the code."""

from __future__ import annotations

import numpy as np
import pytest

from sedmag import Scenario
from sedmag.core.errors import ConfigError
from sedmag.world.faults import draw_faults, faults_enabled, parse_drone_failure


def test_drone_failure_text_reference_values():
    assert parse_drone_failure("2@60") == (2, 60.0)
    assert parse_drone_failure(" 0 @ 1.5e1 ") == (0, 15.0)
    assert parse_drone_failure("+3@.5") == (3, 0.5)
    with pytest.raises(ConfigError, match=r"^--drone-failure '-1@3': drone -1 is not a drone"):
        parse_drone_failure("-1@3")
    with pytest.raises(ConfigError, match=r"^--fail '1@-2': the time -2 s must be a finite"):
        parse_drone_failure("1@-2", option="--fail")
    with pytest.raises(ConfigError, match=r"^--drone-failure '1@': expected I@T"):
        parse_drone_failure("1@")


def test_any_single_fault_turns_the_faults_on():
    assert not faults_enabled(Scenario())
    for kwargs in ({"beacon_loss": 0.1}, {"dead_sensors": 0.1}, {"battery_j": 100.0},
                   {"drone_failure": (0, 10.0)}):
        assert faults_enabled(Scenario(**kwargs)), kwargs


def test_dead_sensors_are_round_f_n_and_one_sensor_always_lives():
    seq = np.random.SeedSequence(7)
    assert int(draw_faults(Scenario(dead_sensors=0.25), 10, seq).dead.sum()) == 2  # 2.5 -> 2
    assert int(draw_faults(Scenario(dead_sensors=0.35), 10, seq).dead.sum()) == 4  # 3.5 -> 4
    assert int(draw_faults(Scenario(dead_sensors=0.99), 10, seq).dead.sum()) == 9  # not 10
    assert int(draw_faults(Scenario(), 10, seq).dead.sum()) == 0
    a = draw_faults(Scenario(dead_sensors=0.5), 40, np.random.SeedSequence(3)).dead
    b = draw_faults(Scenario(dead_sensors=0.5), 40, np.random.SeedSequence(3)).dead
    assert a.tolist() == b.tolist()  # a pure function of the seed


def test_lost_receptions_are_counted_per_sensor_and_dead_sensors_never_hear():
    state = draw_faults(Scenario(beacon_loss=0.5, dead_sensors=0.25), 8,
                        np.random.SeedSequence(1))
    dead = state.dead.copy()
    kept_total = 0
    for _ in range(200):
        hearers = np.arange(8)
        keep = state.filter_hearers(hearers)
        assert not keep[dead].any()
        kept_total += int(keep.sum())
    live = int((~dead).sum())
    assert state.receptions_lost + kept_total == 200 * live  # every live reception drawn once
    assert int(state.lost_per_sensor.sum()) == state.receptions_lost
    assert state.lost_per_sensor[dead].tolist() == [0] * int(dead.sum())
    assert 0.4 < state.receptions_lost / (200 * live) < 0.6
    quiet = draw_faults(Scenario(dead_sensors=0.25), 8, np.random.SeedSequence(1))
    before = quiet.loss_rng.bit_generator.state
    assert quiet.filter_hearers(np.array([0, 3, 5])).tolist() == \
        (~quiet.dead[[0, 3, 5]]).tolist()
    assert quiet.loss_rng.bit_generator.state == before  # no loss: no draw
    assert quiet.receptions_lost == 0


def _line(n: int, step: float = 1.0):
    from scipy.sparse import csr_matrix

    i = np.arange(n - 1)
    w = np.full(n - 1, step)
    return csr_matrix((np.concatenate([w, w]), (np.concatenate([i, i + 1]),
                                                np.concatenate([i + 1, i]))), shape=(n, n))


def test_the_balancing_predictors_reference_values():
    from sedmag.planners.balancing import _density, _greedy_path_m, predict_cell_time
    from sedmag.planning.analysis import expected_path_per_target

    r = 12.59
    line = _line(4)
    # degrees 1, 2, 2, 1: mean 1.5 -> (1 + 1.5) / (pi r^2)
    assert _density(line, r) == pytest.approx(2.5 / (np.pi * r * r), rel=1e-12)
    # from the middle (1): 0 (1 m), then 2 (2 m), then 3 (1 m): 4 m
    assert _greedy_path_m(line, 1) == pytest.approx(4.0)
    assert _greedy_path_m(line, 0) == pytest.approx(3.0)
    assert _greedy_path_m(_line(1), 0) == 0.0
    members = np.arange(4)
    delta = 2.5 / (np.pi * r * r)
    assert predict_cell_time(line, members, 0, predictor="paper", range_m=r, speed_mps=2.0) \
        == pytest.approx(4 * expected_path_per_target(delta, r, 4) / 2.0, rel=1e-12)
    search = expected_path_per_target(delta, r, 4, hop_m=0.0)
    assert predict_cell_time(line, members, 1, predictor="tour", range_m=r, speed_mps=4.0) \
        == pytest.approx((4.0 + 4 * search) / 4.0, rel=1e-12)
    assert predict_cell_time(line, np.zeros(0, dtype=int), 0, predictor="tour", range_m=r,
                             speed_mps=2.0) == 0.0
    with pytest.raises(ValueError, match="predictor='fast' is unknown; use one of paper, tour"):
        predict_cell_time(line, members, 0, predictor="fast", range_m=r, speed_mps=2.0)


@pytest.mark.parametrize("predictor", ["paper", "tour"])
def test_balancing_a_line_ends_in_the_middle_moving_the_farthest_target_first(predictor):
    """Ten sensors on a line, drone 0 rooted at 0 holding 0-7, drone 1 rooted at 9 holding
    8-9: the boundary moves 7, 6, 5 to drone 1, one at a time, until the halves are equal
    (equal predicted times: the tie stops it)."""
    from sedmag.planners.balancing import balance_cells, predict_cell_time

    links = _line(10)
    owner = np.array([0] * 8 + [1] * 2)
    kw = {"predictor": predictor, "range_m": 12.59, "speed_mps": 2.0}
    new, facts = balance_cells(links, owner, [0, 9], np.ones(10, dtype=bool), **kw)
    assert new.tolist() == [0] * 5 + [1] * 5
    assert owner.tolist() == [0] * 8 + [1] * 2  # the input is not changed
    assert facts["moves"] == [[7, 0, 1], [6, 0, 1], [5, 0, 1]]
    assert facts["helpless"] == [] and facts["predictor"] == predictor
    first = [round(predict_cell_time(links, np.arange(8), 0, **kw), 6),
             round(predict_cell_time(links, np.arange(8, 10), 9, **kw), 6)]
    assert facts["predicted_s_initial"] == first
    half = round(predict_cell_time(links, np.arange(5), 0, **kw), 6)
    assert facts["predicted_s"] == [half, half]
    one, facts = balance_cells(links, owner, [0, 9], np.ones(10, dtype=bool), max_moves=1,
                               **kw)
    assert one.tolist() == [0] * 7 + [1] * 3 and facts["moves"] == [[7, 0, 1]]


def test_an_end_cell_that_cannot_help_is_reported_helpless():
    """0-1-2 on a line: drone 0 holds {0, 1} (root 0), drone 1 holds {2}. Moving 1 only
    swaps the two cells' loads, so the bottleneck does not fall: nothing moves."""
    from sedmag.planners.balancing import balance_cells

    owner = np.array([0, 0, 1])
    new, facts = balance_cells(_line(3), owner, [0, 2], np.ones(3, dtype=bool),
                               predictor="tour", range_m=12.59, speed_mps=2.0)
    assert new.tolist() == [0, 0, 1]
    assert facts["moves"] == [] and facts["helpless"] == [[0, 1]]
    # a drone without a root takes no part, and one live drone has nobody to balance with
    new, facts = balance_cells(_line(3), np.array([0, 0, 0]), [0, None],
                               np.ones(3, dtype=bool), predictor="tour", range_m=12.59,
                               speed_mps=2.0)
    assert new.tolist() == [0, 0, 0] and facts["moves"] == []
    assert facts["predicted_s"][1] == 0.0


def test_balancing_tries_the_fastest_neighbour_first():
    """A line of 12: drone 0 holds 0-2 (root 0), drone 1 holds 3-10 (root 6, the slowest),
    drone 2 holds 11 (root 11, the fastest). Both neighbours could help; the first move goes
    to the fastest one, drone 2."""
    from sedmag.planners.balancing import balance_cells

    owner = np.array([0] * 3 + [1] * 8 + [2])
    _, facts = balance_cells(_line(12), owner, [0, 6, 11], np.ones(12, dtype=bool),
                             predictor="tour", range_m=12.59, speed_mps=2.0)
    assert facts["predicted_s_initial"][2] < facts["predicted_s_initial"][0] < \
        facts["predicted_s_initial"][1]
    assert facts["moves"][0] == [10, 1, 2]


# --- energy, faults, aggregate -------------------------------------------------------------

def test_two_points_make_one_leg_and_bad_rotary_inputs_say_what_is_wrong():
    from sedmag.core.config import RotaryWing
    from sedmag.physics.energy import leg_lengths, rotary_wing_energy_j

    assert leg_lengths(np.array([[0, 0], [3, 4]])).tolist() == [5.0]
    with pytest.raises(ValueError, match=r"^speed must be > 0, hover time and beacons >= 0$"):
        rotary_wing_energy_j([1.0], 1, speed_mps=-1.0, hover_s=0.0, model=RotaryWing())


def test_a_failure_at_time_zero_is_a_failure_at_take_off():
    assert parse_drone_failure("1@0") == (1, 0.0)
    assert parse_drone_failure("0@0.0") == (0, 0.0)


def test_group_rows_groups_by_the_key_values_in_order_of_first_appearance():
    from sedmag.study.aggregate import group_rows

    rows = [{"a": 1, "b": "x", "i": 0}, {"a": 2, "b": "x", "i": 1},
            {"a": 1, "b": "x", "i": 2}, {"a": 1, "b": "y", "i": 3}]
    groups = group_rows(rows, ["a", "b"])
    assert list(groups) == [(1, "x"), (2, "x"), (1, "y")]
    assert [[r["i"] for r in g] for g in groups.values()] == [[0, 2], [1], [3]]
    assert list(group_rows(rows, [])) == [()]


# --- sectors --------------------------------------------------------------------------------

def test_a_drone_whose_repliers_are_all_taken_gets_no_root():
    from sedmag.planners.sectors import allocate_roots

    eligible = np.ones(3, dtype=bool)
    contacts = [(np.array([1, 2]), np.array([1.0, 2.0])), (np.array([1]), np.array([0.5])),
                (np.array([], dtype=np.int64), np.array([]))]
    assert allocate_roots(contacts, eligible) == [1, None, None]


def test_a_stray_part_of_a_later_drone_is_repaired_when_the_first_cells_are_fine():
    """Drone 0's cell {0} is whole; drone 1's cell {1, 3} is cut in two (3 is not linked to
    1): 3 joins drone 2's cell {2}, its only neighbour."""
    from scipy.sparse import csr_matrix

    from sedmag.planners.sectors import repair_cells

    i, j = [0, 1, 2], [1, 2, 3]
    links = csr_matrix(([1.0] * 6, (i + j, j + i)), shape=(4, 4))
    fixed, moved = repair_cells(links, np.array([0, 1, 2, 1]), [0, 1, 2],
                                np.ones(4, dtype=bool))
    assert fixed.tolist() == [0, 1, 2, 2] and moved == 1


def test_the_split_reports_a_cell_size_for_every_drone_even_an_empty_last_one():
    from scipy.sparse import csr_matrix

    from sedmag.planners.sectors import split_sensors

    links = csr_matrix(([1.0, 1.0], ([0, 1], [1, 0])), shape=(2, 2))
    split = split_sensors(links, [(np.array([0]), np.array([1.0])), None, None],
                          np.ones(2, dtype=bool))
    assert split.roots == (0, None, None)
    assert split.facts["cells"] == [2, 0, 0] and split.facts["cells_initial"] == [2, 0, 0]


# --- validation -----------------------------------------------------------------------------

def test_intervals_describe_themselves_in_words():
    from sedmag.core.validation import Interval, OneOf

    assert Interval(0, None, closed="neither", unit="m").describe() == "> 0 m"
    assert Interval(0, None, unit="J").describe() == ">= 0 J"
    assert Interval(None, 5).describe() == "<= 5"
    assert Interval(None, 5, closed="left").describe() == "< 5"
    assert Interval(1, 1000).describe() == "in [1, 1000]"
    assert Interval(0, 1, closed="left").describe() == "in [0, 1)"
    assert Interval(0, 1.5, closed="right", unit="s").describe() == "in (0, 1.5] s"
    assert Interval(0.25, 2e20, closed="neither").describe() == "in (0.25, 2e+20)"
    assert Interval().describe() == "a finite number"
    assert OneOf(("a", "b")).describe() == "one of 'a', 'b'"
    assert Interval(0, 1, closed="neither").allows(0.5)
    assert not any(Interval(0, 1, closed="neither").allows(v) for v in (0, 1, -1, 2))
    assert all(Interval(0, 1).allows(v) for v in (0, 1))


def test_polygon_area_reference_values():
    from sedmag.core.config import polygon_area

    assert polygon_area(((0, 0), (4, 0), (0, 3))) == pytest.approx(6.0)
    assert polygon_area(((10, 10), (20, 10), (20, 20), (10, 20))) == pytest.approx(100.0)
    assert polygon_area(((10, 10), (10, 20), (20, 20), (20, 10))) == pytest.approx(100.0)


def test_rotary_wing_takes_zero_where_zero_is_physical():
    from sedmag.core.config import RotaryWing

    zero = RotaryWing(blade_profile_w=0.0, induced_w=0.0, fuselage_drag_ratio=0.0,
                      air_density_kg_m3=0.0, rotor_solidity=0.0, rotor_disc_area_m2=0.0)
    assert zero.hover_power_w == 0.0
    for name in ("tip_speed_mps", "induced_velocity_mps", "weight_n", "accel_mps2"):
        with pytest.raises(ConfigError, match=name):
            RotaryWing(**{name: 0.0})


def test_scenario_rules_between_fields_say_what_is_wrong():
    from sedmag.core.config import DroneConfig

    with pytest.raises(ConfigError, match=r"battery_j=100.0 J needs the paper's energy model"):
        Scenario(battery_j=100.0, drone=DroneConfig(energy_model="rotary-wing"))
    scenario = Scenario(region=[[0, 0], [30, 0], [30, 30]], sensors=10)
    assert scenario.region == ((0.0, 0.0), (30.0, 0.0), (30.0, 30.0))
    assert Scenario(origin=(-90, 180)).origin == (-90, 180)
    for bad in ((0.0, 180.5), (0.0, -180.5), (90.5, 0.0), (-90.5, 0.0)):
        with pytest.raises(ConfigError, match="must be \\(lat, lon\\) in degrees"):
            Scenario(origin=bad)


def test_the_split_takes_any_boolean_like_eligible_mask():
    from scipy.sparse import csr_matrix

    from sedmag.planners.sectors import split_sensors

    i, j = [0, 1, 2, 3], [1, 2, 3, 4]
    links = csr_matrix(([1.0] * 8, (i + j, j + i)), shape=(5, 5))
    contacts = [(np.array([0]), np.array([1.0])), (np.array([4]), np.array([1.0]))]
    as_bool = split_sensors(links, contacts, np.array([True, True, False, True, True]))
    as_int = split_sensors(links, contacts, [1, 1, 0, 1, 1])
    assert as_int.owner.tolist() == as_bool.owner.tolist() == [0, 0, 0, 1, 1]
    assert as_int.facts["cells"] == as_bool.facts["cells"] == [2, 2]


def test_a_replacement_coordinator_balances_as_the_lost_one_would_have():
    """Drone 0 fails at take-off; the others compute the split themselves, with the
    planner's balancing: on this field it evens the two cells out (unbalanced: 16 and 74
    sensors)."""
    from sedmag import get_planner, run_mission

    region = ((0.0, 0.0), (80.0, 0.0), (80.0, 80.0), (0.0, 80.0))
    scenario = Scenario(sensors=90, region=region, drones=3, drone_failure=(0, 0.0))

    def assigned(name):
        r = run_mission(scenario, get_planner(name), seed=0)
        return [d.get("sensors_assigned") for d in r.planner_info["drones"]]

    plain, balanced = assigned("ssedmag-reduced"), assigned("ssedmag-reduced-balanced")
    assert plain == [None, 16, 74]
    assert sum(balanced[1:]) == 90 and max(balanced[1:]) < 74


def test_leg_lengths_of_narrow_integer_coordinates_do_not_wrap_around():
    from sedmag.physics.energy import leg_lengths

    xy = np.array([[-30000, 0], [30000, 0]], dtype=np.int16)
    assert leg_lengths(xy).tolist() == [60000.0]


# --- study claims and figures --------------------------------------------------------------

def _claim_points(by_series: dict[str, dict[float, list[float]]], y: str = "latency_s"):
    from sedmag.study.aggregate import figure_points
    from sedmag.study.spec import FigureSpec

    rows = [{"series": s, "seed": seed, "density_per_m2": x, "sensors": 100,
             "unlocalized": 0, y: v}
            for s, by_x in by_series.items() for x, vs in by_x.items()
            for seed, v in enumerate(vs)]
    return figure_points(rows, FigureSpec("f", "f", "density_per_m2", y,
                                          tuple(by_series), "f.png"))


def test_a_claim_check_table_is_checked_key_by_key():
    from sedmag.study.claims import check_claim_spec

    labels = ["A", "B"]
    check_claim_spec({"kind": "at_most", "series": ["A"], "value": 1.0}, labels, "w")
    check_claim_spec({"kind": "below", "series": ["A"], "than": "B"}, labels, "w")
    for check, message in [
            ([], "w check: expected a table"),
            ({"kind": "most"}, "w check kind: 'most' is not one of "),
            ({"kind": "at_most", "series": ["A"], "value": 1, "low": 0},
             "w check low: not a key of kind 'at_most'"),
            ({"kind": "at_most", "series": ["A"]}, "w check value: missing"),
            ({"kind": "at_most", "series": ["C"], "value": 1},
             "w check series: ['C'] must list series labels"),
            ({"kind": "below", "series": ["A"], "than": "C"},
             "w check than: 'C' is not a series label"),
            ({"kind": "at_most", "series": ["A"], "value": True}, "w check value: expected"),
            ({"kind": "at_most", "series": ["A"], "value": 1, "tolerance": -1},
             "w check tolerance: expected a number >= 0")]:
        with pytest.raises(ConfigError) as err:
            check_claim_spec(check, labels, "w")
        assert str(err.value).startswith(message), (check, str(err.value))


def test_a_verdict_names_up_to_three_points_and_counts_the_rest():
    from sedmag.study.claims import evaluate_claim

    values = [10.0 + 0.1 * k for k in range(12)]
    points = _claim_points({"A": {x: values for x in (1.0, 2.0, 3.0, 4.0, 5.0)}})
    check = {"kind": "at_most", "series": ["A"], "value": 5.0}
    verdict = evaluate_claim("c", check, points, "d").verdict
    assert verdict.startswith("differs: A at d = 1 is ")
    assert verdict.endswith(", outside <= 5 (and 2 more)")
    assert verdict.count("A at d = ") == 3
    points = _claim_points({"A": {1.0: values}})
    one = evaluate_claim("c", check, points, "d").verdict
    assert one.startswith("differs: A at d = 1 is 10.55 [") and one.endswith(", outside <= 5")


def test_a_relative_claim_verdict_is_the_same_every_time():
    """The paired relative interval is a seeded bootstrap: one report, one set of
    numbers."""
    from sedmag.study.claims import evaluate_claim
    from sedmag.study.stats import BOOTSTRAP_SEED, relative_interval

    rng = np.random.default_rng(5)
    base = list(100 + 20 * rng.random(15))
    cut = [b * (0.8 + 0.2 * rng.random()) for b in base]
    points = _claim_points({"A": {1.0: cut}, "B": {1.0: base}})
    check = {"kind": "relative_below", "series": ["A"], "than": "B", "low": 0.0,
             "high": 0.1}
    verdict = evaluate_claim("c", check, points, "d").verdict
    r = relative_interval(dict(enumerate(cut)), dict(enumerate(base)),
                          np.random.default_rng(BOOTSTRAP_SEED))
    assert f"[{-r.high:.4g}, {-r.low:.4g}]" in verdict


def test_a_paired_ratio_claim_compares_percent_values():
    from sedmag.study.aggregate import figure_points
    from sedmag.study.claims import evaluate_claim
    from sedmag.study.spec import FigureSpec

    rows = []
    for seed in range(12):
        rows.append({"series": "A", "seed": seed, "density_per_m2": 1.0, "sensors": 100,
                     "unlocalized": 1, "failure_ratio": 0.01})
        rows.append({"series": "B", "seed": seed, "density_per_m2": 1.0, "sensors": 100,
                     "unlocalized": 3 + seed % 2, "failure_ratio": (3 + seed % 2) / 100})
    points = figure_points(rows, FigureSpec("f", "f", "density_per_m2", "failure_ratio",
                                            ("A", "B"), "f.png"))
    check = {"kind": "below", "series": ["A"], "than": "B"}
    result = evaluate_claim("c", check, points, "d", percent=True)
    assert result.verdict == "holds"
    assert result.ours == "A relative to B: -71.4 % to -71.4 %"


def _figure(paper=()):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sedmag.study.figures import plot_points

    points = _claim_points({"A": {1.0: [1.0, 2.0, 3.0], 2.0: [2.0, 4.0, 6.0]}}, "rmse_m")
    fig, ax = plt.subplots()
    plot_points(points, "density_per_m2", "rmse_m", ax, legend=False, paper=paper)
    return fig, ax, points


def test_error_bars_span_the_interval_in_the_plotted_unit():
    import matplotlib.pyplot as plt

    from sedmag.study.aggregate import figure_points
    from sedmag.study.figures import plot_points
    from sedmag.study.spec import FigureSpec

    rows = [{"series": "A", "seed": s, "density_per_m2": 1.0, "sensors": 10,
             "unlocalized": u, "failure_ratio": u / 10} for s, u in enumerate([1, 2, 0, 1])]
    points = figure_points(rows, FigureSpec("f", "f", "density_per_m2", "failure_ratio",
                                            ("A",), "f.png"))
    iv = points["A"][0].interval
    fig, ax = plt.subplots()
    plot_points(points, "density_per_m2", "failure_ratio", ax, legend=False)
    bars = ax.containers[0].lines[2][0].get_segments()[0]
    assert [bars[0][1], bars[1][1]] == pytest.approx([100 * iv.low, 100 * iv.high])
    caps = ax.containers[0].lines[1]
    assert len(caps) == 2 and caps[0].get_markersize() == pytest.approx(5.0)  # 2.5 pt caps
    plt.close(fig)


def test_the_papers_single_value_is_a_thin_dashed_line():
    import matplotlib.pyplot as plt

    from sedmag.study.claims import PaperBand

    band = PaperBand("paper: at most 2", ("A",), (1.0, 2.0), (2.0, 2.0), (2.0, 2.0))
    fig, ax, _ = _figure(paper=[band])
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "paper: at most 2")
    assert line.get_linewidth() == 1.0
    assert line._unscaled_dash_pattern == (0, (4, 2))  # 4 pt on, 2 pt off
    assert line.get_ydata().tolist() == [2.0, 2.0]
    plt.close(fig)


@pytest.mark.parametrize(("name", "stamp"), [("f.png", b"Software"),
                                             ("f.pdf", b"/CreationDate"),
                                             ("f.svg", b"<dc:date>")])
def test_figure_files_hold_the_data_and_no_timestamp(name, stamp):
    from sedmag.study.claims import PaperBand
    from sedmag.study.figures import figure_bytes

    points = _claim_points({"sedmag": {1.0: [1.0, 2.0, 3.0], 2.0: [2.0, 4.0, 6.0]}})
    band = PaperBand("paper: at most 5", ("sedmag",), (1.0, 2.0), (5.0, 5.0), (5.0, 5.0))
    data = figure_bytes(points, "density_per_m2", "latency_s", name, paper=[band])
    assert stamp not in data
    if name.endswith(".svg"):
        text = data.decode()
        for words in ("sedmag", "paper: at most 5", "localization latency (s)",
                      "sensor density"):
            assert words in text, words


# --- io ------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def geo_mission():
    from sedmag import get_planner, run_mission

    region = ((-30.0, -30.0), (30.0, -30.0), (30.0, 30.0), (-30.0, 30.0))
    return run_mission(Scenario(sensors=30, region=region, origin=(52.2053, 0.1218)),
                       get_planner("sedmag"), seed=1)


def test_the_path_geojson_says_who_flew_it_and_numbers_each_beacon(geo_mission):
    import json

    from sedmag.field.frame import LocalFrame
    from sedmag.io.geo import path_geojson

    doc = json.loads(path_geojson(geo_mission, LocalFrame(52.2053, 0.1218)))
    assert doc["properties"] == {"origin_lat": 52.2053, "origin_lon": 0.1218,
                                 "planner": "sedmag", "seed": 1}
    points = [f for f in doc["features"] if f["geometry"]["type"] == "Point"]
    assert len(points) == geo_mission.beacon_points
    assert [f["properties"]["order"] for f in points] == list(range(1, len(points) + 1))
    assert all(f["properties"]["drone"] == 0 for f in points)


def test_the_kml_path_is_drawn_in_the_path_colour(geo_mission):
    from sedmag.field.frame import LocalFrame
    from sedmag.io.flight import kml_text

    text = kml_text(geo_mission, LocalFrame(52.2053, 0.1218))
    assert "<kml:color>ffb47700</kml:color>" in text or "<color>ffb47700</color>" in text


def test_the_repair_counts_every_part_it_moves():
    """0-1-2-3-4 on a line, roots 0 (drone 0) and 4 (drone 1); sensor 2 of drone 0 and
    sensor 1 of drone 1 are cut off from their roots: both move (2 to drone 1, then 1,
    tied between the two cells, to the lower drone 0), two sensors in all."""
    from scipy.sparse import csr_matrix

    from sedmag.planners.sectors import repair_cells

    i, j = [0, 1, 2, 3], [1, 2, 3, 4]
    links = csr_matrix(([1.0] * 8, (i + j, j + i)), shape=(5, 5))
    fixed, moved = repair_cells(links, np.array([0, 1, 0, 1, 1]), [0, 4],
                                np.ones(5, dtype=bool))
    assert fixed.tolist() == [0, 0, 1, 1, 1] and moved == 2


def test_drone_0_coordinates_and_reports_the_split():
    from sedmag import get_planner, run_mission

    region = ((0.0, 0.0), (80.0, 0.0), (80.0, 80.0), (0.0, 80.0))
    r = run_mission(Scenario(sensors=90, region=region, drones=2),
                    get_planner("ssedmag-reduced-balanced"), seed=0)
    coordinator, other = r.planner_info["drones"]
    assert "balance_time_s" in coordinator["split"] and "moves" in coordinator["split"]
    assert "split" not in other
