"""The README's Python examples run as written (SimPy-style: documented examples are
tests)."""

import json
import pathlib
import re

import numpy as np
import pytest

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_blocks_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README should show the Python API"
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
    assert "'planner': 'sedmag'" in capsys.readouterr().out  # the example prints metrics()


def test_readme_names_the_setup_commands():
    text = README.read_text()
    assert "make run" in text and "make test" in text


def test_real_world_python_example_runs(tmp_path, monkeypatch):
    """docs/real-world.md's Python example writes every file it names."""
    import shutil

    root = README.parent
    (tmp_path / "examples").mkdir()
    shutil.copy(root / "examples" / "field.geojson", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    text = (root / "docs" / "real-world.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "real-world.md", "exec"), namespace)
    for name in ("f.waypoints", "f.plan", "f.kml", "e.geojson", "p.geojson", "f.html"):
        assert (tmp_path / name).stat().st_size > 0, name
    _files_match_the_mission(tmp_path, namespace["result"], namespace["field"].frame)


def _within_1_cm(frame, lon, lat, x, y) -> None:
    """Degrees read from a file are within 1 cm of the mission's local points (x, y)."""
    fx, fy = frame.to_local(np.asarray(lon, float), np.asarray(lat, float))
    assert np.hypot(fx - np.asarray(x), fy - np.asarray(y)).max() < 0.01


def _files_match_the_mission(tmp_path, result, frame) -> None:
    """What the example wrote, read back by json, pymavlink and fastkml, holds the
    mission: one estimate per sensor where it was estimated, the flown path point for
    point, one flight item per stop (beacons sent at the point of the move before them
    cost no item of their own)."""
    from fastkml import kml
    from pymavlink import mavwp

    trace = [r for r in result.trace if r.drone == 0]
    assert all(r.drone == 0 for r in result.trace)  # one drone: one flight file each
    flown = np.array([(r.x, r.y) for r in trace])
    stops = [trace[k] for k in range(1, len(trace))
             if not (trace[k].event == "beacon" and (trace[k].x, trace[k].y)
                     == (trace[k - 1].x, trace[k - 1].y))]
    stop_xy = np.array([(r.x, r.y) for r in stops])

    estimates = json.loads((tmp_path / "e.geojson").read_text())
    features = estimates["features"]
    assert [f["properties"]["id"] for f in features] == [int(i) for i in result.ids]
    assert len(features) == result.sensors
    lon, lat = np.array([f["geometry"]["coordinates"] for f in features]).T
    _within_1_cm(frame, lon, lat, *result.estimates.T)
    assert [f["properties"]["localized"] for f in features] == result.localized.tolist()

    path = json.loads((tmp_path / "p.geojson").read_text())["features"]
    line, points = path[0], path[1:]
    assert line["geometry"]["type"] == "LineString"
    assert line["properties"]["beacon_points"] == result.beacon_points
    assert line["properties"]["path_length_m"] == pytest.approx(result.path_length_m)
    lon, lat = np.array(line["geometry"]["coordinates"]).T
    assert lon.size == len(trace)  # every trace row, in order
    _within_1_cm(frame, lon, lat, *flown.T)
    beacons = np.array([(r.x, r.y) for r in trace if r.event == "beacon"])
    assert len(points) == result.beacon_points == len(beacons)
    assert [f["properties"]["order"] for f in points] == list(range(1, len(points) + 1))
    lon, lat = np.array([f["geometry"]["coordinates"] for f in points]).T
    _within_1_cm(frame, lon, lat, *beacons.T)

    loader = mavwp.MAVWPLoader()
    assert loader.load(str(tmp_path / "f.waypoints")) == 2 + len(stops)  # home, take-off
    wpl = [loader.wp(k) for k in range(2, loader.count())]
    _within_1_cm(frame, [w.y for w in wpl], [w.x for w in wpl], *stop_xy.T)
    _within_1_cm(frame, [loader.wp(0).y], [loader.wp(0).x], *flown[:1].T)

    plan = json.loads((tmp_path / "f.plan").read_text())["mission"]
    items = plan["items"]
    assert len(items) == 1 + len(stops)  # take-off, then the stops
    lat, lon = np.array([i["params"][4:6] for i in items[1:]]).T
    _within_1_cm(frame, lon, lat, *stop_xy.T)
    home_lat, home_lon = plan["plannedHomePosition"][:2]
    _within_1_cm(frame, [home_lon], [home_lat], *flown[:1].T)

    doc = kml.KML.from_string((tmp_path / "f.kml").read_bytes())
    lines = [p for p in _placemarks(doc) if type(p.geometry).__name__ == "LineString"]
    assert len(lines) == 1
    coords = np.array(lines[0].geometry.coords)
    assert len(coords) == 1 + len(stops)
    _within_1_cm(frame, coords[:, 0], coords[:, 1], *np.vstack([flown[:1], stop_xy]).T)


def _placemarks(node):
    for child in getattr(node, "features", []) or []:
        if type(child).__name__ == "Placemark":
            yield child
        yield from _placemarks(child)
