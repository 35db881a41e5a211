"""The README's flyable example, run as written: per-drone files under the item cap,
read back by pymavlink, a QGroundControl plan schema and fastkml, every item inside the
geofence, the geofence the region grown by 5 m (issue 21)."""

import json
import pathlib
import re
import shlex

import numpy as np
import shapely
from jsonschema import Draft202012Validator

from sedmag.cli import main
from sedmag.field.geojson import read_region_geojson
from sedmag.io.flight import CMD_TAKEOFF, CMD_WAYPOINT, DEFAULT_MAX_ITEMS
from sedmag.world.flight import fence_polygon
from test_io_flight import PLAN_SCHEMA

ROOT = pathlib.Path(__file__).parent.parent


def _readme_command() -> list[str]:
    text = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- flyable-example -->\n```sh\n(.*?)```", text, re.S).group(1)
    words = shlex.split(block.replace("\\\n", " "))
    assert words[0] == ".venv/bin/sedmag"
    return words[1:]


def test_the_readme_mission_can_be_flown(tmp_path, monkeypatch):
    from fastkml import kml
    from pymavlink import mavwp

    args = [str(ROOT / a) if a.startswith("examples/") else a for a in _readme_command()]
    monkeypatch.chdir(tmp_path)
    main(args)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["farm.drone0.plan", "farm.drone0.waypoints", "farm.drone1.plan",
                     "farm.drone1.waypoints", "farm.kml"]
    region = read_region_geojson(ROOT / "examples" / "farm.geojson")
    frame = region.frame
    fence = fence_polygon(shapely.Polygon(region.vertices), 5.0)
    homes = set()
    for k in range(2):
        plan = json.loads((tmp_path / f"farm.drone{k}.plan").read_text())
        assert not list(Draft202012Validator(PLAN_SCHEMA).iter_errors(plan))
        items = plan["mission"]["items"]
        assert 2 <= len(items) <= DEFAULT_MAX_ITEMS
        assert items[0]["command"] == CMD_TAKEOFF
        assert {i["command"] for i in items[1:]} == {CMD_WAYPOINT}
        assert all(i["Altitude"] == 20.0 for i in items)
        assert plan["mission"]["cruiseSpeed"] == 8.0
        lat, lon = np.array([i["params"][4:6] for i in items]).T
        x, y = frame.to_local(lon, lat)
        assert shapely.covers(fence.buffer(1e-3), shapely.points(np.column_stack([x, y]))).all()
        flat, flon = np.array(plan["geoFence"]["polygons"][0]["polygon"]).T
        drawn = shapely.Polygon(np.column_stack(frame.to_local(flon, flat)))
        assert drawn.symmetric_difference(fence).area < 0.05
        homes.add(tuple(plan["mission"]["plannedHomePosition"][:2]))
        loader = mavwp.MAVWPLoader()
        count = loader.load(str(tmp_path / f"farm.drone{k}.waypoints"))
        assert count == len(items) + 1  # home, then the same items
        assert all(loader.wp(i).z == 20.0 for i in range(1, count))
    assert len(homes) == 2  # each drone has its own home
    doc = kml.KML.parse(str(tmp_path / "farm.kml"), strict=True, validate=True)
    assert doc.features
