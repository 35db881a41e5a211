"""Geographic input and output: GeoJSON regions and deployments in WGS84, the local
azimuthal-equidistant frame, estimates and paths written back in WGS84."""

import json
import subprocess
import sys

import numpy as np
import pytest
from pyproj import Geod

from sedmag import Scenario, get_planner, run_mission
from sedmag.cli import main
from sedmag.core.errors import ConfigError, DeploymentError
from sedmag.field.frame import LocalFrame, parse_origin
from sedmag.field.geojson import read_points_geojson, read_region_geojson
from sedmag.io.geo import estimates_geojson, path_geojson

GEOD = Geod(ellps="WGS84")
#: A field just west of Cambridge (UK), about 100 m x 100 m, as a WGS84 polygon.
FIELD = [[0.1200, 52.2050], [0.1215, 52.2050], [0.1215, 52.2059], [0.1200, 52.2059],
         [0.1200, 52.2050]]


def polygon_file(path, ring):
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "field"},
         "geometry": {"type": "Polygon", "coordinates": [ring]}}]}))
    return path


def square_km(lat0, lon0, side_m):
    """A square of ``side_m`` about (lat0, lon0), built with Geod, not with our frame."""
    half = side_m / 2 * np.sqrt(2)
    corners = []
    for az in (-135, 135, 45, -45):
        lon, lat, _ = GEOD.fwd(lon0, lat0, az, half)
        corners.append([lon, lat])
    return corners + [corners[0]]


def test_frame_round_trip_and_origin():
    frame = LocalFrame(52.2053, 0.1218)
    x, y = frame.to_local([0.1218, 0.1300], [52.2053, 52.2100])
    assert x[0] == pytest.approx(0, abs=1e-9) and y[0] == pytest.approx(0, abs=1e-9)
    lon, lat = frame.to_wgs84(x, y)
    assert np.allclose(lon, [0.1218, 0.1300], atol=1e-12)
    assert np.allclose(lat, [52.2053, 52.2100], atol=1e-12)
    # distance from the origin is exact in an azimuthal-equidistant frame
    _, _, d = GEOD.inv(0.1218, 52.2053, 0.1300, 52.2100)
    assert np.hypot(x[1], y[1]) == pytest.approx(d, abs=1e-6)
    assert x[1] > 0 and y[1] > 0  # x east, y north


def test_region_geojson_is_centred_on_its_centroid(tmp_path):
    region = read_region_geojson(polygon_file(tmp_path / "r.geojson", FIELD))
    v = np.array(region.vertices)
    assert len(v) == 4
    assert np.abs(v.mean(axis=0)).max() < 0.05  # a rectangle's centroid is its mean
    assert 95 < v[:, 0].max() - v[:, 0].min() < 110  # 0.0015 deg of lon at 52.2 N
    assert 95 < v[:, 1].max() - v[:, 1].min() < 105  # 0.0009 deg of lat


def test_geodesic_and_planar_lengths_agree_over_a_1_km_field(tmp_path):
    """Over a 1 km field the flown path's length on the WGS84 ellipsoid (pyproj.Geod,
    from the written GeoJSON) matches the planar length to 1e-3 relative."""
    ring = square_km(52.2053, 0.1218, 1000.0)
    region = read_region_geojson(polygon_file(tmp_path / "r.geojson", ring))
    scenario = Scenario(sensors=200, region=region.vertices, origin=region.frame.origin)
    result = run_mission(scenario, get_planner("zcurve"), seed=1)
    assert result.path_length_m > 2000  # a path that crosses the field
    doc = json.loads(path_geojson(result, region.frame))
    line = doc["features"][0]
    lon, lat = np.array(line["geometry"]["coordinates"]).T
    geodesic = GEOD.line_length(lon, lat)
    assert abs(geodesic - result.path_length_m) / result.path_length_m < 1e-3
    assert line["properties"]["geodesic_length_m"] == pytest.approx(geodesic, rel=1e-7)
    # a naive frame (degrees scaled at the equator) would fail the same check
    naive = np.hypot(np.diff(lon) * 111_320, np.diff(lat) * 110_574).sum()
    assert abs(naive - geodesic) / geodesic > 1e-3


def test_round_trip_geojson_region_and_deployment(tmp_path):
    """Points in WGS84 -> mission -> estimates in WGS84 that land near the true points."""
    region_path = polygon_file(tmp_path / "r.geojson", FIELD)
    region = read_region_geojson(region_path)
    local = run_mission(Scenario(sensors=50, region=region.vertices),
                        get_planner("zcurve"), seed=4).true_positions
    lon, lat = region.frame.to_wgs84(local[:, 0], local[:, 1])
    dep = tmp_path / "sensors.geojson"
    dep.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"id": 100 + k},
         "geometry": {"type": "Point", "coordinates": [lon[k], lat[k]]}}
        for k in range(len(lon))]}))
    est_path, metrics_path = tmp_path / "est.geojson", tmp_path / "m.json"
    wpl, plan, kml_path = tmp_path / "m.waypoints", tmp_path / "m.plan", tmp_path / "m.kml"
    main(["run", "--planner", "ssedmag", "--region-geojson", str(region_path),
          "--deployment", str(dep), "--quiet", "--estimates-geojson", str(est_path),
          "--json", str(metrics_path), "--wpl", str(wpl), "--qgc-plan", str(plan),
          "--kml", str(kml_path)])
    # the flight files of the same run pass the flight-file checks
    from fastkml import kml
    from jsonschema import validate
    from pymavlink import mavwp

    from test_io_flight import PLAN_SCHEMA

    loader = mavwp.MAVWPLoader()
    assert loader.load(str(wpl)) >= 3
    validate(json.loads(plan.read_text()), PLAN_SCHEMA)
    kml.KML.parse(str(kml_path), strict=True, validate=True)
    import shapely

    from sedmag.world.flight import fence_polygon

    fence = np.array(json.loads(plan.read_text())["geoFence"]["polygons"][0]["polygon"])
    fx, fy = region.frame.to_local(fence[:, 1], fence[:, 0])
    drawn = shapely.Polygon(np.column_stack([fx, fy]))
    grown = fence_polygon(shapely.Polygon(region.vertices), 5.0)  # a geographic run's fence
    assert drawn.symmetric_difference(grown).area < 0.05
    m = json.loads(metrics_path.read_text())
    assert m["sensors"] == 50 and m["scenario"]["origin"] == list(region.frame.origin)
    est = json.loads(est_path.read_text())
    feats = est["features"]
    assert [f["properties"]["id"] for f in feats] == [100 + k for k in range(50)]
    for f, tlon, tlat in zip(feats, lon, lat, strict=True):
        p = f["properties"]
        assert p["true_lon"] == pytest.approx(tlon, abs=1e-8)  # the loaded truth
        assert p["true_lat"] == pytest.approx(tlat, abs=1e-8)
        if p["localized"]:
            elon, elat = f["geometry"]["coordinates"]
            _, _, d = GEOD.inv(elon, elat, tlon, tlat)
            assert d == pytest.approx(p["error_m"], abs=0.01)
            assert p["crlb_m"] > 0 and p["beacons_heard"] >= 3
        else:
            assert f["geometry"] is None and p["error_m"] is None
    errors = [f["properties"]["error_m"] for f in feats if f["properties"]["localized"]]
    assert np.sqrt(np.mean(np.square(errors))) == pytest.approx(m["rmse_m"], rel=1e-9)


def test_geojson_deployment_needs_an_origin_in_the_api(tmp_path):
    dep = tmp_path / "s.geojson"
    dep.write_text(json.dumps({"type": "Feature", "properties": {"id": 1},
                               "geometry": {"type": "Point", "coordinates": [0.1, 52.0]}}))
    with pytest.raises(ConfigError, match="origin"):
        run_mission(Scenario(deployment_file=str(dep)), get_planner("zcurve"), seed=0)


def test_cli_defaults_the_origin_to_the_points_centroid(tmp_path):
    frame = LocalFrame(52.2053, 0.1218)
    xy = np.array([[0.0, 0.0], [8.0, 0.0], [0.0, 8.0], [8.0, 8.0], [4.0, 12.0]])
    lon, lat = frame.to_wgs84(xy[:, 0] - 4.0, xy[:, 1] - 5.6)
    dep = tmp_path / "s.geojson"
    dep.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"id": k},
         "geometry": {"type": "Point", "coordinates": [lon[k], lat[k]]}} for k in range(5)]}))
    out = tmp_path / "m.json"
    main(["run", "--planner", "zcurve", "--deployment", str(dep), "--quiet", "--json",
          str(out)])
    origin = json.loads(out.read_text())["scenario"]["origin"]
    assert origin == pytest.approx([52.2053, 0.1218], abs=1e-9)


def test_estimates_geojson_needs_only_the_result(small_scenario):
    result = run_mission(small_scenario, get_planner("sedmag"), seed=0)
    doc = json.loads(estimates_geojson(result, LocalFrame(-33.8568, 151.2153)))
    assert len(doc["features"]) == 60
    assert doc["properties"]["origin_lat"] == -33.8568


@pytest.mark.parametrize("text, ok", [("52.2,0.12", True), ("-90,180", True),
                                      ("52.2", False), ("a,b", False), ("91,0", False),
                                      ("0,181", False), ("nan,0", False)])
def test_parse_origin(text, ok):
    if ok:
        assert parse_origin(text) == tuple(float(v) for v in text.split(","))
    else:
        with pytest.raises(ConfigError, match="origin"):
            parse_origin(text)


BAD_REGIONS = {
    "not-json": ("{nope", "not valid JSON"),
    "two-polygons": (json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon",
                                                           "coordinates": [FIELD]}}] * 2}),
        "exactly one Polygon"),
    "hole": (json.dumps({"type": "Polygon", "coordinates": [FIELD, FIELD[:4] + FIELD[:1]]}),
             "holes"),
    "bowtie": (json.dumps({"type": "Polygon", "coordinates": [[
        [0.12, 52.205], [0.1215, 52.2059], [0.1215, 52.205], [0.12, 52.2059],
        [0.12, 52.205]]]}), "not valid"),
    "latlon-swapped": (json.dumps({"type": "Polygon", "coordinates": [[
        [52.2, 100.0], [52.3, 100.0], [52.3, 100.1], [52.2, 100.0]]]}), "lon, lat"),
}


@pytest.mark.parametrize("kind", sorted(BAD_REGIONS))
def test_bad_region_files(tmp_path, kind):
    text, message = BAD_REGIONS[kind]
    f = tmp_path / "r.geojson"
    f.write_text(text)
    with pytest.raises(DeploymentError, match=message):
        read_region_geojson(f)


def test_bad_points_files(tmp_path):
    f = tmp_path / "s.geojson"
    f.write_text(json.dumps({"type": "Feature", "properties": {},
                             "geometry": {"type": "Point", "coordinates": [0.1, 52.0]}}))
    with pytest.raises(DeploymentError, match="integer 'id'"):
        read_points_geojson(f)
    f.write_text(json.dumps({"type": "Feature", "properties": {"id": 1},
                             "geometry": {"type": "LineString", "coordinates": [[0, 0]]}}))
    with pytest.raises(DeploymentError, match="not a Point"):
        read_points_geojson(f)


def run_cli(*args, cwd):
    proc = subprocess.run([sys.executable, "-m", "sedmag", "run", "--quiet", "--sensors", "30",
                           "--region-size", "40", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)
    return proc.returncode, proc.stderr


@pytest.mark.parametrize("args, message", [
    (["--origin", "abc", "--wpl", "m.waypoints"], "expected LAT,LON"),
    (["--origin", "95,0", "--kml", "m.kml"], "latitude 95.0"),
    (["--wpl", "m.waypoints"], "need geographic coordinates"),
    (["--estimates-geojson", "e.geojson", "--path-geojson", "p.geojson"],
     "--estimates-geojson, --path-geojson need geographic"),
    (["--region-geojson", "nope.geojson", "--origin", "1,1", "--kml", "m.kml"],
     "give --region-geojson or --region"),
    (["--kml", "/no/such/dir/m.kml", "--origin", "1,1"], "does not exist"),
    (["--energy-model", "jet"], "Invalid value for '--energy-model'"),
    (["--beacon-hover", "-1"], "beacon_hover_s=-1"),
    (["--acceleration", "0"], "accel_mps2=0.0"),
])
def test_bad_real_world_options_one_line_no_files(tmp_path, args, message):
    code, stderr = run_cli("--json", "m.json", "--html", "m.html", *args, cwd=tmp_path)
    assert code != 0
    assert len(stderr.strip().splitlines()) == 1, stderr
    assert stderr.startswith("sedmag: error: ") and message in stderr, stderr
    assert list(tmp_path.iterdir()) == []
