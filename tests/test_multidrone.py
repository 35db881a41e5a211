"""Multi-drone missions (issue 7): sectors, the ground-station split, balancing."""

from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
import shapely
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from sedmag import Scenario, get_planner, run_mission
from sedmag.checks import check_planner, without_wall_times
from sedmag.core.config import RotaryWing
from sedmag.core.errors import PlannerError
from sedmag.field.regions import equal_area_sectors, make_region
from sedmag.planners.balancing import balance_cells, predict_cell_time
from sedmag.planners.sectors import allocate_roots, graph_cells, repair_cells, split_sensors
from sedmag.protocol import Gather, Post

DYNAMIC = ["sedmag", "ssedmag", "ssedmag-reduced", "ssedmag-reduced-balanced", "dreams"]
R = 12.59


def geometric(n: int, side: float, seed: int) -> csr_matrix:
    pts = np.random.default_rng(seed).uniform(0, side, (n, 2))
    pairs = cKDTree(pts).query_pairs(R, output_type="ndarray")
    w = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1)
    i, j = pairs[:, 0], pairs[:, 1]
    return csr_matrix((np.concatenate([w, w]), (np.concatenate([i, j]), np.concatenate([j, i]))),
                      shape=(n, n))


def cells_connected(links: csr_matrix, owner: np.ndarray, eligible: np.ndarray) -> bool:
    for d in np.unique(owner[eligible]).tolist():
        idx = np.flatnonzero(eligible & (owner == d))
        if connected_components(links[idx][:, idx], directed=False)[0] != 1:
            return False
    return True


# --- the mission -----------------------------------------------------------------------

@pytest.mark.parametrize("name", DYNAMIC)
@pytest.mark.parametrize("drones", [2, 6])
def test_every_dynamic_planner_localizes_everything_once_per_sensor(name, drones):
    r = run_mission(Scenario(sensors=240, drones=drones), get_planner(name), seed=3)
    assert r.localized_ratio == 1.0
    assert len(r.per_drone) == drones
    assigned = [d.sensors_assigned for d in r.per_drone]
    assert sum(assigned) == r.sensors  # every sensor served by exactly one drone
    targets: dict[int, set[int]] = {}
    for row in r.trace:
        if row.target is not None:
            targets.setdefault(row.drone, set()).add(row.target)
    for a in targets:
        for b in targets:
            assert a == b or not targets[a] & targets[b], "a sensor sought by two drones"


@pytest.mark.parametrize("name", ["sedmag", "ssedmag-reduced-balanced", "dreams"])
def test_multi_drone_missions_pass_the_conformance_check(name):
    scenario = Scenario(sensors=90, drones=4, region=((0, 0), (70, 0), (70, 70), (0, 70)))
    check_planner(get_planner(name), scenario=scenario, seeds=(0,))


def _metrics_text(args: tuple[str, int]) -> str:
    name, drones = args
    r = run_mission(Scenario(sensors=120, drones=drones), get_planner(name), seed=2)
    return json.dumps(without_wall_times(r.metrics())) + r.trace_csv()


def test_same_bytes_with_any_drones_in_worker_processes():
    tasks = [("ssedmag-reduced-balanced", 4), ("sedmag", 6)]
    here = [_metrics_text(t) for t in tasks]
    with ProcessPoolExecutor(max_workers=2) as pool:
        assert list(pool.map(_metrics_text, tasks)) == here


def test_six_drones_do_not_waste_flight():
    """Total path with 6 drones stays near the single drone's (issue 7: <= 1.3x)."""
    for name in ("sedmag", "ssedmag"):
        one = run_mission(Scenario(sensors=240), get_planner(name), seed=4)
        six = run_mission(Scenario(sensors=240, drones=6), get_planner(name), seed=4)
        assert six.path_length_m <= 1.3 * one.path_length_m
        assert six.latency_s < one.latency_s / 2


def test_the_split_and_balancing_are_reported():
    r = run_mission(Scenario(sensors=240, drones=6), get_planner("ssedmag-reduced-balanced"),
                    seed=1)
    """On this field the initial split is unbalanced (predicted 39-117 s), so balancing has
    work to do: it must move sensors, change the cells, and lower the slowest cell's
    predicted time; what it reports must add up (a balancer that does nothing fails)."""
    split = r.planner_info["drones"][0]["split"]
    assert len(split["cells_initial"]) == len(split["cells"]) == 6
    assert sum(split["cells"]) == sum(split["cells_initial"])
    assert max(split["predicted_s_initial"]) > 1.5 * min(split["predicted_s_initial"])
    assert split["moves"], "balancing moved nothing on an unbalanced split"
    assert split["cells"] != split["cells_initial"]
    assert max(split["predicted_s"]) < max(split["predicted_s_initial"]) - 1.0
    net = [0] * 6
    for move in split["moves"]:
        assert len(move) == 3
        _, source, end = move
        assert source != end
        net[source] -= 1
        net[end] += 1
    assert [a - b for a, b in zip(split["cells"], split["cells_initial"], strict=True)] == net
    first = {}
    for v, source, _ in split["moves"]:
        first.setdefault(v, source)
    assert all(split["owner_initial"][v] == source for v, source in first.items())


# --- the ground station ------------------------------------------------------------------

class _Talkers:
    """Drone 1 posts after flying 10 m (5 s); drone 0 waits for it."""

    name = "talkers"

    def plan(self, brief, rng):
        from sedmag.protocol import MoveTo

        if brief.drone == 1:
            yield MoveTo(brief.start[0] + 10.0, brief.start[1])
            yield Post("hi", {"from": 1})
        else:
            mail = yield Gather("hi", 1)
            assert mail.messages == ({"from": 1},) and mail.senders == (1,)
            assert mail.from_drone(1) == {"from": 1}


class _Impatient(_Talkers):
    """The same flight as :class:`_Talkers`, but drone 0 does not wait for the post."""

    name = "impatient"

    def plan(self, brief, rng):
        if brief.drone == 1:
            yield from super().plan(brief, rng)


def test_a_gather_waits_and_the_wait_counts_in_latency():
    region = ((0, 0), (60, 0), (60, 30), (0, 30))
    r = run_mission(Scenario(sensors=30, drones=2, region=region), _Talkers(), seed=0)
    assert r.per_drone[0].wait_s == pytest.approx(5.0)
    assert r.per_drone[0].latency_s == pytest.approx(5.0)
    assert r.per_drone[0].path_length_m == 0.0
    # The wait is hover time: the rotary-wing model charges it at the hover power P(0)
    # (168.49 W with Table I of Zeng et al.), the paper's model charges nothing for time.
    hover_w = RotaryWing().hover_power_w
    assert hover_w == pytest.approx(168.49, abs=0.01)
    rest = run_mission(Scenario(sensors=30, drones=2, region=region), _Impatient(), seed=0)
    assert rest.per_drone[0].wait_s == 0.0
    waited, idle = r.per_drone[0], rest.per_drone[0]
    assert waited.energy_rotary_wing_j - idle.energy_rotary_wing_j == pytest.approx(
        hover_w * waited.wait_s, rel=1e-9, abs=1e-9)
    assert waited.energy_paper_j == idle.energy_paper_j
    # The drone that posted did not wait and pays the same either way.
    assert r.per_drone[1].energy_rotary_wing_j == pytest.approx(
        rest.per_drone[1].energy_rotary_wing_j, rel=1e-12)


class _Lonely:
    name = "lonely"

    def plan(self, brief, rng):
        yield Gather("never", 2)  # both wait, nobody posts (an ended drone would count)


class _Early:
    """Drone 1 ends at once; drone 0 waits for a message from both."""

    name = "early"

    def plan(self, brief, rng):
        if brief.drone == 0:
            yield Post("done", None)
            yield Gather("done", 2)


def test_waiting_for_a_message_that_never_comes_is_a_planner_error():
    with pytest.raises(PlannerError, match="never come"):
        run_mission(Scenario(sensors=30, drones=2, region=((0, 0), (60, 0), (60, 30),
                                                           (0, 30))), _Lonely(), seed=0)


def test_a_drone_whose_mission_ended_counts_in_a_gather():
    r = run_mission(Scenario(sensors=30, drones=2, region=((0, 0), (60, 0), (60, 30), (0, 30))),
                    _Early(), seed=0)
    assert r.per_drone[0].wait_s == 0.0


# --- the split ---------------------------------------------------------------------------

def test_roots_go_to_the_nearest_replier_not_yet_taken():
    eligible = np.array([True, True, True, False])
    contacts = [(np.array([1, 2]), np.array([3.0, 1.0])),   # drone 0: 2 nearest
                (np.array([2, 0]), np.array([0.5, 4.0])),   # drone 1: 2 taken -> 0
                None,                                       # drone 2 heard nobody
                (np.array([3, 1]), np.array([0.1, 2.0]))]   # drone 3: eligible 1 first
    assert allocate_roots(contacts, eligible) == [2, 0, None, 1]
    assert allocate_roots([(np.array([3]), np.array([1.0]))], eligible) == [3]


@settings(max_examples=40, deadline=None)
@given(n=st.integers(20, 150), drones=st.integers(2, 9), seed=st.integers(0, 10**6))
def test_cells_are_connected_rooted_and_cover_every_sensor(n, drones, seed):
    links = geometric(n, float(np.sqrt(n / 0.03)), seed)
    assume(connected_components(links, directed=False)[0] == 1)  # the rules assume one piece
    rng = np.random.default_rng(seed)
    eligible = np.ones(n, dtype=bool)
    roots = [int(r) for r in rng.choice(n, size=min(drones, n), replace=False)]
    owner = graph_cells(links, roots, eligible)
    assert (owner >= 0).all()
    assert all(owner[r] == d for d, r in enumerate(roots))
    assert cells_connected(links, owner, eligible)


@settings(max_examples=30, deadline=None)
@given(n=st.integers(30, 120), seed=st.integers(0, 10**6))
def test_repair_reconnects_a_scrambled_split(n, seed):
    links = geometric(n, float(np.sqrt(n / 0.03)), seed)
    assume(connected_components(links, directed=False)[0] == 1)  # the rules assume one piece
    rng = np.random.default_rng(seed)
    roots = [int(r) for r in rng.choice(n, size=3, replace=False)]
    owner = rng.integers(-1, 3, size=n)  # random owners, some none: disconnected cells
    owner[roots] = [0, 1, 2]
    eligible = np.ones(n, dtype=bool)
    fixed, moved = repair_cells(links, owner, roots, eligible)
    assert (fixed >= 0).all() and moved > 0
    assert all(fixed[r] == d for d, r in enumerate(roots))
    assert cells_connected(links, fixed, eligible)


@settings(max_examples=25, deadline=None)
@given(n=st.integers(60, 200), seed=st.integers(0, 10**6),
       predictor=st.sampled_from(["paper", "tour"]))
@example(n=169, seed=348, predictor="tour")  # a sensor moved twice (found by hypothesis)
@example(n=134, seed=66317, predictor="tour")
def test_balancing_lowers_the_predicted_bottleneck_and_keeps_cells_connected(n, seed,
                                                                            predictor):
    links = geometric(n, float(np.sqrt(n / 0.03)), seed)
    assume(connected_components(links, directed=False)[0] == 1)  # the rules assume one piece
    eligible = np.ones(n, dtype=bool)
    roots = [0, 1]  # two roots next to each other in index, anywhere in the field
    owner = graph_cells(links, roots, eligible)
    new, facts = balance_cells(links, owner, roots, eligible, predictor=predictor,
                               range_m=R, speed_mps=2.0)
    assert max(facts["predicted_s"]) <= max(facts["predicted_s_initial"]) + 1e-9
    assert cells_connected(links, new, eligible)
    assert all(new[r] == d for d, r in enumerate(roots))
    last = {v: end for v, _, end in facts["moves"]}  # a sensor may move on, or back
    for v, source, _ in facts["moves"]:
        assert owner[v] == source or v in [m[0] for m in facts["moves"]]
    for v, end in last.items():
        assert new[v] == end  # where its last move took it (connectivity: checked above)
    times = [predict_cell_time(links, np.flatnonzero(new == d), r, predictor=predictor,
                               range_m=R, speed_mps=2.0) for d, r in enumerate(roots)]
    assert times == pytest.approx(facts["predicted_s"], abs=1e-5)


def test_balancing_moves_sensors_out_of_an_overloaded_cell():
    """Two roots, one at the end of a long strip: the far cell starts with most sensors
    and must hand boundary sensors over until the bottleneck stops falling."""
    n = 60
    pts = np.column_stack([np.arange(n) * 4.0, np.zeros(n)])  # a path, links of 4 m
    pairs = cKDTree(pts).query_pairs(R, output_type="ndarray")
    w = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1)
    links = csr_matrix((np.r_[w, w], (np.r_[pairs[:, 0], pairs[:, 1]],
                                      np.r_[pairs[:, 1], pairs[:, 0]])), shape=(n, n))
    split = split_sensors(links, [(np.array([0]), np.array([1.0])),
                                  (np.array([10]), np.array([1.0]))], np.ones(n, bool),
                          balance=lambda *a: balance_cells(*a, predictor="paper",
                                                           range_m=R, speed_mps=2.0))
    assert split.facts["cells_initial"] == [5, 55]
    first, second = split.facts["cells"]
    assert abs(first - second) < 55 - 5 and first + second == n
    assert split.facts["moves"] and all(m[1] == 1 and m[2] == 0 for m in split.facts["moves"])


def test_balancing_moves_a_cut_vertex_with_the_branch_it_holds():
    """The slow cell's only boundary sensor (2) is a cut vertex: a dead-end branch
    (30-39) hangs on it. Moving 2 alone would cut the branch off, so it moves with it."""
    edges = [(0, 1), (1, 2)] + [(k, k + 1) for k in range(2, 29)] + [(2, 30)] + \
        [(k, k + 1) for k in range(30, 39)]
    i, j = np.array(edges).T
    w = np.full(i.size, 8.0)
    links = csr_matrix((np.r_[w, w], (np.r_[i, j], np.r_[j, i])), shape=(40, 40))
    owner = np.ones(40, dtype=np.int64)
    owner[[0, 1]] = 0
    new, facts = balance_cells(links, owner, [0, 29], np.ones(40, bool), predictor="paper",
                               range_m=R, speed_mps=2.0)
    assert set(range(30, 40)) | {2} <= set(np.flatnonzero(new == 0).tolist())
    assert max(facts["predicted_s"]) < max(facts["predicted_s_initial"])
    assert cells_connected(links, new, np.ones(40, bool))


# --- sectors -----------------------------------------------------------------------------

@settings(max_examples=30, deadline=None)
@given(count=st.integers(1, 12), notch=st.floats(0.1, 0.9))
def test_sectors_have_equal_areas_and_tile_the_region(count, notch):
    region = make_region(((0, 0), (100, 0), (100, 100 * notch), (100 * notch, 100 * notch),
                          (100 * notch, 100), (0, 100)))
    sectors = equal_area_sectors(region, count)
    assert len(sectors) == count
    union = shapely.union_all(sectors)
    assert union.symmetric_difference(region).area < 1e-6 * region.area
    if all(s.geom_type == "Polygon" and region.covers(s) for s in sectors):
        areas = np.array([s.area for s in sectors])
        assert np.allclose(areas, region.area / count, rtol=1e-6)


def test_the_split_plot_draws_every_drone_and_refuses_a_lone_drone():
    import matplotlib

    matplotlib.use("Agg")
    from sedmag.io.plots import plot_split

    r = run_mission(Scenario(sensors=80, drones=4), get_planner("ssedmag-reduced-balanced"),
                    seed=0)
    ax = plot_split(r, stage="initial")
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert [label.split(":")[0] for label in labels] == [f"drone {d}" for d in range(4)]
    assert sum(int(label.split(": ")[1].split()[0]) for label in labels) == 80
    with pytest.raises(ValueError, match="multi-drone"):
        plot_split(run_mission(Scenario(sensors=30), get_planner("sedmag"), seed=0))


@pytest.mark.slow
@pytest.mark.parametrize("name", DYNAMIC)
@pytest.mark.parametrize("drones", [1, 2, 4, 6, 9])
def test_full_localization_over_the_paper_densities(name, drones):
    """Issue 7: every dynamic planner, M = 1, 2, 4, 6, 9, 80-480 sensors: 100 %."""
    for sensors in (80, 160, 240, 320, 400, 480):
        for seed in (5, 6):
            r = run_mission(Scenario(sensors=sensors, drones=drones), get_planner(name),
                            seed=seed)
            assert r.localized_ratio == 1.0, (name, drones, sensors, seed)


@pytest.mark.parametrize("name", DYNAMIC)
def test_drones_left_without_sensors_do_not_hold_the_others(tmp_path, name):
    """Four sensors, six drones: some drones find no root of their own. They must still
    release the ground-station barriers (a deadlock here once stopped a whole sweep)."""
    field = tmp_path / "four.txt"
    field.write_text("1 45 45\n2 50 45\n3 55 45\n4 60 45\n")
    r = run_mission(Scenario(deployment_file=str(field), drones=6,
                             region=((0, 0), (100, 0), (100, 100), (0, 100))),
                    get_planner(name), seed=0)
    assert r.localized_ratio == 1.0
    assert sum(d.sensors_assigned or 0 for d in r.per_drone) == 4
    assert sum(d.sensors_assigned == 0 for d in r.per_drone) >= 2


def test_the_drones_share_one_graph_reduction(monkeypatch) -> None:
    """Every drone holds the same Hello tables, so the reduction is computed once per
    mission and shared read-only (issue 13: ten drones computed it ten times over the
    whole field)."""
    from sedmag.planning import graph

    calls = []
    real = graph.graph_reduction

    def counted(links, **kw):
        calls.append(links.shape[0])
        return real(links, **kw)

    monkeypatch.setattr(graph, "graph_reduction", counted)
    r = run_mission(Scenario(sensors=240, drones=4), get_planner("ssedmag-reduced"), seed=3)
    assert calls == [240] and r.localized_ratio == 1.0
