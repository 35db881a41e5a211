"""Trilateration on slant ranges and the collinearity test."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.optimize import least_squares

from sedmag.physics.localization import (
    _trilaterate_reference,
    can_localize,
    can_localize_ragged,
    line_spread,
    pad_ragged,
    ragged_offsets,
    trilaterate,
    trilaterate_ragged,
)

coord = st.floats(-50.0, 50.0, allow_nan=False)


def _slant(points, waypoints, h):
    return np.sqrt(((waypoints - points[:, None, :]) ** 2).sum(axis=2) + h * h)


@settings(max_examples=200, deadline=None)
@given(arrays(float, (4, 2), elements=coord), arrays(float, (4, 5, 2), elements=coord),
       st.floats(0.0, 10.0))
def test_exact_ranges_recover_positions_to_a_micrometre(points, waypoints, h):
    mask = np.ones(waypoints.shape[:2], dtype=bool)
    ok = can_localize(waypoints, mask, 3, 0.5)
    est = trilaterate(waypoints, _slant(points, waypoints, h), mask, h)
    assert np.all(np.linalg.norm(est[ok] - points[ok], axis=1) < 1e-6)


def test_ragged_batches_match_one_by_one():
    rng = np.random.default_rng(3)
    counts = np.array([3, 7, 4, 12])
    p = rng.uniform(0, 30, (4, 2))
    w = [p[i] + rng.uniform(-12, 12, (c, 2)) for i, c in enumerate(counts)]
    s = [np.sqrt(((wi - p[i]) ** 2).sum(1) + 1.0) * rng.lognormal(0, 0.1, len(wi))
         for i, wi in enumerate(w)]
    mask, wp, sp = pad_ragged(counts, np.concatenate(w), np.concatenate(s))
    batched = trilaterate(wp, sp, mask, 1.0)
    for i in range(4):
        single = trilaterate(w[i][None], s[i][None], np.ones((1, counts[i]), bool), 1.0)
        assert np.allclose(batched[i], single[0], atol=1e-9)


def test_noisy_solution_is_as_good_as_scipy_least_squares():
    """Same objective (log-range residuals); our batched LM must reach scipy's optimum."""
    rng = np.random.default_rng(0)
    s_count, m, h = 200, 6, 1.0
    p = rng.uniform(0, 100, (s_count, 2))
    w = p[:, None, :] + rng.uniform(-12, 12, (s_count, m, 2))
    noisy = _slant(p, w, h) * 10 ** (-rng.normal(0, np.sqrt(3), (s_count, m)) / 33)
    est = trilaterate(w, noisy, np.ones((s_count, m), bool), h)
    worse = 0
    for i in range(s_count):
        def resid(q, i=i):
            return np.log(np.sqrt(((q - w[i]) ** 2).sum(1) + h * h)) - np.log(noisy[i])
        ref = least_squares(resid, p[i]).x  # scipy started at the truth: a strong reference
        if (resid(est[i]) ** 2).sum() > (resid(ref) ** 2).sum() * 1.01 + 1e-9:
            worse += 1
    assert worse <= 2  # at most 1 % of sensors in a worse local optimum


def test_collinear_waypoints_do_not_localize():
    w = np.array([[[0.0, 0.0], [5.0, 0.0], [10.0, 0.01], [15.0, 0.0]]])
    mask = np.ones((1, 4), bool)
    assert not can_localize(w, mask, 3, 0.05)[0]
    w2 = w.copy()
    w2[0, 2, 1] = 3.0
    assert can_localize(w2, mask, 3, 0.05)[0]


def test_repeated_waypoints_count_once():
    w = np.array([[[0.0, 0.0], [0.0, 0.0], [5.0, 0.0], [0.0, 5.0]]])
    mask = np.ones((1, 4), bool)
    assert can_localize(w, mask, 3, 0.05)[0]
    assert not can_localize(w, mask, 4, 0.05)[0]


def test_masked_entries_are_ignored():
    w = np.array([[[0.0, 0.0], [5.0, 0.0], [0.0, 5.0], [99.0, 99.0]]])
    mask = np.array([[True, True, False, True]])
    assert line_spread(w[:, [0, 1, 3]], mask[:, [0, 1, 3]])[0] == pytest.approx(
        line_spread(w, mask)[0])
    assert not can_localize(w, np.array([[True, True, False, False]]), 3, 0.05)[0]


def test_line_spread_is_rms_distance_from_best_fit_line():
    w = np.array([[[0.0, 1.0], [10.0, -1.0], [20.0, -1.0], [30.0, 1.0]]])
    assert line_spread(w, np.ones((1, 4), bool))[0] == pytest.approx(1.0, rel=0.02)


def test_pad_ragged_layout():
    mask, col = pad_ragged(np.array([2, 0, 3]), np.arange(5.0))
    assert mask.tolist() == [[True, True, False], [False] * 3, [True] * 3]
    assert col.tolist() == [[0, 1, 0], [0, 0, 0], [2, 3, 4]]


def test_empty_batch():
    assert trilaterate(np.zeros((0, 3, 2)), np.zeros((0, 3)), np.zeros((0, 3), bool), 1.0
                       ).shape == (0, 2)


def _mission_beacon_sets(monkeypatch, planner, seed):
    """Every ragged batch the simulator trilaterates in one real mission."""
    import sedmag.world.truth as sim
    from sedmag import Scenario, get_planner, run_mission

    seen = []

    def recording(offsets, w, s, h, *, iterations):
        seen.append((offsets.copy(), w.copy(), s.copy(), h, iterations))
        return trilaterate_ragged(offsets, w, s, h, iterations=iterations)

    monkeypatch.setattr(sim, "trilaterate_ragged", recording)
    run_mission(Scenario(sensors=120), get_planner(planner), seed=seed)
    assert seen, "the mission trilaterated nothing"
    return seen


@pytest.mark.parametrize("planner", ["sedmag", "ssedmag-reduced", "zcurve", "dreams"])
@pytest.mark.parametrize("seed", [0, 5])
def test_compiled_kernel_agrees_with_the_numpy_reference_on_mission_fields(
        monkeypatch, planner, seed):
    """The compiled solver replaced the vectorized numpy one (kept as the reference): on
    the beacon sets of real missions the two agree within 1e-6 m per sensor.

    The reference is run one sensor at a time: in a batch it keeps iterating every sensor
    until the whole batch has converged, so its answer for one sensor moves with the
    batch (by up to ~2e-6 m on these fields); the kernel's does not (next test)."""
    batches = _mission_beacon_sets(monkeypatch, planner, seed)
    checked = 0
    for offsets, w, s, h, iterations in batches:
        got = trilaterate_ragged(offsets, w, s, h, iterations=iterations)
        for i in range(len(offsets) - 1):
            lo, hi = offsets[i], offsets[i + 1]
            want = _trilaterate_reference(w[None, lo:hi], s[None, lo:hi],
                                          np.ones((1, hi - lo), bool), h,
                                          iterations=iterations)[0]
            assert np.linalg.norm(got[i] - want) < 1e-6, (planner, seed, i)
            checked += 1
        counts = np.diff(offsets)
        mask, wp, sp = pad_ragged(counts, w, s)
        assert np.array_equal(can_localize_ragged(offsets, w, 3, 0.05),
                              can_localize(wp, mask, 3, 0.05))
    assert checked >= 100


def test_kernel_answers_do_not_depend_on_the_batch():
    rng = np.random.default_rng(4)
    counts = rng.integers(3, 30, 50)
    w = rng.uniform(0, 30, (counts.sum(), 2))
    s = rng.uniform(1, 20, counts.sum())
    offsets = ragged_offsets(counts)
    together = trilaterate_ragged(offsets, w, s, 1.0)
    for i in (0, 17, 49):
        lo, hi = offsets[i], offsets[i + 1]
        alone = trilaterate_ragged(np.array([0, hi - lo]), w[lo:hi], s[lo:hi], 1.0)
        assert np.array_equal(alone[0], together[i])


def test_ragged_and_padded_interfaces_agree_and_empty_lists_give_nan():
    rng = np.random.default_rng(8)
    counts = np.array([4, 0, 9])
    w = rng.uniform(0, 20, (13, 2))
    s = rng.uniform(2, 15, 13)
    got = trilaterate_ragged(ragged_offsets(counts), w, s, 1.0)
    assert np.isnan(got[1]).all() and np.isfinite(got[[0, 2]]).all()
    mask, wp, sp = pad_ragged(counts[[0, 2]], w, s)
    assert np.array_equal(trilaterate(wp, sp, mask, 1.0), got[[0, 2]])


def _kernel_inputs(offsets, w, s):
    return (np.ascontiguousarray(offsets, dtype=np.int64), np.ascontiguousarray(w[:, 0]),
            np.ascontiguousarray(w[:, 1]), np.ascontiguousarray(s, dtype=np.float64))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 12), st.floats(0.0, 5.0))
def test_kernel_is_bit_identical_to_the_kernel_before_the_speed_up(seed, sensors, h):
    """Carrying the normal-equation sums between LM iterations (issue 13, round 2) must
    not move a single bit: same estimates as the kernel before, on random beacon sets
    (few and many beacons, near-collinear ones, altitude 0 included)."""
    from kernels_before import trilaterate_kernel_before

    rng = np.random.default_rng(seed)
    counts = rng.integers(3, 40, sensors)
    w = rng.uniform(0, 40, (counts.sum(), 2))
    if seed % 3 == 0:  # waypoints nearly on a line
        w[:, 1] = 20 + rng.normal(0, 0.05, counts.sum())
    truth = rng.uniform(0, 40, (sensors, 2))
    owner = np.repeat(np.arange(sensors), counts)
    s = np.sqrt(((w - truth[owner]) ** 2).sum(axis=1) + h * h) * rng.lognormal(0, 0.1, w.shape[0])
    args = _kernel_inputs(ragged_offsets(counts), w, s)
    got = trilaterate_ragged(ragged_offsets(counts), w, s, h)
    want = trilaterate_kernel_before(*args, float(h), 20)
    assert np.array_equal(got, want, equal_nan=True)


@pytest.mark.parametrize("planner", ["ssedmag", "sedmag"])
def test_kernel_is_bit_identical_to_the_kernel_before_on_mission_fields(monkeypatch, planner):
    from kernels_before import trilaterate_kernel_before

    for offsets, w, s, h, iterations in _mission_beacon_sets(monkeypatch, planner, 3):
        got = trilaterate_ragged(offsets, w, s, h, iterations=iterations)
        want = trilaterate_kernel_before(*_kernel_inputs(offsets, w, s), float(h), iterations)
        assert np.array_equal(got, want, equal_nan=True)
