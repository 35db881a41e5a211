"""Study files: the shipped studies parse, and a bad file is one line naming the key."""

import subprocess
import sys

import pytest

from contract import HANG_GUARD_S
from sedmag.core.errors import ConfigError
from sedmag.study.files import load_study, parse_study, study_names
from sedmag.study.tasks import ROW_SCHEMA

GOOD = """
[study]
name = "t"
seeds = 2
[scenario]
region_size = 50
[grid]
sensors = [30, 40]
[[series]]
label = "A"
planner = "sedmag"
[[series]]
label = "B"
planner = "zcurve"
[[figure]]
id = "f"
x = "sensors"
y = "rmse_m"
[[figure.claim]]
text = "A below B"
check = { kind = "below", series = ["A"], than = "B" }
"""


def test_the_papers_studies_ship_in_the_package():
    assert {"quick", "fig5-8", "fig9-10", "fig12", "noise"} <= set(study_names())
    for name in study_names():
        assert load_study(name).figures, name


def test_paper_study_definitions():
    fig9 = load_study("fig9-10")
    assert len(fig9.seeds) == 100
    assert {s.scenario.get("min_beacons") for s in fig9.series} == {3, 4, None}
    assert fig9.grid["density"] == (0.008, 0.016, 0.024, 0.032, 0.040, 0.048)
    assert load_study("fig5-8").scenario["drones"] == 6
    assert load_study("noise").grid["sigma"] == (0.5, 1.0, pytest.approx(3 ** 0.5), 3.0)
    assert "ssedmag-reduced-balanced" in {s.planner for s in load_study("fig12").series}


def test_tasks_are_grid_then_seed_then_series_and_ids_are_unique(tmp_path):
    f = tmp_path / "t.toml"
    f.write_text(GOOD)
    tasks = load_study(str(f)).tasks()
    assert len(tasks) == 2 * 2 * 2
    assert [(t.scenario["sensors"], t.seed, t.series) for t in tasks[:3]] == [
        (30, 0, "A"), (30, 0, "B"), (30, 1, "A")]
    assert len({t.task_id for t in tasks}) == len(tasks)
    assert [t.index for t in tasks] == list(range(len(tasks)))


def test_figure_columns_are_store_columns():
    from sedmag.study.spec import X_COLUMNS, Y_COLUMNS

    names = {n for n, _, _ in ROW_SCHEMA}
    assert set(X_COLUMNS) <= names and set(Y_COLUMNS) <= names


BAD = {
    "unknown table": ("[study]", "[studdy]", "[studdy]: unknown table"),
    "unknown scenario key": ("region_size = 50", "region_sise = 50", "region_sise"),
    "ill-typed value": ("region_size = 50", 'region_size = "big"', "region_size"),
    "bad range": ("region_size = 50", "region_size = -5", "region_size"),
    "grid not a list": ("sensors = [30, 40]", "sensors = 30", "[grid] sensors"),
    "bad grid value": ("sensors = [30, 40]", "sensors = [30, -1]", "sensors=-1"),
    "missing seeds": ("seeds = 2", "", "seeds: missing"),
    "bad y": ('y = "rmse_m"', 'y = "rmse"', "y: 'rmse'"),
    "bad claim kind": ('kind = "below"', 'kind = "lower"', "check kind: 'lower'"),
    "claim names no series": ('than = "B"', 'than = "C"', "than: 'C'"),
    "figure file": ('id = "f"', 'id = "f"\nfile = "f.jpg"', "f.jpg"),
    "series key": ('planner = "zcurve"', 'planer = "zcurve"', "planer"),
    "not toml": ("[study]", "[study", "not valid TOML"),
}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_bad_study_file_is_one_line_naming_the_key(tmp_path, kind):
    old, new, message = BAD[kind]
    assert old in GOOD
    f = tmp_path / "bad.toml"
    f.write_text(GOOD.replace(old, new, 1))
    with pytest.raises(ConfigError, match="bad.toml") as info:
        load_study(str(f))
    assert message in str(info.value) and "\n" not in str(info.value)


def test_a_grid_key_that_is_not_the_x_axis_needs_where():
    import tomllib

    data = tomllib.loads(GOOD.replace("sensors = [30, 40]", "sensors = [30, 40]\nsigma = "
                                      "[1.0, 2.0]"))
    with pytest.raises(ConfigError, match="grid key 'sigma' varies"):
        parse_study(data)
    data["figure"][0]["where"] = {"sigma_db": 1.0}
    assert parse_study(data).figures[0].where == {"sigma_db": 1.0}


def test_unregistered_planner_fails_before_any_mission_in_one_line(tmp_path):
    f = tmp_path / "ghost.toml"
    f.write_text(GOOD.replace('planner = "zcurve"', 'planner = "no-such-planner"', 1))
    proc = subprocess.run([sys.executable, "-m", "sedmag", "reproduce", str(f), "--out",
                           str(tmp_path / "out")], capture_output=True, text=True,
                           timeout=HANG_GUARD_S)
    assert proc.returncode == 1
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "unknown planner 'no-such-planner'" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_a_bad_file_through_the_cli(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(GOOD.replace("region_size = 50", "region_sise = 50"))
    proc = subprocess.run([sys.executable, "-m", "sedmag", "reproduce", str(f), "--out",
                           str(tmp_path / "out")], capture_output=True, text=True,
                           timeout=HANG_GUARD_S)
    assert proc.returncode == 1 and proc.stderr.count("\n") == 1
    assert proc.stderr.startswith("sedmag: error: bad.toml: [scenario] region_sise")


def test_list_names_every_study():
    proc = subprocess.run([sys.executable, "-m", "sedmag", "reproduce", "--list"],
                          capture_output=True, text=True, timeout=HANG_GUARD_S)
    assert proc.returncode == 0
    assert [line.split("\t")[0] for line in proc.stdout.splitlines()] == study_names()


def test_noise_study_missions_carry_their_sigma():
    """One mission per sigma of the shipped noise study (240 sensors, SSEDMAG-reduced)."""
    from sedmag.study.tasks import run_task

    tasks = [t for t in load_study("noise").tasks() if t.seed == 0
             and t.series == "SSEDMAG-reduced"]
    assert len(tasks) == 4
    sigmas = [run_task(t)["sigma_db"] for t in tasks]
    assert sigmas == [0.5, 1.0, pytest.approx(3 ** 0.5), 3.0]
