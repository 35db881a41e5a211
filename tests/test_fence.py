"""The geofence (``Scenario.fence_margin_m``, ``--fence-margin``): every planner's path stays
inside the region grown by the margin, and the ``.plan`` geofence is that polygon
(issue 21, item 2)."""

import json

import numpy as np
import pytest
import shapely

from sedmag import Scenario, get_planner, run_mission
from sedmag.cli import main
from sedmag.field.frame import LocalFrame
from sedmag.planners import planner_names
from sedmag.protocol import Beacon, MoveTo
from sedmag.world.flight import DroneState, Fence, fence_polygon, keep_inside

SQUARE = shapely.Polygon([(0, 0), (60, 0), (60, 60), (0, 60)])


def _outside_m(result, fence):
    points = shapely.points([(t.x, t.y) for t in result.trace])
    return float(shapely.distance(fence, points).max())


def test_a_target_outside_is_pulled_back_to_the_nearest_fence_point():
    fence = Fence.around(SQUARE, 5.0)
    drone = DroneState((30.0, 30.0))
    moved = keep_inside(MoveTo(80.0, 30.0, target=3), fence, drone)
    assert (moved.x, moved.y, moved.target) == pytest.approx((65.0, 30.0, 3))
    assert drone.fence_clips == 1
    corner = keep_inside(MoveTo(90.0, 90.0), fence, drone)
    assert (corner.x, corner.y) == pytest.approx((65.0, 65.0))  # mitred corner
    inside = MoveTo(64.0, 1.0)
    assert keep_inside(inside, fence, drone) is inside
    beacon = Beacon(12.0)
    assert keep_inside(beacon, fence, drone) is beacon
    assert drone.fence_clips == 2 and drone.fence_cuts == 0
    assert Fence.around(SQUARE, None) is None


def test_a_move_cutting_a_concave_corner_is_counted():
    ell = shapely.Polygon([(0, 0), (60, 0), (60, 20), (20, 20), (20, 60), (0, 60)])
    fence = Fence.around(ell, 0.0)
    drone = DroneState((50.0, 10.0))
    keep_inside(MoveTo(10.0, 50.0), fence, drone)  # both ends inside, the segment not
    assert (drone.fence_clips, drone.fence_cuts) == (0, 1)


def test_the_fence_is_the_region_grown_by_the_margin():
    fence = fence_polygon(SQUARE, 5.0)
    assert fence.area == pytest.approx(70 * 70)
    assert fence_polygon(SQUARE, 0.0).equals(SQUARE)
    rng = np.random.default_rng(0)
    pts = shapely.points(rng.uniform(-20, 80, (2000, 2)))
    within = shapely.distance(SQUARE, pts) <= 5.0
    assert shapely.covers(fence, pts)[within].all()  # the fence holds the 5 m band


def _check_planners(seeds):
    fence = fence_polygon(SQUARE, 3.0)
    for name in planner_names():
        for seed in seeds:
            r = run_mission(Scenario(sensors=70, region=tuple(SQUARE.exterior.coords)[:-1],
                                     fence_margin_m=3.0), get_planner(name), seed=seed)
            assert _outside_m(r, fence) <= 1e-6, (name, seed)
            assert r.metrics()["fence"]["segments_outside"] == 0
            assert r.localized_ratio == 1.0 or name in ("zcurve", "scan", "hilbert",
                                                        "circles", "lmat", "double-scan")


def test_every_planners_path_stays_inside_the_fence():
    _check_planners(range(1000, 1003))


@pytest.mark.slow
def test_every_planners_path_stays_inside_the_fence_on_20_fields():
    _check_planners(range(1000, 1020))


def test_the_dynamic_planners_leave_the_region_without_a_fence():
    """The test above can fail: without the fence SEDMAG and DREAMS fly beyond 3 m."""
    fence = fence_polygon(SQUARE, 3.0)
    worst = max(_outside_m(run_mission(Scenario(sensors=70, region=tuple(
        SQUARE.exterior.coords)[:-1]), get_planner(p), seed=s), fence)
                for p in ("sedmag", "dreams") for s in range(1000, 1003))
    assert worst > 1.0


def test_intel_lab_stays_inside_its_fence(intel_lab):
    for name in planner_names():
        r = run_mission(Scenario(deployment_file=str(intel_lab), fence_margin_m=2.0),
                        get_planner(name), seed=0)
        fence = fence_polygon(shapely.Polygon(r.region), 2.0)
        assert _outside_m(r, fence) <= 1e-6, name


def test_a_geographic_mission_gets_a_5_m_fence_and_its_plan_draws_it(tmp_path):
    plan = tmp_path / "m.plan"
    out = tmp_path / "m.json"
    main(["run", "--planner", "sedmag", "--sensors", "80", "--region-size", "60", "--seed",
          "1001", "--origin", "52.2053,0.1218", "--qgc-plan", str(plan), "--json", str(out),
          "--quiet"])
    metrics = json.loads(out.read_text())
    assert metrics["fence"]["margin_m"] == 5.0
    frame = LocalFrame(52.2053, 0.1218)
    data = json.loads(plan.read_text())
    lat, lon = np.array(data["geoFence"]["polygons"][0]["polygon"]).T
    x, y = frame.to_local(lon, lat)
    drawn = shapely.Polygon(np.column_stack([x, y]))
    square = shapely.Polygon([(0, 0), (60, 0), (60, 60), (0, 60)])
    assert drawn.symmetric_difference(fence_polygon(square, 5.0)).area < 0.05  # 1e-9 deg
    items = np.array([i["params"][4:6] for i in data["mission"]["items"]])
    ix, iy = frame.to_local(items[:, 1], items[:, 0])
    assert shapely.covers(drawn.buffer(1e-3), shapely.points(np.column_stack([ix, iy]))).all()


def test_the_fence_options_of_run(tmp_path, capsys):
    out = tmp_path / "m.json"
    main(["run", "--sensors", "40", "--region-size", "50", "--quiet", "--json", str(out)])
    assert "fence" not in json.loads(out.read_text())  # planar: the paper's open sky
    main(["run", "--sensors", "40", "--region-size", "50", "--quiet", "--fence-margin", "2",
          "--json", str(out)])
    assert json.loads(out.read_text())["fence"]["margin_m"] == 2.0
    main(["run", "--sensors", "40", "--region-size", "50", "--quiet", "--origin", "10,10",
          "--no-fence", "--json", str(out)])
    assert "fence" not in json.loads(out.read_text())
    with pytest.raises(SystemExit) as exc:
        main(["run", "--fence-margin", "2", "--no-fence"])
    assert exc.value.code == 2 and "not both" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["run", "--fence-margin", "-1"])
    assert exc.value.code == 1 and "fence_margin_m" in capsys.readouterr().err
