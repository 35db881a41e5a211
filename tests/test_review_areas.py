"""The four areas where a reviewer's injected bugs survived the suite (issue 25, item 6).

Behaviour, not edits: properties and reference values of

1. the multi-drone split's repair rule (:mod:`sedmag.planners.sectors`): every sensor ends
   up with a drone that it or a neighbour belongs to, cells are connected and rooted, a
   non-eligible sensor follows its *nearest* owned eligible neighbour, a stray part joins
   the cell it has the *most links* with (lowest drone on ties);
2. the validation of optional physical parameters (:mod:`sedmag.core.validation`): NaN,
   infinities and negative values of every optional float of the configuration and of
   the planners are refused with one clear :class:`ConfigError` that names the field;
3. a study figure's row filter (:func:`sedmag.study.aggregate.figure_points`,
   :func:`sedmag.study.figures.plot_points`): each figure holds and draws exactly the rows
   of its own series that match its ``where``;
4. the energy charged while a drone waits (:mod:`sedmag.physics.energy`,
   :mod:`sedmag.world.score`): under the rotary-wing model a wait costs hover power times
   the wait, checked against numbers computed by hand.
"""

from __future__ import annotations

import dataclasses
import math
import typing

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from sedmag import Scenario, get_planner, run_mission
from sedmag.core.config import DroneConfig, LocalizationConfig, RadioConfig, RotaryWing
from sedmag.core.errors import ConfigError
from sedmag.physics.energy import (
    check_energy_model,
    leg_lengths,
    paper_energy_j,
    rotary_wing_energy_j,
)
from sedmag.planners.registry import BUILTIN
from sedmag.planners.sectors import (
    follow_nearest,
    graph_cells,
    repair_cells,
    split_sensors,
)
from sedmag.protocol import Gather, MoveTo, Post
from sedmag.study.aggregate import figure_points, point_interval
from sedmag.study.spec import FigureSpec

R = 12.59


# --- 1. the multi-drone split ------------------------------------------------------------

def _graph(n: int, edges: dict[tuple[int, int], float]) -> csr_matrix:
    """Symmetric link-length matrix of ``n`` sensors from ``{(i, j): length}``."""
    i = [a for a, b in edges] + [b for a, b in edges]
    j = [b for a, b in edges] + [a for a, b in edges]
    w = list(edges.values()) * 2
    return csr_matrix((w, (i, j)), shape=(n, n))


def _geometric(n: int, seed: int) -> csr_matrix:
    pts = np.random.default_rng(seed).uniform(0, math.sqrt(n / 0.03), (n, 2))
    pairs = cKDTree(pts).query_pairs(R, output_type="ndarray")
    w = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1)
    return _graph(n, {(int(a), int(b)): float(x) for (a, b), x in zip(pairs, w, strict=True)})


def _neighbours(links: csr_matrix, v: int) -> np.ndarray:
    return links.indices[links.indptr[v]:links.indptr[v + 1]]


def _cells_connected_and_rooted(links, owner, roots, eligible) -> bool:
    for d, root in enumerate(roots):
        members = np.flatnonzero(eligible & (owner == d))
        if root is None:
            if members.size:
                return False
            continue
        if owner[root] != d:
            return False
        if connected_components(links[members][:, members], directed=False)[0] != 1:
            return False
    return True


def test_a_non_eligible_sensor_follows_its_nearest_owned_eligible_neighbour():
    """Sensor 0 (not eligible) hears 1 (drone 0, 5 m), 2 (drone 1, 2 m), 3 (not eligible,
    drone 2, 1 m) and 4 (eligible, no owner yet, 0.5 m): it follows 2, the nearest that
    counts; sensor 5, whose only neighbour is not eligible, gets nobody."""
    links = _graph(7, {(0, 1): 5.0, (0, 2): 2.0, (0, 3): 1.0, (0, 4): 0.5, (5, 6): 1.0})
    eligible = np.array([False, True, True, False, True, False, False])
    owner = np.array([-1, 0, 1, 2, -1, 3, 4])
    out = follow_nearest(links, owner, eligible)
    assert out.tolist() == [1, 0, 1, -1, -1, -1, -1]
    assert owner.tolist() == [-1, 0, 1, 2, -1, 3, 4]  # the input is not changed
    # the nearest wins whatever the order of the neighbour list
    links = _graph(3, {(0, 2): 1.0, (0, 1): 4.0})
    out = follow_nearest(links, np.array([-1, 0, 1]), np.array([False, True, True]))
    assert out.tolist() == [1, 0, 1]


def test_a_stray_part_joins_the_cell_it_has_the_most_links_with_not_the_nearest():
    """Cells 0 = {0, 1} (root 0) and 1 = {2, 3} (root 2). Sensors 4-5, unowned, have one
    short link (1 m) into cell 0 and three long ones (10 m) into cell 1: the repair gives
    them to drone 1 and says it moved two sensors."""
    edges = {(0, 1): 1.0, (2, 3): 1.0, (1, 2): 1.0,
             (4, 5): 1.0, (4, 1): 1.0, (4, 3): 10.0, (5, 3): 10.0, (5, 2): 10.0}
    links = _graph(6, edges)
    # owned by drone 0 and linked to its root through 1: not stray, nothing moves
    owner = np.array([0, 0, 1, 1, 0, 0])
    fixed, moved = repair_cells(links, owner, [0, 2], np.ones(6, dtype=bool))
    assert fixed.tolist() == owner.tolist() and moved == 0
    # an unowned part {4, 5}: one link into cell 0, three into cell 1 -> drone 1
    owner = np.array([0, 0, 1, 1, -1, -1])
    fixed, moved = repair_cells(links, owner, [0, 2], np.ones(6, dtype=bool))
    assert fixed.tolist() == [0, 0, 1, 1, 1, 1]
    assert moved == 2


def test_a_part_cut_off_from_its_own_root_joins_the_most_linked_other_cell():
    """Cell 0 is {0} and {3, 4} (not connected to 0); cell 1 = {1}, cell 2 = {2}. The part
    {3, 4} has two links into cell 2 and one into cell 1: it goes to drone 2."""
    links = _graph(5, {(0, 1): 1.0, (1, 2): 1.0, (3, 4): 1.0, (3, 1): 0.1, (3, 2): 5.0,
                       (4, 2): 5.0})
    owner = np.array([0, 1, 2, 0, 0])
    fixed, moved = repair_cells(links, owner, [0, 1, 2], np.ones(5, dtype=bool))
    assert fixed.tolist() == [0, 1, 2, 2, 2]
    assert moved == 2


def test_on_a_tie_of_links_the_lowest_drone_takes_the_part():
    links = _graph(4, {(0, 1): 1.0, (1, 2): 1.0, (3, 2): 1.0, (3, 1): 9.0})
    owner = np.array([0, 2, 1, -1])
    fixed, _ = repair_cells(links, owner, [0, 2, 1], np.ones(4, dtype=bool))
    assert fixed[3] == 1  # one link into drone 2's cell, one into drone 1's: drone 1


def test_a_part_with_no_owned_neighbour_stays_unowned_and_is_not_counted():
    links = _graph(4, {(0, 1): 1.0, (2, 3): 1.0})
    owner = np.array([0, 0, -1, -1])
    fixed, moved = repair_cells(links, owner, [0], np.ones(4, dtype=bool))
    assert fixed.tolist() == [0, 0, -1, -1] and moved == 0


def test_an_unowned_non_eligible_sensor_takes_a_neighbours_drone_in_the_repair():
    """Sensors 2 and 3 are not eligible and unowned; 2's only owned neighbour is 1
    (drone 1), 3's is 0 (drone 0)."""
    links = _graph(4, {(0, 1): 1.0, (1, 2): 1.0, (0, 3): 1.0})
    eligible = np.array([True, True, False, False])
    owner = np.array([0, 1, -1, -1])
    fixed, moved = repair_cells(links, owner, [0, 1], eligible)
    assert fixed.tolist() == [0, 1, 1, 0]
    assert moved == 2


@settings(max_examples=30, deadline=None)
@given(n=st.integers(25, 120), drones=st.integers(2, 7), seed=st.integers(0, 10**6),
       removed=st.floats(0.0, 0.5))
def test_the_split_gives_every_sensor_a_drone_of_itself_or_a_neighbour(n, drones, seed,
                                                                       removed):
    """On any connected field whose eligible sensors are connected among themselves (as
    the graph reduction keeps them), with any set of removed (non-eligible) sensors: every
    sensor is owned; each cell's eligible part is connected and holds its root; a
    non-eligible sensor belongs to the drone of its nearest eligible neighbour (of another
    neighbour when it has no eligible one); the facts add up."""
    links = _geometric(n, seed)
    rng = np.random.default_rng(seed)
    eligible = rng.random(n) >= removed
    contacts = []
    for _ in range(drones):
        heard = rng.choice(n, size=3, replace=False)
        contacts.append((heard, rng.uniform(0, R, size=3)))
    split = split_sensors(links, contacts, eligible)
    owner, roots = split.owner, list(split.roots)
    eligible[[r for r in roots if r is not None]] = True  # the split makes roots eligible
    sub = np.flatnonzero(eligible)
    if connected_components(links, directed=False)[0] != 1 or \
            connected_components(links[sub][:, sub], directed=False)[0] != 1:
        return
    assert (owner[eligible] >= 0).all()
    assert _cells_connected_and_rooted(links, owner, roots, eligible)
    late = 0  # removed sensors with no eligible neighbour: the repair gives them a drone
    for v in np.flatnonzero(~eligible).tolist():
        nbrs = _neighbours(links, v)
        lengths = links.data[links.indptr[v]:links.indptr[v + 1]]
        if eligible[nbrs].any():  # the drone of its nearest eligible neighbour
            assert owner[v] == owner[nbrs[eligible[nbrs]][np.argmin(lengths[eligible[nbrs]])]]
        elif owner[v] >= 0:  # or of some (removed) neighbour
            assert owner[v] in owner[nbrs].tolist()
            late += 1
    assert split.facts["repaired"] == late  # the cells themselves needed no repair
    assert split.facts["owner"] == owner.tolist()
    assert split.facts["cells"] == np.bincount(owner[eligible], minlength=drones).tolist()
    assert sum(split.facts["cells"]) == int(eligible.sum())


@settings(max_examples=30, deadline=None)
@given(n=st.integers(20, 100), seed=st.integers(0, 10**6), removed=st.floats(0.0, 0.6))
def test_graph_cells_follow_the_nearest_owned_eligible_neighbour(n, seed, removed):
    links = _geometric(n, seed)
    rng = np.random.default_rng(seed)
    eligible = rng.random(n) >= removed
    roots = [int(r) for r in rng.choice(n, size=3, replace=False)]
    eligible[roots] = True
    owner = graph_cells(links, roots, eligible)
    assert [owner[r] for r in roots] == [0, 1, 2]
    for v in np.flatnonzero(~eligible).tolist():
        nbrs = _neighbours(links, v)
        lengths = links.data[links.indptr[v]:links.indptr[v + 1]]
        ok = eligible[nbrs] & (owner[nbrs] >= 0)
        want = owner[nbrs[ok][np.argmin(lengths[ok])]] if ok.any() else -1
        assert owner[v] == want


def test_a_connected_split_without_balancing_needs_no_repair():
    links = _geometric(80, 3)
    assert connected_components(links, directed=False)[0] == 1
    contacts = [(np.array([0, 1]), np.array([1.0, 2.0])),
                (np.array([40, 41]), np.array([1.0, 2.0])),
                (np.array([79]), np.array([3.0]))]
    split = split_sensors(links, contacts, np.ones(80, dtype=bool))
    assert split.roots == (0, 40, 79)
    assert split.facts["repaired"] == 0
    assert split.facts["cells_initial"] == split.facts["cells"]
    assert split.facts["owner_initial"] == split.facts["owner"]
    assert sorted(np.flatnonzero(split.owner == 1).tolist()) == split.mine(1).tolist()


# --- 2. validation of optional physical parameters --------------------------------------

#: The optional (``float | None``) physical parameters, by class: whoever adds one adds it
#: here (the introspection test below fails otherwise), with the smallest allowed value.
_TINY = math.ulp(0.0)
_SSEDMAG = {"exact_time_limit_s": _TINY, "removed_margin_m": 0.0, "removed_dop_m": 0.0}
_STATIC = {"resolution_m": _TINY, "beacon_range_m": _TINY}
OPTIONAL_FLOATS: dict[str, dict[str, float]] = {
    "RotaryWing": {"accel_mps2": _TINY},
    "DroneConfig": {"max_range_m": _TINY, "beacon_hover_s": 0.0},
    "Scenario": {"density_per_m2": 1e-6, "battery_j": _TINY, "fence_margin_m": 0.0},
    "sedmag": {"exact_time_limit_s": _TINY},
    "ssedmag": _SSEDMAG, "ssedmag-reduced": _SSEDMAG, "ssedmag-reduced-balanced": _SSEDMAG,
    "dreams": {"leg_m": _TINY},
    "cover": {"cover_radius_m": _TINY, "beacon_reach_m": _TINY, "crlb_target_m": _TINY},
    **{name: _STATIC for name in ("zcurve", "scan", "double-scan", "hilbert", "circles",
                                  "lmat")},
}
CLASSES = {"RotaryWing": RotaryWing, "DroneConfig": DroneConfig, "Scenario": Scenario,
           "RadioConfig": RadioConfig, "LocalizationConfig": LocalizationConfig}
PLANNERS = tuple(BUILTIN)


def _build(owner: str, **kwargs):
    if owner in CLASSES:
        return CLASSES[owner](**kwargs)
    return get_planner(owner, **kwargs)


def _float_fields(cls: type, optional: bool) -> set[str]:
    hints = typing.get_type_hints(cls)
    want = float | None if optional else float
    return {f.name for f in dataclasses.fields(cls) if f.init and hints[f.name] == want}


def test_the_optional_floats_are_the_listed_ones():
    found = {name: _float_fields(cls, True) for name, cls in CLASSES.items()}
    found |= {name: _float_fields(type(get_planner(name)), True) for name in PLANNERS}
    assert {k: v for k, v in found.items() if v} == \
        {k: set(v) for k, v in OPTIONAL_FLOATS.items()}


_OPTIONAL = [(owner, name) for owner, names in OPTIONAL_FLOATS.items() for name in names]
_ALL_FLOATS = sorted({(owner, name) for owner, cls in CLASSES.items()
                      for name in _float_fields(cls, False) | _float_fields(cls, True)}
                     | {(p, name) for p in PLANNERS
                        for name in _float_fields(type(get_planner(p)), False)}
                     | set(_OPTIONAL))


@settings(max_examples=120, deadline=None)
@given(field=st.sampled_from(_ALL_FLOATS),
       bad=st.sampled_from([math.nan, math.inf, -math.inf, float("-nan")]))
def test_every_float_parameter_refuses_nan_and_infinity_by_name(field, bad):
    owner, name = field
    with pytest.raises(ConfigError) as err:
        _build(owner, **{name: bad})
    text = str(err.value)
    assert name in text and "finite" in text and "\n" not in text


@settings(max_examples=120, deadline=None)
@given(field=st.sampled_from(_OPTIONAL),
       bad=st.floats(max_value=-1e-300, allow_nan=False, allow_infinity=False))
def test_every_optional_physical_parameter_refuses_a_negative_value(field, bad):
    owner, name = field
    with pytest.raises(ConfigError, match=name):
        _build(owner, **{name: bad})


@pytest.mark.parametrize(("owner", "name"), _OPTIONAL)
def test_every_optional_parameter_takes_none_and_its_smallest_allowed_value(owner, name):
    smallest = OPTIONAL_FLOATS[owner][name]
    _build(owner, **{name: None})
    obj = _build(owner, **{name: smallest})
    assert getattr(obj, name) == smallest
    if smallest == 0.0:
        return
    with pytest.raises(ConfigError, match=name):  # zero is refused where the lowest is > 0
        _build(owner, **{name: 0.0})


def test_a_nested_bad_parameter_stops_the_scenario():
    with pytest.raises(ConfigError, match="beacon_hover_s"):
        Scenario(drone=DroneConfig(beacon_hover_s=math.nan))
    with pytest.raises(ConfigError, match="accel_mps2"):
        Scenario(drone=DroneConfig(rotary_wing=RotaryWing(accel_mps2=math.nan)))


# --- 3. a study figure's row filter -------------------------------------------------------

_SERIES = ("A", "B", "C")


def _row(series, density, drones, seed, value, unlocalized=0, sensors=10):
    return {"series": series, "density_per_m2": density, "drones": drones, "seed": seed,
            "rmse_m": value, "unlocalized": unlocalized, "sensors": sensors,
            "failure_ratio": unlocalized / sensors,
            "localized_ratio": 1 - unlocalized / sensors}


def _spec(y="rmse_m", where=None, series=("A", "B")):
    return FigureSpec(id="f", title="t", x="density_per_m2", y=y, series=series,
                      file="f.png", where=where or {})


def test_a_figure_holds_exactly_the_rows_of_its_series_and_where():
    rows = [_row("A", 0.01, 6, 1, 1.0), _row("A", 0.01, 6, 2, 3.0),
            _row("A", 0.01, 1, 3, 100.0),     # other drones: out
            _row("A", 0.02, 6.0 * (1 + 1e-12), 4, 5.0),  # equal within rounding: in
            _row("A", 0.02, None, 5, 200.0),  # no value in the where column: out
            _row("B", 0.01, 6, 6, 7.0),
            _row("C", 0.01, 6, 7, 300.0)]     # not a series of the figure: out
    points = figure_points(rows, _spec(where={"drones": 6}))
    assert list(points) == ["A", "B"]
    assert [(p.x, dict(p.values)) for p in points["A"]] == [(0.01, {1: 1.0, 2: 3.0}),
                                                          (0.02, {4: 5.0})]
    assert [p.interval.estimate for p in points["A"]] == [2.0, 5.0]
    assert [(p.x, dict(p.values), p.interval.estimate) for p in points["B"]] == \
        [(0.01, {6: 7.0}, 7.0)]
    assert all(p.series == label for label, pts in points.items() for p in pts)
    # without a where, every drone count of the series is in
    everything = figure_points(rows, _spec())
    assert dict(everything["A"][0].values) == {1: 1.0, 2: 3.0, 3: 100.0}
    assert dict(everything["A"][1].values) == {4: 5.0, 5: 200.0}
    # a series with no rows has no points
    assert figure_points(rows, _spec(series=("B", "D")))["D"] == []


def test_a_ratio_figure_pools_the_counts_of_its_own_rows_only():
    rows = [_row("A", 0.01, 6, 1, 0.0, unlocalized=1, sensors=10),
            _row("A", 0.01, 6, 2, 0.0, unlocalized=3, sensors=30),
            _row("A", 0.01, 1, 3, 0.0, unlocalized=40, sensors=40),
            _row("B", 0.01, 6, 4, 0.0, unlocalized=0, sensors=10)]
    points = figure_points(rows, _spec(y="failure_ratio", where={"drones": 6}))
    assert points["A"][0].interval.estimate == pytest.approx(4 / 40)
    assert points["B"][0].interval.estimate == 0.0
    ok = figure_points(rows, _spec(y="localized_ratio", where={"drones": 6}))
    assert ok["A"][0].interval.estimate == pytest.approx(36 / 40)


_rows = st.lists(st.tuples(st.sampled_from(_SERIES), st.sampled_from([0.01, 0.02, 0.04]),
                           st.sampled_from([1, 2, None]),
                           st.floats(0, 100, allow_nan=False)), max_size=30)


@settings(max_examples=60, deadline=None)
@given(raw=_rows, drones=st.sampled_from([None, 1, 2]),
       series=st.lists(st.sampled_from(_SERIES), min_size=1, max_size=3, unique=True))
def test_figure_points_are_the_rows_a_plain_filter_selects(raw, drones, series):
    rows = [_row(s, x, d, seed, v) for seed, (s, x, d, v) in enumerate(raw)]
    where = {} if drones is None else {"drones": drones}
    points = figure_points(rows, _spec(where=where, series=tuple(series)))
    assert list(points) == series
    for label in series:
        want: dict[float, dict[int, float]] = {}
        for r in rows:
            if r["series"] == label and (drones is None or r["drones"] == drones):
                want.setdefault(r["density_per_m2"], {})[r["seed"]] = r["rmse_m"]
        got = {p.x: dict(p.values) for p in points[label]}
        assert got == want
        assert [p.x for p in points[label]] == sorted(want)
        for p in points[label]:
            group = [r for r in rows if r["seed"] in p.values]
            assert p.interval == point_interval(group, "rmse_m")


def test_each_series_is_drawn_from_its_own_points():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sedmag.study.figures import PERCENT_METRICS, plot_points

    rows = [_row("A", 0.01, 6, 1, 1.0), _row("A", 0.01, 6, 2, 3.0),
            _row("A", 0.03, 6, 3, 4.0), _row("B", 0.01, 6, 4, 8.0),
            _row("B", 0.02, 1, 5, 50.0), _row("C", 0.02, 6, 6, 9.0)]
    points = figure_points(rows, _spec(where={"drones": 6}, series=("A", "B", "C")))
    fig, ax = plt.subplots()
    plot_points(points, "density_per_m2", "rmse_m", ax, legend=False)
    drawn = {c.get_label(): c.lines[0] for c in ax.containers}
    assert sorted(drawn) == ["A", "B", "C"]
    assert drawn["A"].get_ydata().tolist() == [2.0, 4.0]
    assert drawn["B"].get_ydata().tolist() == [8.0]
    assert drawn["C"].get_ydata().tolist() == [9.0]
    span = 0.03 - 0.01
    for k, label in enumerate(("A", "B", "C")):
        dodge = (k - 1) * 0.012 * span  # three series: -1, 0, +1 dodges
        xs = [p.x + dodge for p in points[label]]
        assert drawn[label].get_xdata() == pytest.approx(xs, abs=1e-15)
    plt.close(fig)
    assert "failure_ratio" in PERCENT_METRICS
    rows = [_row("A", 0.01, 6, 1, 0.0, unlocalized=1, sensors=4)]
    fig, ax = plt.subplots()
    plot_points(figure_points(rows, _spec(y="failure_ratio", series=("A", "B"))),
                "density_per_m2", "failure_ratio", ax, legend=False)
    assert [c.get_label() for c in ax.containers] == ["A"]  # B has no points: not drawn
    assert ax.containers[0].lines[0].get_ydata().tolist() == [25.0]  # in percent
    plt.close(fig)


# --- 4. energy while a drone waits --------------------------------------------------------

def _zeng_power(v: float, m: RotaryWing) -> float:
    """Zeng et al. 2019, eq. 12, written out again."""
    v0 = m.induced_velocity_mps
    return (m.blade_profile_w * (1 + 3 * v**2 / m.tip_speed_mps**2)
            + m.induced_w * math.sqrt(math.sqrt(1 + v**4 / (4 * v0**4)) - v**2 / (2 * v0**2))
            + 0.5 * m.fuselage_drag_ratio * m.air_density_kg_m3 * m.rotor_solidity
            * m.rotor_disc_area_m2 * v**3)


def test_energy_reference_values():
    assert paper_energy_j(100.0, 7, move_energy_j_per_m=0.1, beacon_energy_j=0.001) == \
        pytest.approx(10.007, rel=1e-12)
    m = RotaryWing()
    assert m.hover_power_w == pytest.approx(168.49, rel=1e-12)
    p2 = _zeng_power(2.0, m)
    assert p2 == pytest.approx(float(m.power_w(2.0)), rel=1e-12)
    # legs of 3 m and 4 m at 2 m/s (3.5 s at P(2)) plus 5 beacons hovering 0.1 s each
    assert rotary_wing_energy_j([3.0, 4.0], 5, speed_mps=2.0, hover_s=0.1, model=m) == \
        pytest.approx(3.5 * p2 + 5 * 0.1 * 168.49, rel=1e-12)
    assert rotary_wing_energy_j([], 0, speed_mps=2.0, hover_s=0.0, model=m) == 0.0
    assert leg_lengths(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 4.0], [0.0, 0.0]])).tolist() \
        == [5.0, 0.0, 5.0]
    assert leg_lengths(np.array([[1.0, 1.0]])).tolist() == []
    for bad in ({"speed_mps": 0.0, "hover_s": 0.0, "beacons": 0},
                {"speed_mps": 1.0, "hover_s": -1e-9, "beacons": 0},
                {"speed_mps": 1.0, "hover_s": 0.0, "beacons": -1}):
        beacons = bad.pop("beacons")
        with pytest.raises(ValueError, match="speed"):
            rotary_wing_energy_j([1.0], beacons, model=m, **bad)
    check_energy_model("paper")
    check_energy_model("rotary-wing")
    with pytest.raises(ConfigError, match="energy_model='zeng'.*'paper' or 'rotary-wing'"):
        check_energy_model("zeng")


@settings(max_examples=30, deadline=None)
@given(v=st.floats(0.0, 40.0))
def test_the_power_curve_is_zengs_equation_12(v):
    m = RotaryWing()
    assert float(m.power_w(v)) == pytest.approx(_zeng_power(v, m), rel=1e-12)


class _Waiter:
    """Drone 1 flies ``leg`` metres east and posts; drone 0 waits for it without moving."""

    name = "waiter"

    def __init__(self, leg: float) -> None:
        self.leg = leg

    def plan(self, brief, rng):
        if brief.drone == 1:
            yield MoveTo(brief.start[0] + self.leg, brief.start[1])
            yield Post("done", None)
        else:
            yield Gather("done", 1)


_REGION = ((0.0, 0.0), (60.0, 0.0), (60.0, 30.0), (0.0, 30.0))


@pytest.mark.parametrize(("leg", "model"), [(10.0, RotaryWing()),
                                            (7.0, RotaryWing(blade_profile_w=100.0,
                                                             induced_w=50.0))])
def test_a_wait_costs_hover_power_times_the_wait_under_rotary_wing(leg, model):
    """Drone 0 waits ``leg / 2`` s at 2 m/s and does nothing else: it spends exactly
    P(0) x wait (842.45 J for 5 s at Zeng's 168.49 W; 525 J for 3.5 s at 150 W) under the
    rotary-wing model and nothing under the paper's; drone 1 spends P(2) x leg / 2."""
    drone = DroneConfig(energy_model="rotary-wing", rotary_wing=model)
    r = run_mission(Scenario(sensors=30, drones=2, region=_REGION, drone=drone),
                    _Waiter(leg), seed=0)
    wait = leg / 2.0
    hover = model.blade_profile_w + model.induced_w
    waiter, flier = r.per_drone
    assert waiter.wait_s == pytest.approx(wait, rel=1e-12)
    assert waiter.path_length_m == 0.0 and waiter.beacon_points == 0
    assert waiter.energy_j == pytest.approx(hover * wait, rel=1e-9)
    assert waiter.energy_j == pytest.approx({10.0: 842.45, 7.0: 525.0}[leg], rel=1e-9)
    assert waiter.energy_rotary_wing_j == waiter.energy_j
    assert waiter.energy_paper_j == 0.0
    assert waiter.latency_s == pytest.approx(wait, rel=1e-12)
    assert flier.wait_s == 0.0
    assert flier.energy_j == pytest.approx(_zeng_power(2.0, model) * wait, rel=1e-9)
    assert r.energy_j == pytest.approx(waiter.energy_j + flier.energy_j, rel=1e-12)
    paper = run_mission(Scenario(sensors=30, drones=2, region=_REGION), _Waiter(leg), seed=0)
    assert paper.per_drone[0].energy_j == 0.0
    assert paper.per_drone[0].energy_rotary_wing_j == pytest.approx(
        RotaryWing().hover_power_w * wait, rel=1e-9)
