"""Your own planner, first class (issue 23, items 1 and 2): registered, named by import
reference, given to ``sweep`` / studies / ``check_planner`` as an object, and checked
when defined in a script's ``__main__``."""

import json
import subprocess
import sys
import textwrap
from dataclasses import dataclass

import pytest

from contract import run_in_process
from sedmag import PlannerError, get_planner, planner_names, register_planner, sweep
from sedmag.planners import unregister_planner
from sedmag.protocol import Beacon, Hello, MoveTo
from sedmag.study.store import canonical_rows

SMALL = {"region_size": 40.0}


@dataclass(frozen=True)
class Corners:
    """Fly the sector's corners (and its centre, ``centre=True``) and beacon at each."""

    name: str = "corners"
    centre: bool = False

    def plan(self, brief, rng):
        yield Hello()
        points = list(brief.sector)
        if self.centre:
            points.append(brief.start)
        for x, y in points:
            yield MoveTo(x, y)
            yield Beacon(brief.sensor_range_m)


@pytest.fixture
def registered():
    names = []

    def add(name, factory, **kw):
        register_planner(name, factory, **kw)
        names.append(name)

    yield add
    for n in names:
        unregister_planner(n)


def test_a_registered_planner_is_a_name_everywhere(registered):
    registered("corners", Corners)
    assert "corners" in planner_names()
    planner = get_planner("corners", centre=True)
    assert planner == Corners(centre=True)
    with pytest.raises(PlannerError, match="has no option 'bogus'; valid options: centre"):
        get_planner("corners", bogus=1)


@pytest.mark.parametrize("name, factory, message", [
    ("sedmag", Corners, "'sedmag' is a built-in planner"),
    ("a:b", Corners, "no ':'"),
    ("", Corners, "use letters"),
    ("x", 42, "42 is not a planner factory"),
    ("x", dict, "builtins.dict is not a planner"),
    ("x", Corners(), "is a planner instance, not a factory"),
])
def test_register_refuses_with_one_line(name, factory, message):
    with pytest.raises(PlannerError, match=message) as info:
        register_planner(name, factory)
    assert "\n" not in str(info.value)
    assert name not in planner_names() or name == "sedmag"


def test_a_name_clash_needs_overwrite(registered):
    registered("corners", Corners)
    with pytest.raises(PlannerError, match="already registered; pass overwrite=True"):
        register_planner("corners", Corners)
    registered("corners", lambda **kw: Corners(centre=True, **kw), overwrite=True)
    assert get_planner("corners").centre is True


def test_a_factory_that_builds_no_planner_is_one_clear_error(registered):
    registered("broken", lambda: 42)
    with pytest.raises(PlannerError, match="'broken': its factory returned 42, which is not "
                                           "a planner"):
        get_planner("broken")


@pytest.mark.parametrize("ref, message", [
    ("no_such_module_xyz:Planner", "cannot import 'no_such_module_xyz' (ModuleNotFoundError"),
    ("test_own_planner:Nope", "has no attribute 'Nope'"),
    ("test_own_planner:SMALL", "is not a planner factory"),
])
def test_import_references_that_fail_are_one_clear_error(ref, message):
    with pytest.raises(PlannerError, match=message.replace("(", r"\(")):
        get_planner(ref)


def test_an_import_reference_builds_without_registering():
    planner = get_planner("test_own_planner:Corners", centre=True)
    assert planner == Corners(centre=True)
    assert "test_own_planner:Corners" not in planner_names()


def test_cli_run_and_sweep_take_import_references(tmp_path):
    """``--planner MODULE:CLASS`` in run and sweep (with ``:KEY=VALUE`` options after it);
    a module beside the user (the current directory) is found."""
    (tmp_path / "myplan.py").write_text(textwrap.dedent("""
        from dataclasses import dataclass
        from sedmag.protocol import Beacon, Hello, MoveTo

        @dataclass(frozen=True)
        class Corners:
            name: str = "corners"
            centre: bool = False

            def plan(self, brief, rng):
                yield Hello()
                for x, y in list(brief.sector) + ([brief.start] if self.centre else []):
                    yield MoveTo(x, y)
                    yield Beacon(brief.sensor_range_m)
    """))
    code, _, err = run_in_process(["run", "--planner", "myplan:Corners", "--sensors", "20",
                                   "--region-size", "40", "--quiet", "--json", "m.json"],
                                  tmp_path)
    assert code == 0, err
    assert json.loads((tmp_path / "m.json").read_text())["planner"] == "corners"
    code, out, err = run_in_process(
        ["sweep", "--planner", "myplan:Corners", "--planner", "myplan:Corners:centre=true",
         "--sensors", "20", "--region-size", "40", "--seeds", "2", "--workers", "1",
         "--quiet", "--rows", "rows.jsonl"], tmp_path)
    assert code == 0, err
    rows = [json.loads(x) for x in (tmp_path / "rows.jsonl").read_text().splitlines()]
    assert {r["series"] for r in rows} == {"myplan:Corners", "myplan:Corners:centre=true"}
    assert {json.loads(r["planner_options"])["centre"] for r in rows} == {True, False}
    code, _, err = run_in_process(["run", "--planner", "myplan:Nope", "--quiet"], tmp_path)
    assert code == 1
    assert err.strip() == ("sedmag: error: planner 'myplan:Nope': module 'myplan' has no "
                           "attribute 'Nope'")


def test_sweep_takes_objects_and_ships_them_to_workers(registered):
    """A class defined in a function (by value), a registered name and an instance: the
    rows on 2 worker processes equal those in this process."""
    @dataclass(frozen=True)
    class Local:
        name: str = "local"

        def plan(self, brief, rng):
            yield Hello()
            yield Beacon(brief.max_range_m)

    registered("corners", Corners)
    specs = [Local, "corners", Corners(name="corners-centre", centre=True)]
    one = sweep(specs, sensors=[20], seeds=2, scenario=SMALL, workers=1)
    two = sweep(specs, sensors=[20], seeds=2, scenario=SMALL, workers=2)
    assert canonical_rows(one) == canonical_rows(two)
    assert [r["planner"] for r in one[:3]] == ["local", "corners", "corners-centre"]
    assert json.loads(one[2]["planner_options"])["centre"] is True
    assert one[0]["beacon_points"] == 1 and one[1]["beacon_points"] == 4


@pytest.mark.slow  # a Dask LocalCluster's start-up
def test_a_registered_planner_runs_on_a_dask_cluster_as_in_process(registered):
    @dataclass(frozen=True)
    class Local:
        name: str = "local"

        def plan(self, brief, rng):
            yield Hello()
            yield Beacon(brief.max_range_m)

    registered("local", Local)
    one = sweep(["local"], sensors=[20], seeds=2, scenario=SMALL, workers=1)
    dask = sweep(["local"], sensors=[20], seeds=2, scenario=SMALL, workers=2,
                 scheduler="local")
    assert canonical_rows(one) == canonical_rows(dask)


def test_the_study_runner_takes_planner_objects(tmp_path):
    from sedmag.study import Study, run_study
    from sedmag.study.spec import Series

    study = Study(name="own", title="own", description="", seeds=(0, 1),
                  scenario={"sensors": 20, **SMALL}, grid={},
                  series=(Series("mine", Corners(centre=True)), Series("zc", "zcurve")),
                  figures=())
    summary = run_study(study, tmp_path / "store", workers=2, progress=False)
    assert [r["planner"] for r in summary.rows] == ["corners", "zcurve"] * 2
    assert summary.rows[0]["beacon_points"] == 5


def test_check_planner_takes_names_classes_and_references():
    from sedmag.checks import check_planner

    check_planner(Corners, seeds=(0,))
    check_planner("test_own_planner:Corners", seeds=(0,))


MAIN_SCRIPT = """
import numpy as np
from sedmag import check_planner
from sedmag.checks import PlannerCheckError
from sedmag.protocol import Beacon, Hello, MoveTo

class Corners:
    name = "corners"

    def plan(self, brief, rng):
        yield Hello()
        for x, y in brief.sector:
            yield MoveTo(x, y)
            yield Beacon(brief.sensor_range_m)

LOOT = {}

class Cacher:
    \"\"\"Caches the truth in a global of __main__, found through the garbage collector.\"\"\"
    name = "cacher"

    def plan(self, brief, rng):
        import gc
        tables = yield Hello()
        if "truth" not in LOOT:
            world = next(o for o in gc.get_objects() if type(o).__name__ == "World")
            LOOT["truth"] = np.array(world._truth)
        for x, y in LOOT["truth"][:3]:
            yield MoveTo(float(x), float(y))
            yield Beacon(brief.sensor_range_m)

check_planner(Corners(), seeds=(0,))
print("honest: passed")
try:
    check_planner(Cacher(), seeds=(0,))
    print("cacher: passed")
except PlannerCheckError as exc:
    print("cacher: caught:", exc)
"""


def test_check_planner_works_for_a_class_of_an_unguarded_main(tmp_path):
    """A script run with python, no ``if __name__ == "__main__"`` guard: the honest
    planner passes; one that caches the truth in a ``__main__`` global is still caught
    on replay (it is serialized before it flies)."""
    script = tmp_path / "mine.py"
    script.write_text(MAIN_SCRIPT)
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          cwd=tmp_path, timeout=300)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "honest: passed"
    assert lines[1].startswith("cacher: caught: cacher: on replay"), lines


def test_entry_points_that_clash_are_ignored_or_refused(monkeypatch, caplog):
    """An entry point named like a built-in is ignored with a warning; one name from two
    packages is an error naming both."""
    from importlib.metadata import EntryPoint

    from sedmag.planners import registry

    found = [EntryPoint("sedmag", "evil:Planner", registry.ENTRY_POINT_GROUP),
             EntryPoint("twice", "a.plan:P", registry.ENTRY_POINT_GROUP),
             EntryPoint("twice", "b.plan:P", registry.ENTRY_POINT_GROUP),
             EntryPoint("fine", "test_own_planner:Corners", registry.ENTRY_POINT_GROUP)]
    monkeypatch.setattr(registry, "entry_points", lambda group: found)
    registry._entry_points.cache_clear()
    try:
        with caplog.at_level("WARNING", logger="sedmag"):
            names = planner_names()
        assert names.count("sedmag") == 1 and names[-2:] == ["fine", "twice"]
        assert "entry point sedmag = evil:Planner" in caplog.text
        assert get_planner("sedmag").name == "sedmag"
        assert get_planner("fine", centre=True) == Corners(centre=True)
        with pytest.raises(PlannerError, match="'twice' is defined by several installed "
                                               r"packages: \? \(a.plan:P\), \? \(b.plan:P\)"):
            get_planner("twice")
        with pytest.raises(PlannerError, match="already an installed entry point"):
            register_planner("fine", Corners)
    finally:
        registry._entry_points.cache_clear()


def test_a_study_file_names_a_planner_by_import_reference(tmp_path):
    (tmp_path / "own.toml").write_text(textwrap.dedent("""
        [study]
        name = "own"
        seeds = 2
        [scenario]
        sensors = 20
        region_size = 40.0
        [[series]]
        label = "mine"
        planner = "test_own_planner:Corners"
        options = { centre = true }
        [[series]]
        planner = "no_such_module_xyz:Planner"
    """))
    code, _, err = run_in_process(["reproduce", "own.toml", "--out", "out", "--quiet"],
                                  tmp_path)
    assert code == 1 and err.count("\n") == 1
    assert "series 'no_such_module_xyz:Planner'" in err and "cannot import" in err
    text = (tmp_path / "own.toml").read_text()
    (tmp_path / "own.toml").write_text(text[:text.rindex("[[series]]")])
    code, _, err = run_in_process(["reproduce", "own.toml", "--out", "out", "--workers", "2",
                                   "--quiet"], tmp_path)
    assert code == 0, err
    rows = [json.loads(x) for x in
            (tmp_path / "out" / "store" / "missions.jsonl").read_text().splitlines()]
    assert [r["planner"] for r in rows] == ["test_own_planner:Corners"] * 2
    assert {r["beacon_points"] for r in rows} == {5}
