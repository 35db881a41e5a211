"""Fuzzing GeoJSON inputs (issue 20) with structure-aware hypothesis strategies: mostly
valid FeatureCollections of Points (deployments) and Polygons (regions) whose geometry
types, coordinates, ids, properties and nesting are mutated, written as JSON text (so
``NaN``, 5,000-digit integers and 100,000-deep nesting can be generated too).

The contract (docs/inputs.md): exit 0, or a refusal with exactly one ``sedmag: error:``
line that is not an internal error (never exit 70, never a traceback), and no output
file left, not even half-written; the input file is never changed. To stay fast, the
mission is replaced by a stand-in that builds the field from the file (every input check
runs) and stops; a few examples fly a real mission and check the output is whole.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import sedmag.field.build
import sedmag.world.mission
from contract import assert_refused, run_in_process

FAST = settings(max_examples=60, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow,
                                       HealthCheck.function_scoped_fixture])

#: The field of the valid cases: about 40 m x 40 m near Cambridge (UK).
LON0, LAT0 = 0.1207, 52.2054
ORIGIN = f"{LAT0},{LON0}"


class StopBeforeFlying(BaseException):  # noqa: N818 - a signal, not an error
    """Raised by the stand-in mission once the field was built: the inputs were accepted."""


def _build_only(scenario, planner, *, seed, **_):
    sedmag.field.build.build_deployment(scenario, np.random.default_rng(seed))
    raise StopBeforeFlying


@pytest.fixture
def build_only(monkeypatch):
    monkeypatch.setattr(sedmag.world.mission, "run_mission", _build_only)


class Raw(str):
    """JSON text put into the document as is (``NaN``, a 5,000-digit number, ...)."""


def to_text(doc: Any, wrap: int) -> str:
    """``doc`` as JSON, :class:`Raw` parts unquoted, inside ``wrap`` levels of arrays."""
    raws: list[str] = []

    def mark(v: Any) -> Any:
        if isinstance(v, Raw):
            raws.append(str(v))
            return f"@@RAW{len(raws) - 1}@@"
        if isinstance(v, dict):
            return {k: mark(x) for k, x in v.items()}
        if isinstance(v, list):
            return [mark(x) for x in v]
        return v

    text = json.dumps(mark(doc))
    for k, raw in enumerate(raws):
        text = text.replace(f'"@@RAW{k}@@"', raw)
    return "[" * wrap + text + "]" * wrap


# --- strategies -----------------------------------------------------------------------

odd_number = st.one_of(
    st.sampled_from([Raw("NaN"), Raw("Infinity"), Raw("-Infinity"), Raw("1e400"),
                     Raw("9" * 5000), Raw("-0"), Raw("1E-400")]),
    st.integers(-2**70, 2**70), st.floats(allow_nan=False, allow_infinity=False))
scalar = st.one_of(st.none(), st.booleans(), st.text(max_size=6), odd_number)
near_lon = st.floats(LON0 - 0.0002, LON0 + 0.0002)
near_lat = st.floats(LAT0 - 0.0002, LAT0 + 0.0002)
position = st.one_of(
    st.tuples(near_lon, near_lat).map(list),  # valid, most of the time
    st.tuples(near_lon, near_lat).map(list),
    st.tuples(near_lon, near_lat, st.floats(-10, 10)).map(list),
    st.tuples(near_lat, near_lon).map(list),  # swapped
    st.tuples(st.floats(-200, 200), st.floats(-100, 100)).map(list),  # anywhere, or beyond
    st.lists(st.one_of(scalar, near_lon), max_size=4),
    scalar,
    st.just([[LON0, LAT0]]),
)
ident = st.one_of(
    st.integers(0, 10**6), st.integers(0, 10**6),
    st.integers(-2**70, 2**70),
    st.sampled_from(["12", "-3", "1_000", "+1", " 1", "0x10", "1.0", "", "1e3",
                     "1000000000000000000000000000000", "9223372036854775808",
                     Raw("9" * 5000), Raw("1e3"), Raw("-0")]),
    scalar,
)
geometry_type = st.one_of(st.just("Point"), st.just("Point"),
                          st.sampled_from(["Polygon", "MultiPolygon", "LineString",
                                           "MultiPoint", "point", ""]), scalar)
properties = st.one_of(
    st.builds(lambda i, extra: {"id": i, **extra}, ident,
              st.dictionaries(st.sampled_from(["name", "x", "tags"]),
                              st.one_of(scalar, st.lists(scalar, max_size=3)), max_size=2)),
    st.just({}), st.none(), st.lists(scalar, max_size=2), scalar)


MUTATIONS = ["type", "coords", "id", "id_top", "props", "geometry", "feature", "drop",
             "duplicate"]


def valid_point(k: int) -> dict[str, Any]:
    """Sensor ``k`` of a connected 5-column grid, about 4 m apart."""
    return {"type": "Feature", "properties": {"id": k},
            "geometry": {"type": "Point", "coordinates": [LON0 + 0.00006 * (k % 5),
                                                          LAT0 + 0.00004 * (k // 5)]}}


def mutate(draw: st.DrawFn, f: Any, mutation: str) -> Any:
    if mutation == "type":
        f["geometry"]["type"] = draw(geometry_type)
    elif mutation == "coords":
        f["geometry"]["coordinates"] = draw(position)
    elif mutation == "id":
        f["properties"]["id"] = draw(ident)
    elif mutation == "id_top":
        del f["properties"]["id"]
        f["id"] = draw(ident)
    elif mutation == "props":
        f["properties"] = draw(properties)
    elif mutation == "geometry":
        f["geometry"] = draw(scalar)
    elif mutation == "feature":
        f = draw(scalar)
    elif mutation == "drop":
        del f[draw(st.sampled_from(["type", "geometry", "properties"]))]
    elif mutation == "duplicate":
        f["properties"]["id"] = 0
    return f


@st.composite
def deployment_doc(draw: st.DrawFn) -> Any:
    """A valid FeatureCollection of 1-10 sensors with at most two mutated features, in
    one of the shapes GeoJSON allows (or not)."""
    feats: list[Any] = [valid_point(k) for k in range(draw(st.integers(1, 10)))]
    for _ in range(draw(st.integers(0, 2))):
        k = draw(st.integers(0, len(feats) - 1))
        feats[k] = mutate(draw, valid_point(k), draw(st.sampled_from(MUTATIONS)))
    shape = draw(st.sampled_from(["collection"] * 6 + ["feature", "geometry", "bare",
                                                       "typeless", "empty"]))
    if shape == "feature":
        return feats[0]
    if shape == "geometry" and isinstance(feats[0], dict):
        return feats[0].get("geometry")
    if shape == "bare":
        return feats
    if shape == "typeless":
        return {"features": feats}
    if shape == "empty":
        return {"type": "FeatureCollection", "features": []}
    return {"type": "FeatureCollection", "features": feats}


@st.composite
def region_doc(draw: st.DrawFn) -> Any:
    d = 0.0003
    ring: list[Any] = [[LON0 - d, LAT0 - d], [LON0 + d, LAT0 - d], [LON0 + d, LAT0 + d],
                       [LON0 - d, LAT0 + d], [LON0 - d, LAT0 - d]]
    mutation = draw(st.sampled_from(["none", "none", "vertex", "collinear", "short",
                                     "bowtie", "far", "hole", "multi1", "multi2", "type",
                                     "rings", "open"]))
    rings: Any = [ring]
    gtype: Any = "Polygon"
    if mutation == "vertex":
        ring[draw(st.integers(0, 4))] = draw(position)
    elif mutation == "collinear":
        rings = [[[LON0, LAT0], [LON0 + d, LAT0 + d], [LON0 + 2 * d, LAT0 + 2 * d],
                  [LON0, LAT0]]]
    elif mutation == "short":
        rings = [ring[:draw(st.integers(0, 3))]]
    elif mutation == "bowtie":
        rings = [[ring[0], ring[2], ring[1], ring[3], ring[0]]]
    elif mutation == "far":
        rings = [[[lon + draw(st.sampled_from([1.0, 100.0])), lat] for lon, lat in ring]]
    elif mutation == "hole":
        rings = [ring, ring]
    elif mutation == "multi1":
        gtype, rings = "MultiPolygon", [[ring]]
    elif mutation == "multi2":
        gtype, rings = "MultiPolygon", [[ring], [[[lon + 0.01, lat] for lon, lat in ring]]]
    elif mutation == "type":
        gtype = draw(geometry_type)
    elif mutation == "rings":
        rings = draw(st.one_of(scalar, st.lists(scalar, max_size=3)))
    elif mutation == "open":
        rings = [ring[:-1]]
    geometry = {"type": gtype, "coordinates": rings}
    props = draw(st.one_of(st.just({"name": "field"}), properties))
    return draw(st.sampled_from([
        {"type": "FeatureCollection", "features": [{"type": "Feature", "properties": props,
                                                    "geometry": geometry}]},
        {"type": "Feature", "properties": props, "geometry": geometry},
        geometry,
        {"type": "FeatureCollection", "features": [
            {"type": "Feature", "properties": {}, "geometry": geometry}] * 2},
    ]))


wrap = st.sampled_from([0] * 12 + [1, 63, 64, 100_000])
#: The text's damage: none mostly, else cut in half, or random bytes instead.
damage = st.sampled_from(["none"] * 8 + ["cut", "bytes"])


@st.composite
def as_text(draw: st.DrawFn, doc: st.SearchStrategy[Any]) -> str:
    text = to_text(draw(doc), draw(wrap))
    kind = draw(damage)
    if kind == "cut":
        return text[:len(text) // 2]
    if kind == "bytes":
        return draw(st.binary(max_size=40)).decode("latin-1")
    return text


deployment_text = as_text(deployment_doc())
region_text = as_text(region_doc())
#: Where the output goes: a new file, or the input itself (must be refused).
output_name = st.sampled_from(["o.json"] * 6 + ["IN"])


def check(args: list[str], files: dict[str, str], cwd: Path) -> str:
    """Run ``sedmag args`` in ``cwd`` holding ``files``: accepted or refused cleanly, the
    inputs unchanged, no output left by a refusal."""
    for name, text in files.items():
        (cwd / name).write_text(text, encoding="utf-8", errors="surrogatepass")
    inputs = {name: (cwd / name).read_bytes() for name in files}
    before = set(os.listdir(cwd))
    try:
        code, _, stderr = run_in_process(args, cwd)
    except StopBeforeFlying:
        outcome = "accepted"
        assert set(os.listdir(cwd)) == before, "an output was written before the mission"
    else:
        outcome = "flown" if code == 0 else "refused"
        if code == 0:
            assert set(os.listdir(cwd)) - before <= {"o.json"}, stderr
            if (cwd / "o.json").exists():
                json.loads((cwd / "o.json").read_text())  # whole, not half-written
        else:
            assert_refused(code, stderr, before, cwd)
    for name, data in inputs.items():
        assert (cwd / name).read_bytes() == data, f"the input {name} was changed"
    event(outcome)
    return outcome


@FAST
@given(text=deployment_text, out=output_name, origin=st.booleans())
def test_geojson_deployments_keep_the_contract(build_only, text, out, origin):
    with tempfile.TemporaryDirectory() as tmp:
        args = ["run", "--quiet", "--planner", "zcurve", "--deployment", "d.geojson",
                "--json", "d.geojson" if out == "IN" else out]
        check(args + (["--origin", ORIGIN] if origin else []), {"d.geojson": text},
              Path(tmp))


@FAST
@given(text=region_text, out=output_name, origin=st.sampled_from([None, ORIGIN, "0,0"]))
def test_geojson_regions_keep_the_contract(build_only, text, out, origin):
    with tempfile.TemporaryDirectory() as tmp:
        args = ["run", "--quiet", "--planner", "zcurve", "--sensors", "8",
                "--region-geojson", "r.geojson", "--json",
                "r.geojson" if out == "IN" else out]
        check(args + (["--origin", origin] if origin else []), {"r.geojson": text},
              Path(tmp))


@settings(max_examples=8, deadline=None, derandomize=True)
@given(text=st.builds(to_text, deployment_doc(), st.just(0)))
def test_geojson_deployments_fly_or_are_refused_and_outputs_are_whole(text):
    with tempfile.TemporaryDirectory() as tmp:
        check(["run", "--quiet", "--planner", "zcurve", "--deployment", "d.geojson",
               "--json", "o.json"], {"d.geojson": text}, Path(tmp))


@settings(max_examples=150, deadline=None, derandomize=True)
@given(text=st.one_of(deployment_text, region_text))
def test_geojson_readers_raise_only_deployment_errors(text):
    from sedmag.core.errors import DeploymentError
    from sedmag.field.geojson import read_points_geojson, read_region_geojson

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "x.geojson"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        for read in (read_points_geojson, read_region_geojson):
            try:
                read(path)
            except DeploymentError as exc:
                assert "\n" not in str(exc)
