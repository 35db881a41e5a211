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
