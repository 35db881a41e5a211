"""Flight files: MAVLink WPL read back by pymavlink, QGroundControl .plan validated
against a JSON schema of QGC's plan format, KML parsed and schema-checked by fastkml."""

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from jsonschema import Draft202012Validator
from pyproj import Geod

from sedmag import Scenario, get_planner, run_mission
from sedmag.cli import main
from sedmag.core.errors import ConfigError
from sedmag.field.frame import LocalFrame
from sedmag.io.flight import (
    CMD_LOITER_TIME,
    CMD_TAKEOFF,
    CMD_WAYPOINT,
    flight_files,
    mission_items,
    per_drone_paths,
    qgc_plan_text,
    split_legs,
    wpl_text,
)
from sedmag.io.mission_files import mission_outputs, save_mission

GEOD = Geod(ellps="WGS84")
FRAME = LocalFrame(52.2053, 0.1218)  # Cambridge, UK

#: QGroundControl's plan file (plan version 1, mission version 2), as its developer
#: guide describes it: the fields QGC reads, with their types.
SIMPLE_ITEM = {
    "type": "object",
    "required": ["type", "command", "frame", "params", "autoContinue", "doJumpId"],
    "properties": {
        "type": {"const": "SimpleItem"},
        "command": {"type": "integer", "minimum": 0},
        "frame": {"type": "integer", "minimum": 0},
        "params": {"type": "array", "minItems": 7, "maxItems": 7,
                   "items": {"type": ["number", "null"]}},
        "autoContinue": {"type": "boolean"},
        "doJumpId": {"type": "integer", "minimum": 1},
        "Altitude": {"type": "number"},
        "AltitudeMode": {"type": "integer", "enum": [0, 1, 2, 3]},
        "AMSLAltAboveTerrain": {"type": ["number", "null"]},
    },
}
LATLON = {"type": "array", "minItems": 2, "maxItems": 2,
          "prefixItems": [{"type": "number", "minimum": -90, "maximum": 90},
                          {"type": "number", "minimum": -180, "maximum": 180}]}
PLAN_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "type": "object",
    "required": ["fileType", "version", "groundStation", "mission", "geoFence",
                 "rallyPoints"],
    "properties": {
        "fileType": {"const": "Plan"},
        "version": {"const": 1},
        "groundStation": {"type": "string"},
        "mission": {
            "type": "object",
            "required": ["version", "firmwareType", "vehicleType", "cruiseSpeed",
                         "hoverSpeed", "plannedHomePosition", "items"],
            "properties": {
                "version": {"const": 2},
                "firmwareType": {"type": "integer"},
                "vehicleType": {"type": "integer"},
                "globalPlanAltitudeMode": {"type": "integer"},
                "cruiseSpeed": {"type": "number", "exclusiveMinimum": 0},
                "hoverSpeed": {"type": "number", "exclusiveMinimum": 0},
                "plannedHomePosition": {
                    "type": "array", "minItems": 3, "maxItems": 3,
                    "prefixItems": [{"type": "number", "minimum": -90, "maximum": 90},
                                    {"type": "number", "minimum": -180, "maximum": 180},
                                    {"type": "number"}]},
                "items": {"type": "array", "minItems": 1, "items": SIMPLE_ITEM},
            },
        },
        "geoFence": {
            "type": "object", "required": ["version", "polygons", "circles"],
            "properties": {
                "version": {"const": 2},
                "polygons": {"type": "array", "items": {
                    "type": "object", "required": ["polygon", "inclusion", "version"],
                    "properties": {"inclusion": {"type": "boolean"},
                                   "version": {"const": 1},
                                   "polygon": {"type": "array", "minItems": 3,
                                               "items": LATLON}}}},
                "circles": {"type": "array"},
            },
        },
        "rallyPoints": {"type": "object", "required": ["version", "points"],
                        "properties": {"version": {"const": 2},
                                       "points": {"type": "array"}}},
    },
}


@pytest.fixture(scope="module")
def mission():
    """A dynamic planner's mission: re-asks give several beacons at one point."""
    return run_mission(Scenario(sensors=60, region=((-50.0, -50.0), (50.0, -50.0),
                                                    (50.0, 50.0), (-50.0, 50.0)),
                                origin=FRAME.origin),
                       get_planner("ssedmag"), seed=3)


def _stops(rows):
    """The trace's points as the compact files write them: (x, y, beacons sent there),
    a beacon at the point of the item before it counted on that item."""
    stops = []
    for k in range(1, len(rows)):
        r = rows[k]
        if r.event == "beacon" and stops and tuple(stops[-1][:2]) == (r.x, r.y):
            stops[-1][2] += 1
        else:
            stops.append([r.x, r.y, int(r.event == "beacon")])
    return stops


def test_wpl_loads_in_pymavlink_with_every_point_within_1_cm(mission, tmp_path):
    from pymavlink import mavwp

    path = tmp_path / "m.waypoints"
    path.write_text(wpl_text(mission, FRAME))
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == loader.count()
    rows = [r for r in mission.trace if r.drone == 0]
    stops = _stops(rows)
    assert loader.count() == 1 + 1 + len(stops)  # home, take-off, one item per stop
    assert len(stops) < len(rows) - 1  # beacons cost no items of their own
    lon, lat = FRAME.to_wgs84([s[0] for s in stops], [s[1] for s in stops])
    home, takeoff = loader.wp(0), loader.wp(1)
    assert (home.command, home.frame) == (CMD_WAYPOINT, 0)
    assert (takeoff.command, takeoff.z) == (CMD_TAKEOFF, 1.0)
    hover = mission.scenario["beacon_hover_s"]
    for k, (_, _, beacons) in enumerate(stops):
        item = loader.wp(k + 2)
        _, _, d = GEOD.inv(item.y, item.x, lon[k], lat[k])
        assert d < 0.01
        assert item.frame == 3 and item.z == pytest.approx(1.0)
        assert item.command == CMD_WAYPOINT
        assert item.param1 == pytest.approx(beacons * hover)
    held = sum(round(loader.wp(i).param1 / hover) for i in range(2, loader.count()))
    assert held == sum(r.event == "beacon" for r in rows)


def test_beacon_as_loiter_writes_a_loiter_item_per_beacon(mission, tmp_path):
    from pymavlink import mavwp

    path = tmp_path / "m.waypoints"
    path.write_text(wpl_text(mission, FRAME, beacon_as_loiter=True))
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    rows = [r for r in mission.trace if r.drone == 0]
    assert loader.count() == 1 + 1 + len(rows) - 1  # home, take-off, then one per row
    for k in range(1, len(rows)):
        item = loader.wp(k + 1)
        if rows[k].event == "beacon":
            assert item.command == CMD_LOITER_TIME
            assert item.param1 == pytest.approx(mission.scenario["beacon_hover_s"])
        else:
            assert item.command == CMD_WAYPOINT and item.param1 == 0
    beacons = sum(loader.wp(i).command == CMD_LOITER_TIME for i in range(loader.count()))
    assert beacons == mission.beacon_points


def test_a_long_mission_is_split_into_legs_under_the_item_cap(mission):
    home, items = mission_items(mission, FRAME)
    cap = 7
    legs = split_legs(items, cap)
    assert len(legs) > 2 and all(len(leg) <= cap for leg in legs)
    assert [it for it in legs[0]] == items[:cap]
    flat = legs[0] + [it for leg in legs[1:] for it in leg[1:]]
    assert flat == items  # nothing lost, nothing repeated but the legs' take-offs
    for before, leg in zip(legs, legs[1:], strict=False):
        assert leg[0].command == CMD_TAKEOFF
        assert (leg[0].lat, leg[0].lon, leg[0].alt) == (before[-1].lat, before[-1].lon,
                                                        before[-1].alt)
    assert split_legs(items, len(items)) == [items]
    assert split_legs(items, None) == [items]
    with pytest.raises(ConfigError, match="at least 2"):
        split_legs(items, 1)
    files = flight_files(mission, FRAME, "m.plan", "qgc_plan", max_items=cap)
    assert [p.name for p, _ in files] == ["m.plan"] + [f"m.leg{k}.plan"
                                                       for k in range(2, len(legs) + 1)]
    for (_, text), leg in zip(files, legs, strict=True):
        plan = json.loads(text)
        assert len(plan["mission"]["items"]) == len(leg)
        assert plan["mission"]["plannedHomePosition"][:2] == [round(home.lat, 9),
                                                              round(home.lon, 9)]
        assert not list(Draft202012Validator(PLAN_SCHEMA).iter_errors(plan))


def test_the_cli_splits_flight_files_per_drone_and_leg(tmp_path, capsys):
    plan = tmp_path / "m.plan"
    main(["run", "--planner", "zcurve", "--drones", "2", "--sensors", "80", "--quiet",
          "--origin", "52.2053,0.1218", "--qgc-plan", str(plan), "--max-items", "20"])
    names = sorted(p.name for p in tmp_path.iterdir())
    assert "m.drone0.plan" in names and "m.drone1.leg2.plan" in names
    for name in names:
        items = json.loads((tmp_path / name).read_text())["mission"]["items"]
        assert 2 <= len(items) <= 20
    assert "split into legs" in capsys.readouterr().err


def test_wpl_keeps_more_than_pymavlinks_six_decimals(mission, tmp_path):
    """pymavlink's own save() rounds to 6 decimals (~0.1 m); our file keeps ~0.1 mm."""
    from pymavlink import mavwp

    path = tmp_path / "m.waypoints"
    path.write_text(wpl_text(mission, FRAME))
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    resaved = tmp_path / "resaved.waypoints"
    loader.save(str(resaved))
    again = mavwp.MAVWPLoader()
    again.load(str(resaved))
    worst = max(GEOD.inv(loader.wp(i).y, loader.wp(i).x, again.wp(i).y, again.wp(i).x)[2]
                for i in range(loader.count()))
    assert worst > 0.01  # pymavlink's writer moves points by centimetres


def test_qgc_plan_validates_against_the_schema(mission):
    plan = json.loads(qgc_plan_text(mission, FRAME))
    errors = list(Draft202012Validator(PLAN_SCHEMA).iter_errors(plan))
    assert not errors, errors[0].message
    items = plan["mission"]["items"]
    rows = [r for r in mission.trace if r.drone == 0]
    assert len(items) == 1 + len(_stops(rows))  # take-off, then one item per stop
    assert [i["doJumpId"] for i in items] == list(range(1, len(items) + 1))
    assert {i["command"] for i in items[1:]} == {CMD_WAYPOINT}
    hover = mission.scenario["beacon_hover_s"]
    assert sum(round(i["params"][0] / hover) for i in items) == mission.beacon_points
    home = plan["mission"]["plannedHomePosition"]
    _, _, d = GEOD.inv(home[1], home[0], *FRAME.to_wgs84(rows[0].x, rows[0].y))
    assert d < 0.01
    fence = plan["geoFence"]["polygons"][0]
    assert fence["inclusion"] and len(fence["polygon"]) == len(mission.region)
    assert plan["mission"]["cruiseSpeed"] == 2.0


def test_schema_rejects_a_broken_plan(mission):
    """The schema is not vacuous: a plan with a bad item fails it."""
    plan = json.loads(qgc_plan_text(mission, FRAME))
    plan["mission"]["items"][0]["params"] = [0, 0, 0]
    assert list(Draft202012Validator(PLAN_SCHEMA).iter_errors(plan))


def test_kml_parses_and_validates(mission, tmp_path):
    from fastkml import kml

    path = tmp_path / "m.kml"
    (text,) = [c for _, c in mission_outputs(mission, frame=FRAME, kml=path)]
    path.write_text(text)
    doc = kml.KML.parse(str(path), strict=True, validate=True)  # OGC KML 2.2 schema
    assert doc.features[0].name == f"sedmag ssedmag seed {mission.seed}"
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    root = ET.parse(path).getroot()
    line = root.find(".//k:Placemark[k:name='drone 0 path']/k:LineString", ns)
    assert line.find("k:altitudeMode", ns).text == "relativeToGround"
    coords = [tuple(map(float, c.split(","))) for c in line.find("k:coordinates", ns)
              .text.split()]
    rows = [r for r in mission.trace if r.drone == 0]
    # the path keeps each distinct point once (a beacon row repeats its move's point)
    distinct = [r for k, r in enumerate(rows)
                if k == 0 or (r.x, r.y) != (rows[k - 1].x, rows[k - 1].y)]
    assert len(coords) == len(distinct)
    lon, lat = FRAME.to_wgs84(rows[-1].x, rows[-1].y)
    assert GEOD.inv(coords[-1][0], coords[-1][1], lon, lat)[2] < 0.01
    beacons = root.findall(".//k:Folder[k:name='drone 0 beacon points']/k:Placemark", ns)
    assert len(beacons) == mission.beacon_points
    estimates = root.findall(".//k:Folder[k:name='sensor estimates']/k:Placemark", ns)
    assert len(estimates) == int(mission.localized.sum())


def test_several_drones_give_one_wpl_and_plan_per_drone(tmp_path):
    out = tmp_path / "m.waypoints"
    plan = tmp_path / "m.plan"
    main(["run", "--planner", "zcurve", "--drones", "4", "--sensors", "80", "--quiet",
          "--origin", "52.2053,0.1218", "--wpl", str(out), "--qgc-plan", str(plan)])
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted([f"m.drone{k}.waypoints" for k in range(4)]
                           + [f"m.drone{k}.plan" for k in range(4)])
    assert per_drone_paths(out, 1) == [out]
    homes = {(tmp_path / f"m.drone{k}.waypoints").read_text().splitlines()[1]
             for k in range(4)}
    assert len(homes) == 4  # every drone takes off in its own sector


def test_api_writes_the_same_bytes_as_the_cli(tmp_path):
    cli_dir, api_dir = tmp_path / "cli", tmp_path / "api"
    cli_dir.mkdir()
    api_dir.mkdir()
    names = {"wpl": "m.waypoints", "qgc_plan": "m.plan", "kml": "m.kml",
             "estimates_geojson": "e.geojson", "path_geojson": "p.geojson"}
    main(["run", "--planner", "sedmag", "--sensors", "40", "--region-size", "50", "--seed",
          "5", "--quiet", "--origin", "-33.8568,151.2153",
          *[a for k, n in names.items() for a in ("--" + k.replace("_", "-"),
                                                  str(cli_dir / n))]])
    result = run_mission(Scenario(sensors=40, region=((0.0, 0.0), (50.0, 0.0), (50.0, 50.0),
                                                      (0.0, 50.0)),
                                  origin=(-33.8568, 151.2153), fence_margin_m=5.0),
                       get_planner("sedmag"), seed=5)  # the CLI fences geographic missions
    save_mission(result, frame=LocalFrame(-33.8568, 151.2153),
                 **{k: api_dir / n for k, n in names.items()})
    for n in names.values():
        assert (cli_dir / n).read_bytes() == (api_dir / n).read_bytes(), n


def test_flight_files_do_not_depend_on_anything_but_the_trace(mission):
    """Same trace, region and altitude -> same file, whatever produced the trace."""
    again = run_mission(Scenario(sensors=60, region=((-50.0, -50.0), (50.0, -50.0),
                                                     (50.0, 50.0), (-50.0, 50.0)),
                                 origin=FRAME.origin), get_planner("ssedmag"), seed=3)
    assert wpl_text(again, FRAME) == wpl_text(mission, FRAME)
    assert np.isfinite([r.x for r in again.trace]).all()
