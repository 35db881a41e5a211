"""Deployments: generators, file loading, connectivity."""

import numpy as np
import pytest
import shapely

from sedmag.core.errors import DeploymentError
from sedmag.field.deployment import is_connected, unit_disk_graph
from sedmag.field.files import load_deployment
from sedmag.field.generators import (
    clustered_positions,
    generate_deployment,
    grown_positions,
    hotspot_positions,
    uniform_positions,
)
from sedmag.field.regions import grid_sectors, grid_shape, make_region

R = 12.59
SQUARE = make_region(((0, 0), (100, 0), (100, 100), (0, 100)))
L_SHAPE = make_region(((0, 0), (100, 0), (100, 40), (40, 40), (40, 100), (0, 100)))


@pytest.mark.parametrize("draw", [uniform_positions, clustered_positions,
                                  lambda n, reg, g: grown_positions(n, reg, g, range_m=R),
                                  lambda n, reg, g: hotspot_positions(n, reg, g, range_m=R)])
@pytest.mark.parametrize("region", [SQUARE, L_SHAPE])
def test_generators_place_n_points_inside_the_region(draw, region):
    pts = draw(300, region, np.random.default_rng(0))
    assert pts.shape == (300, 2)
    assert shapely.contains_xy(region, pts[:, 0], pts[:, 1]).all()


def test_grown_fields_are_connected_even_at_the_lowest_paper_density():
    for seed in range(20):
        pts = grown_positions(80, SQUARE, np.random.default_rng(seed), range_m=R)
        assert is_connected(unit_disk_graph(pts, R))


@pytest.mark.parametrize("seed", range(5))
def test_a_hotspot_holds_half_the_sensors_in_an_eighth_of_the_area(seed):
    """Half the field lies in a disc of radius 0.2 sqrt(area) = 20 m (found here as the
    densest point's neighbourhood, so allowed 5 m of slack); the indices are shuffled
    (the dense half is not first)."""
    field = generate_deployment(240, SQUARE, "hotspot", R, np.random.default_rng(seed))
    pts = field.positions
    density = []
    for k in range(240):  # the densest point's neighbourhood marks the spot
        density.append(int((np.linalg.norm(pts - pts[k], axis=1) <= 20.0).sum()))
    centre = pts[int(np.argmax(density))]
    inside = np.linalg.norm(pts - centre, axis=1) <= 25.0
    assert inside.sum() >= 120
    assert inside[:120].sum() >= 40 and inside[120:].sum() >= 40  # shuffled


def test_generate_is_deterministic_per_seed():
    a = generate_deployment(120, SQUARE, "grown", R, np.random.default_rng(5))
    b = generate_deployment(120, SQUARE, "grown", R, np.random.default_rng(5))
    assert np.array_equal(a.positions, b.positions)


def test_generate_fails_clearly_when_connectivity_is_hopeless():
    with pytest.raises(DeploymentError, match="no connected uniform deployment of 20"):
        generate_deployment(20, SQUARE, "uniform", R, np.random.default_rng(0),
                            max_resamples=5)


def test_generate_rejects_bad_counts_and_layouts():
    with pytest.raises(DeploymentError, match="at least 1"):
        generate_deployment(0, SQUARE, "uniform", R, np.random.default_rng(0))
    with pytest.raises(DeploymentError, match="layout"):
        generate_deployment(5, SQUARE, "hexagonal", R, np.random.default_rng(0))


def test_unit_disk_graph_matches_brute_force():
    pts = uniform_positions(200, SQUARE, np.random.default_rng(2))
    g = unit_disk_graph(pts, R).toarray()
    d = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    expect = (d <= R) & ~np.eye(200, dtype=bool)
    assert np.array_equal(g > 0, expect)
    assert np.allclose(g[expect], d[expect])


def test_intel_lab_loads_and_is_connected(intel_lab):
    dep = load_deployment(intel_lab, R)
    assert dep.size == 54
    assert dep.ids.tolist()[:3] == [1, 2, 3]
    assert shapely.contains_xy(dep.region, dep.positions[:, 0], dep.positions[:, 1]).all()


@pytest.mark.parametrize("text, message", [
    ("", "no sensors"),
    ("# only a comment\n\n", "no sensors"),
    ("1 2.0\n", "expected 'id x y'"),
    ("1 a b\n", "expected 'id x y'"),
    ("1 2 nan\n", "expected 'id x y'"),
    ("1 0 0\n1 5 5\n", "duplicate"),
    ("1 0 0\n2 50 50\n", "2 components"),
])
def test_bad_files_fail_with_a_clear_message(tmp_path, text, message):
    f = tmp_path / "dep.txt"
    f.write_text(text)
    with pytest.raises(DeploymentError, match=message):
        load_deployment(f, R)


def test_csv_and_comments_are_accepted(tmp_path):
    f = tmp_path / "dep.csv"
    f.write_text("# id,x,y\n7, 1.0, 2.0  # first\n9,5,5\n")
    dep = load_deployment(f, R)
    assert dep.ids.tolist() == [7, 9]


def test_missing_file(tmp_path):
    with pytest.raises(DeploymentError, match="cannot read"):
        load_deployment(tmp_path / "nope.txt", R)


def test_positions_are_read_only():
    dep = generate_deployment(10, SQUARE, "grown", R, np.random.default_rng(0))
    with pytest.raises(ValueError):
        dep.positions[0, 0] = 1.0


@pytest.mark.parametrize("count, shape", [(1, (1, 1)), (4, (2, 2)), (6, (3, 2)), (7, (7, 1))])
def test_grid_shapes(count, shape):
    assert grid_shape(count) == shape


def test_sectors_tile_the_region():
    cells = grid_sectors(SQUARE, 6)
    assert len(cells) == 6
    assert sum(c.area for c in cells) == pytest.approx(SQUARE.area)


def test_scenario_density_gives_the_count():
    from sedmag import Scenario, build_deployment

    dep = build_deployment(Scenario(density_per_m2=0.016), np.random.default_rng(0))
    assert dep.size == 160


def test_a_csv_header_row_is_skipped(tmp_path):
    f = tmp_path / "dep.csv"
    f.write_text("id,x,y\n1,0,0\n2,5,5\n")
    assert load_deployment(f, R).ids.tolist() == [1, 2]
    f.write_text("1,0,0\nid,x,y\n")
    with pytest.raises(DeploymentError, match=":2: expected"):
        load_deployment(f, R)


@pytest.mark.parametrize("layout", ["grown", "uniform", "clustered", "hotspot"])
def test_generators_draw_only_from_the_generator_they_are_given(layout):
    """No global numpy.random: its state is untouched, and whatever it holds does not
    change the field; the same Generator state gives the same field, another seed
    another field."""
    region = make_region(((0, 0), (60, 0), (60, 60), (0, 60)))

    def field(seed):
        return generate_deployment(60, region, layout, 12.59,
                                   np.random.default_rng(seed)).positions

    np.random.seed(1)  # noqa: NPY002  (the global state is what this test watches)
    before = np.random.get_state()  # noqa: NPY002
    a = field(5)
    after = np.random.get_state()  # noqa: NPY002
    assert before[0] == after[0] and np.array_equal(before[1], after[1])
    assert before[2:] == after[2:]
    np.random.seed(2)  # noqa: NPY002
    assert np.array_equal(field(5), a)
    assert not np.array_equal(field(6), a)


@pytest.mark.parametrize("cell", [R, 3.5 * R])  # cells of one range, and wider ones
def test_grown_kernel_places_exactly_the_first_candidates_in_range(cell):
    """The compiled growth step against the process written out by brute force: over
    one stream of candidates, each is placed iff it lies within range of a point placed
    before it (including points placed earlier in the same stream)."""
    from sedmag.field.generators import _grow_kernel

    rng = np.random.default_rng(7)
    n = 150
    cands = rng.uniform(0, 100, (3000, 2))
    first = np.array([50.0, 50.0])
    want = [first]
    for c in cands:
        if len(want) == n:
            break
        if min(np.hypot(*(c - p)) for p in want) <= R:
            want.append(c)
    out = np.empty((n, 2))
    out[0] = first
    nx = ny = int(100 // cell) + 1
    head = np.full(nx * ny, -1, dtype=np.int64)
    nxt = np.full(n, -1, dtype=np.int64)
    origin = np.zeros(2)
    _grow_kernel(out, 0, 1, np.empty((0, 2)), head, nxt, origin, cell, nx, ny, R * R)
    placed, used = _grow_kernel(out, 1, n, cands, head, nxt, origin, cell, nx, ny, R * R)
    assert placed == len(want)
    assert np.array_equal(out[:placed], np.array(want))
    assert used <= len(cands)


def test_grown_fields_are_connected_at_scale():
    side = (20_000 / 0.048) ** 0.5
    region = make_region(((0, 0), (side, 0), (side, side), (0, side)))
    pts = grown_positions(20_000, region, np.random.default_rng(3), range_m=R)
    assert shapely.contains_xy(region, pts[:, 0], pts[:, 1]).all()
    assert is_connected(unit_disk_graph(pts, R))


def test_a_generated_field_with_more_links_than_supported_is_refused(monkeypatch) -> None:
    """The links of a generated field are counted once it is drawn: a clustered field
    has more than the uniform estimate checked before the draw (issue 13 raised the
    limits to 1,000,000 sensors and 15,000,000 links)."""
    import sedmag.field.generators as generators

    # 480 uniform sensors in 100 m x 100 m: about 5,700 links expected
    monkeypatch.setattr(generators, "MAX_LINKS", 6500)
    field = generate_deployment(480, SQUARE, "grown", R, np.random.default_rng(1))
    assert field.ids.size == 480  # 5,785 links: under the limit
    with pytest.raises(DeploymentError, match=r"the clustered field of 480 sensors has \d+ "
                                              r"neighbour links .* at most 6500"):
        generate_deployment(480, SQUARE, "clustered", R, np.random.default_rng(1))


def test_a_loaded_field_too_large_for_its_drones_is_refused(monkeypatch, tmp_path) -> None:
    """Every drone keeps state for every sensor: drones x sensors is capped for loaded
    fields too (issue 13), with the one-line message of generated ones."""
    import sedmag.core.config as config
    from sedmag import Scenario
    from sedmag.core.errors import ConfigError
    from sedmag.field.build import build_deployment

    path = tmp_path / "field.txt"
    path.write_text("".join(f"{i} {5.0 * (i % 5)} {5.0 * (i // 5)}\n" for i in range(25)))
    scenario = Scenario(deployment_file=str(path), drones=3)
    assert build_deployment(scenario, np.random.default_rng(0)).size == 25
    monkeypatch.setattr(config, "MAX_DRONE_SENSORS", 60)
    with pytest.raises(ConfigError, match="drones=3 over 25 sensors.*at most 60 drone-sensor"):
        build_deployment(scenario, np.random.default_rng(0))
