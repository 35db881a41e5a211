"""Issue 20, GeoJSON: depth and position caps checked before parsing, ids beyond 64 bits
or written like ``"1_000"``, zero-area and MultiPolygon regions, points beyond the local
frame's accurate reach. Each case failed on the main branch (exit 70, a RecursionError,
a silent wrong reading, or a slow, unclear refusal)."""

from __future__ import annotations

import json
import os

import pytest

from contract import assert_refused, run_in_process
from sedmag.core.errors import DeploymentError
from sedmag.field.frame import MAX_FRAME_DISTANCE_M, LocalFrame
from sedmag.field.geojson import MAX_DEPTH, read_points_geojson, read_region_geojson

RING = [[0.1200, 52.2050], [0.1215, 52.2050], [0.1215, 52.2059], [0.1200, 52.2059],
        [0.1200, 52.2050]]
ORIGIN = ["--origin", "52.2054,0.1207"]


def points(*features):
    return json.dumps({"type": "FeatureCollection", "features": list(features)})


def point(ident, lon=0.1207, lat=52.2054, where="properties"):
    f = {"type": "Feature", "geometry": {"type": "Point", "coordinates": [lon, lat]},
         "properties": {}}
    if where == "properties":
        f["properties"]["id"] = ident
    else:
        f["id"] = ident
    return f


def run_refused(tmp_path, files, args, message):
    for name, text in files.items():
        (tmp_path / name).write_text(text) if isinstance(text, str) else \
            (tmp_path / name).write_bytes(text)
    before = set(os.listdir(tmp_path))
    code, _, stderr = run_in_process(["run", "--quiet", "--planner", "zcurve", *args],
                                     tmp_path)
    assert code != 70, stderr
    assert_refused(code, stderr, before, tmp_path, message)
    return stderr


DEEP = "[" * 100_000 + "]" * 100_000


@pytest.mark.parametrize("option", ["--deployment", "--region-geojson"])
def test_geojson_nested_100000_deep_is_a_clear_error(tmp_path, option):
    run_refused(tmp_path, {"x.geojson": DEEP}, [option, "x.geojson", *ORIGIN],
                f"nested 100000 levels deep; a GeoJSON input is at most {MAX_DEPTH} deep")


def test_depth_is_counted_outside_strings_only(tmp_path):
    f = tmp_path / "d.geojson"
    f.write_text(points({**point(1), "properties": {"id": 1, "note": "[" * 5000 + '\\"{'}}))
    ids, _ = read_points_geojson(f)
    assert list(ids) == [1]


def test_a_million_and_one_points_are_refused_fast_naming_the_cap(tmp_path, monkeypatch):
    body = ",".join('{"geometry":{"type":"Point","coordinates":[0.1,52.2]},"id":' + str(k)
                    + "}" for k in range(1_000_001))
    (tmp_path / "big.geojson").write_text('{"type":"FeatureCollection","features":['
                                          + body + "]}")
    assert os.path.getsize(tmp_path / "big.geojson") < 64 * 2**20  # under the size cap
    # refused by the prescan, before the JSON parser builds a million features (the main
    # branch parsed them all, 60 s): work counted by a parser that must not be called
    import types

    import sedmag.field.geojson as geojson

    def parser_called(*args, **kwargs):
        raise AssertionError("the JSON parser ran on a file the prescan should refuse")

    monkeypatch.setattr(geojson, "json", types.SimpleNamespace(
        loads=parser_called, JSONDecodeError=json.JSONDecodeError))
    stderr = run_refused(tmp_path, {}, ["--deployment", "big.geojson", *ORIGIN],
                         "more than 1000000 positions")
    assert "MAX_POSITIONS" in stderr and "components" not in stderr


@pytest.mark.parametrize("ident, where", [
    (10**30, "properties"), ("1000000000000000000000000000000", "properties"),
    (2**63, "properties"), (str(-2**63 - 1), "properties"), (10**30, "feature"),
    ("DIGITS", "properties")])
def test_ids_beyond_64_bits_are_refused(tmp_path, ident, where):
    text = points(point(ident, where=where), point(2, lon=0.1208))
    # 5,000 digits: more than Python converts to int (4,300), written by hand
    text = text.replace('"DIGITS"', "9" * 5000)
    run_refused(tmp_path, {"d.geojson": text}, ["--deployment", "d.geojson", *ORIGIN],
                "does not fit a 64-bit integer")


@pytest.mark.parametrize("ident", ["1_000", "+1", " 1", "0x10", "1.0", "", "1e3"])
def test_ids_written_unlike_a_decimal_integer_are_refused(tmp_path, ident):
    run_refused(tmp_path, {"d.geojson": points(point(ident), point(2, lon=0.1208))},
                ["--deployment", "d.geojson", *ORIGIN], "is not a decimal integer")


def test_decimal_string_ids_and_64_bit_extremes_are_read(tmp_path):
    f = tmp_path / "d.geojson"
    f.write_text(points(point("-12"), point(2**63 - 1, lon=0.1208),
                        point(str(-2**63), lon=0.1209)))
    ids, _ = read_points_geojson(f)
    assert list(ids) == [-12, 2**63 - 1, -2**63]


@pytest.mark.parametrize("coords", [["0.1", "52.2"], [True, 52.2], [0.1], {"a": 1},
                                    [0.1, 52.2, 0, 0], "x"])
def test_positions_that_are_not_numbers_are_refused(tmp_path, coords):
    f = point(1)
    f["geometry"]["coordinates"] = coords
    run_refused(tmp_path, {"d.geojson": points(f)}, ["--deployment", "d.geojson", *ORIGIN],
                "bad position")


@pytest.mark.parametrize("props", [[1], "x", 3])
def test_properties_that_are_not_an_object_are_refused(tmp_path, props):
    f = point(1)
    f["properties"] = props
    run_refused(tmp_path, {"d.geojson": points(f)}, ["--deployment", "d.geojson", *ORIGIN],
                "'properties' must be an object")


def test_a_zero_area_region_is_refused(tmp_path):
    line = {"type": "Polygon", "coordinates": [[[0.1200, 52.2050], [0.1205, 52.2053],
                                                [0.1210, 52.2056], [0.1200, 52.2050]]]}
    run_refused(tmp_path, {"r.geojson": json.dumps(line)}, ["--region-geojson", "r.geojson"],
                "zero area")


def test_a_thin_but_real_region_is_kept(tmp_path):
    strip = {"type": "Polygon", "coordinates": [[[0.1200, 52.2050], [0.1350, 52.2050],
                                                 [0.1350, 52.20501], [0.1200, 52.20501],
                                                 [0.1200, 52.2050]]]}  # ~1 km x 1.1 m
    (tmp_path / "r.geojson").write_text(json.dumps(strip))
    assert read_region_geojson(tmp_path / "r.geojson")


def test_a_multipolygon_of_one_polygon_is_accepted(tmp_path):
    (tmp_path / "m.geojson").write_text(json.dumps({"type": "MultiPolygon",
                                                    "coordinates": [[RING]]}))
    (tmp_path / "p.geojson").write_text(json.dumps({"type": "Polygon", "coordinates": [RING]}))
    assert read_region_geojson(tmp_path / "m.geojson") == \
        read_region_geojson(tmp_path / "p.geojson")
    code, _, stderr = run_in_process(["run", "--quiet", "--planner", "zcurve", "--sensors",
                                      "10", "--region-geojson", "m.geojson"], tmp_path)
    assert code == 0, stderr


def test_a_multipolygon_of_two_polygons_says_so(tmp_path):
    other = [[lon + 0.01, lat] for lon, lat in RING]
    run_refused(tmp_path, {"m.geojson": json.dumps({"type": "MultiPolygon",
                                                    "coordinates": [[RING], [other]]})},
                ["--region-geojson", "m.geojson"], "found a MultiPolygon of 2 polygons")


def test_points_at_longitude_100_about_origin_0_0_are_refused(tmp_path):
    text = points(point(1, lon=100.0, lat=0.0), point(2, lon=100.00003, lat=0.0))
    stderr = run_refused(tmp_path, {"d.geojson": text},
                         ["--deployment", "d.geojson", "--origin", "0,0"],
                         "the local frame keeps its accuracy only within 100 km")
    assert "[100, 0]" in stderr


def test_a_region_far_from_the_given_origin_is_refused(tmp_path):
    run_refused(tmp_path, {"r.geojson": json.dumps({"type": "Polygon", "coordinates": [RING]})},
                ["--region-geojson", "r.geojson", "--origin", "0,0"], "within 100 km")


def test_the_frame_keeps_its_stated_accuracy_within_the_cap():
    from pyproj import Geod

    geod, frame, worst = Geod(ellps="WGS84"), LocalFrame(0.0, 0.0), 0.0
    for az0 in range(0, 360, 30):
        lon0, lat0, _ = geod.fwd(0, 0, az0, MAX_FRAME_DISTANCE_M - 20)
        for az in range(0, 180, 30):
            lon1, lat1, _ = geod.fwd(lon0, lat0, az, 10.0)
            x, y = frame.to_local_checked([lon0, lon1], [lat0, lat1], "t")
            worst = max(worst, abs(float(((x[1] - x[0]) ** 2 + (y[1] - y[0]) ** 2) ** 0.5)
                                   - 10.0) / 10.0)
    assert worst <= 4.2e-5  # docs/inputs.md
    with pytest.raises(Exception, match="within 100 km"):
        frame.to_local_checked(*geod.fwd(0, 0, 45, MAX_FRAME_DISTANCE_M * 1.01)[:2], "t")


def test_geojson_refusals_are_deployment_errors(tmp_path):
    f = tmp_path / "d.geojson"
    f.write_text(DEEP)
    with pytest.raises(DeploymentError, match="nested"):
        read_points_geojson(f)
    with pytest.raises(DeploymentError, match="nested"):
        read_region_geojson(f)
