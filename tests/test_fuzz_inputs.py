"""Fuzzing the CLI's error contract with hypothesis: generated command lines and
deployment files are either accepted or refused cleanly (exit code != 0, exactly one
stderr line ``sedmag: error: ...`` that is not an internal error, no traceback, no
output file).

To stay fast, ``run_mission`` is replaced by a stand-in: it flies the real mission when
the field is small (at most 30 sensors); for a larger generated field it builds the
deployment (the input-dependent, bounded part, up to 300 sensors) and then flies the same
planner and radio/drone settings over a 12-sensor field instead, so a bad option that
slipped through validation still shows up as a crash. A smaller suite flies real, small
missions with every output.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import sedmag.field.build
import sedmag.world.mission
from contract import assert_refused, run_in_process
from sedmag.planners import planner_names, planner_options

FAST = settings(max_examples=200, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


class StopBeforeFlying(BaseException):  # noqa: N818 - a signal, not an error
    """Raised by the stand-in ``run_mission``: every input was accepted."""


_REAL_RUN_MISSION = sedmag.world.mission.run_mission


def _stand_in(scenario, planner, *, seed, **_):
    from sedmag.core.validation import check_planner_object, check_seed

    check_planner_object(planner)
    check_seed(seed)
    area = 1e4 if scenario.region is None else sedmag.core.config.polygon_area(scenario.region)
    count = scenario.sensors if scenario.density_per_m2 is None else \
        scenario.density_per_m2 * area
    if scenario.deployment_file is not None or count <= 30:
        return _REAL_RUN_MISSION(scenario, planner, seed=seed)
    if count <= 300:
        sedmag.field.build.build_deployment(scenario, np.random.default_rng(0))
    small = dataclasses.replace(scenario, sensors=12, density_per_m2=None,
                                region=((0.0, 0.0), (25.0, 0.0), (25.0, 25.0), (0.0, 25.0)))
    _REAL_RUN_MISSION(small, planner, seed=seed)
    raise StopBeforeFlying


@pytest.fixture
def parse_only(monkeypatch):
    monkeypatch.setattr(sedmag.world.mission, "run_mission", _stand_in)


def check_contract(args: list[str], cwd: Path) -> str:
    """Run ``args`` in ``cwd`` (empty but for inputs); 'accepted' or 'refused'."""
    before = set(os.listdir(cwd))
    try:
        code, _, stderr = run_in_process(args, cwd)
    except StopBeforeFlying:
        assert set(os.listdir(cwd)) == before
        event("accepted")
        return "accepted"
    if code == 0:
        assert set(os.listdir(cwd)) >= before
        event("flown")
        return "accepted"
    assert_refused(code, stderr, before, cwd)
    event("refused")
    return "refused"


# --- strategies -----------------------------------------------------------------------

_ALL_OPTIONS = sorted({o for name in planner_names() for o in planner_options(name)})

numbers_text = st.one_of(
    st.integers(-10**30, 10**30).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "1e308", "1e-320", "0", "-0", "1_0", "0x10",
                     "", " ", "abc", "1,2", "true", "null", "[1]", '"x"', "1e9", "NaN",
                     "Infinity", "2.5", "-1", "3"]),
)
small_valid = {
    "--sensors": st.integers(1, 25).map(str),
    "--region-size": st.floats(15, 40).map(lambda v: f"{v:.3f}"),
    "--seed": st.integers(0, 2**70).map(str),
    "--sigma": st.floats(0, 20).map(repr),
    "--altitude": st.floats(0, 12).map(repr),
    "--min-beacons": st.integers(3, 6).map(str),
    "--density": st.floats(0.001, 0.03).map(repr),
    "--drones": st.integers(1, 4).map(str),
}
value_for = {k: st.one_of(v, numbers_text) for k, v in small_valid.items()}
value_for["--planner"] = st.one_of(st.sampled_from(planner_names()), st.text(max_size=8))
value_for["--layout"] = st.sampled_from(["grown", "uniform", "clustered", "grid", ""])
value_for["--region"] = st.one_of(
    st.lists(st.tuples(numbers_text, numbers_text), min_size=0, max_size=6).map(
        lambda pts: " ".join(f"{x},{y}" for x, y in pts)),
    st.just("0,0 30,0 30,30 0,30"), st.text(max_size=20))
option_pair = st.tuples(
    st.one_of(st.sampled_from(_ALL_OPTIONS + ["name", "fake"]), st.text(max_size=6)),
    st.one_of(numbers_text, st.sampled_from(["scalable", "exact-dft", "spacing", "vertices",
                                             "false", "true"]))
).map(lambda kv: ["-o", f"{kv[0]}={kv[1]}"])
single = st.one_of(
    st.sampled_from(sorted(value_for)).flatmap(
        lambda k: value_for[k].map(lambda v: [k, v])),
    option_pair,
    st.sampled_from([["--quiet"], ["--json", "m.json"], ["--trace", "m.json"],
                     ["--plot", "p.png"], ["--plot", "p.txt"], ["--json", "."],
                     ["--bogus"], ["--sensors"], ["-o"]]),
)
command_lines = st.lists(single, max_size=6).map(lambda parts: [a for p in parts for a in p])


@FAST
@given(args=command_lines)
def test_run_command_lines_keep_the_contract(parse_only, args):
    with tempfile.TemporaryDirectory() as tmp:
        check_contract(["run", "--quiet", "--json", "out.json", "--trace", "out.csv", *args],
                       Path(tmp))


sweep_single = st.one_of(
    st.sampled_from(["--sensors", "--seeds", "--first-seed", "--workers", "--drones",
                     "--sigma", "--altitude"]).flatmap(
        lambda k: st.one_of(numbers_text, st.integers(-3, 3).map(str)).map(lambda v: [k, v])),
    st.sampled_from([["--planner", "nope"], ["--rows", "r.png"], ["--figure", "r.png"],
                     ["--figure", "f.txt"], ["--layout", "grid"]]),
)


@FAST
@given(args=st.lists(sweep_single, max_size=4).map(lambda ps: [a for p in ps for a in p]))
def test_sweep_command_lines_keep_the_contract(monkeypatch, args):
    import sedmag.study.runner

    def no_missions(study, store_dir, **_):
        raise StopBeforeFlying

    # sweep runs through the study runner (imported when the command runs); the contract
    # here is about the command line
    monkeypatch.setattr(sedmag.study.runner, "run_study", no_missions)
    with tempfile.TemporaryDirectory() as tmp:
        check_contract(["sweep", "--quiet", *args], Path(tmp))


# --- deployment files -----------------------------------------------------------------

coordinate = st.one_of(st.floats(-30, 30).map(lambda v: f"{v:.3f}"), numbers_text)
row = st.tuples(st.one_of(st.integers(-2**70, 2**70).map(str), numbers_text),
                coordinate, coordinate).flatmap(
    lambda f: st.sampled_from([" ", ",", "\t", ", "]).map(lambda sep: sep.join(f)))
grid_rows = st.integers(1, 12).map(
    lambda n: [f"{i} {3.0 * (i % 4):.1f} {3.0 * (i // 4):.1f}" for i in range(n)])
lines = st.one_of(
    st.lists(st.one_of(row, st.sampled_from(["# comment", "", "id,x,y", "id x", "x y z",
                                             "1 2 3 # c", "\ufeff1 0 0"])), max_size=8),
    grid_rows,
    st.tuples(grid_rows, row).map(lambda t: t[0] + [t[1]]),
)
file_bytes = st.one_of(
    lines.map(lambda ls: "\n".join(ls).encode("utf-8")),
    lines.map(lambda ls: ("\ufeff" + "\r\n".join(ls)).encode("utf-8")),
    lines.map(lambda ls: "\n".join(ls).encode("utf-16")),
    st.binary(max_size=64),
    st.text(max_size=40).map(lambda t: t.encode("utf-8", "surrogatepass")),
)


@FAST
@given(data=file_bytes)
def test_deployment_files_keep_the_contract(parse_only, data):
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "d.txt").write_bytes(data)
        check_contract(["run", "--quiet", "--deployment", "d.txt", "--json", "o.json"],
                       Path(tmp))


@settings(max_examples=300, deadline=None, derandomize=True)
@given(data=file_bytes)
def test_load_deployment_raises_only_deployment_errors(data):
    from sedmag.core.errors import DeploymentError
    from sedmag.field.files import load_deployment

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "d.txt"
        path.write_bytes(data)
        try:
            d = load_deployment(path, 12.59)
        except DeploymentError as exc:
            assert "\n" not in str(exc)
        else:
            assert d.positions.shape[1] == 2 and np.isfinite(d.positions).all()


# --- real (small) missions ------------------------------------------------------------

real_args = st.fixed_dictionaries({
    "--planner": st.sampled_from(planner_names()),
    "--sensors": st.integers(1, 15).map(str),
    "--region-size": st.floats(10, 30).map(lambda v: f"{v:.2f}"),
    "--seed": st.integers(0, 10**6).map(str),
    "--sigma": st.sampled_from(["0", "1.7", "3", "20"]),
    "--altitude": st.sampled_from(["0", "1", "5", "12"]),
    "--drones": st.sampled_from(["1", "2"]),
})


@settings(max_examples=25, deadline=None, derandomize=True)
@given(opts=real_args)
def test_small_real_missions_succeed_or_are_refused_cleanly(opts):
    args = [a for kv in opts.items() for a in kv]
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        outcome = check_contract(["run", "--quiet", "--json", "m.json", "--trace", "t.csv",
                                  *args], cwd)
        if outcome == "accepted":
            metrics = json.loads((cwd / "m.json").read_text())
            assert 0.0 <= metrics["localized_ratio"] <= 1.0
            assert math.isfinite(metrics["path_length_m"])
            assert (cwd / "t.csv").read_text().startswith("drone,step,x,y,event,target")
            assert sorted(os.listdir(cwd)) == ["m.json", "t.csv"]


# --- the Python API -------------------------------------------------------------------

any_value = st.one_of(st.none(), st.booleans(), st.integers(-10**20, 10**20),
                      st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=5),
                      st.lists(st.integers(), max_size=3), st.just(((0, 0), (5, 0), (0, 5))))


def _kwargs(names: list[str]):
    return st.dictionaries(st.sampled_from(names), any_value, max_size=4)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(data=st.data())
def test_api_constructors_raise_only_the_packages_errors(data):
    import dataclasses as dc

    from sedmag import DroneConfig, LocalizationConfig, RadioConfig, Scenario, SedmagError

    for cls in (Scenario, RadioConfig, DroneConfig, LocalizationConfig):
        names = [f.name for f in dc.fields(cls)]
        kwargs = data.draw(_kwargs(names), label=cls.__name__)
        try:
            cls(**kwargs)
        except SedmagError as exc:
            assert "\n" not in str(exc)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(name=st.sampled_from(planner_names()), data=st.data())
def test_planner_options_raise_only_the_packages_errors(name, data):
    from sedmag import SedmagError, get_planner

    kwargs = data.draw(_kwargs(planner_options(name) + ["name", "bogus"]))
    try:
        get_planner(name, **kwargs)
    except SedmagError as exc:
        assert "\n" not in str(exc)
