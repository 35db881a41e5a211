"""End-to-end through the command line: outputs, and bad input handled in one line."""

import json
import os
import subprocess
import sys

import pytest

from sedmag.cli import main
from sedmag.planners import planner_names


def run_cli(*args, cwd=None):
    """Run ``python -m sedmag`` for real; (exit code, stdout, stderr)."""
    proc = subprocess.run([sys.executable, "-m", "sedmag", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)
    return proc.returncode, proc.stdout, proc.stderr


def test_run_writes_json_trace_and_plot(tmp_path):
    out = {k: tmp_path / f"m.{k}" for k in ("json", "csv", "png")}
    code, stdout, stderr = run_cli("run", "--sensors", "60", "--region-size", "60", "--seed",
                                   "2", "--json", str(out["json"]), "--trace",
                                   str(out["csv"]), "--plot", str(out["png"]))
    assert code == 0, stderr
    assert "rmse_m" in stdout
    metrics = json.loads(out["json"].read_text())
    assert metrics["planner"] == "sedmag" and metrics["sensors"] == 60
    assert metrics["seed"] == 2 and metrics["localized_ratio"] == 1.0
    lines = out["csv"].read_text().splitlines()
    assert lines[0] == "drone,step,x,y,event,target"
    assert sum(",beacon," in line for line in lines) == metrics["beacon_points"]
    assert out["png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp files


def test_same_seed_same_json_bytes_except_wall_times(tmp_path):
    texts = []
    for k in range(2):
        path = tmp_path / f"{k}.json"
        main(["run", "--sensors", "50", "--region-size", "50", "--seed", "9", "--quiet",
              "--json", str(path)])
        m = json.loads(path.read_text())
        texts.append(json.dumps({k2: v for k2, v in m.items() if not k2.endswith("_time_s")}))
    assert texts[0] == texts[1]


def test_planners_lists_every_registered_name():
    code, stdout, _ = run_cli("planners")
    assert code == 0
    assert stdout.split() == planner_names()
    assert "sedmag" in stdout.split()


def test_intel_lab_file_runs(tmp_path, intel_lab):
    path = tmp_path / "lab.json"
    main(["run", "--deployment", str(intel_lab), "--quiet", "--json", str(path)])
    m = json.loads(path.read_text())
    assert m["sensors"] == 54 and m["localized_ratio"] == 1.0


BAD_FILES = {
    "malformed": "1 2 3\n2 x 4\n",
    "empty": "",
    "disconnected": "1 0 0\n2 1 1\n3 80 80\n",
}


@pytest.mark.parametrize("args, message", [
    (["--planner", "nope"], "unknown planner 'nope'"),
    (["--sensors", "0"], "sensors=0"),
    (["--sensors", "-3"], "sensors=-3"),
    (["--sensors", "many"], "not a valid integer"),
    (["--deployment", "/no/such/file.txt"], "no such file"),
    (["--sigma", "-1"], "sigma_db=-1"),
    (["-o", "no_such_option=1"], "has no option 'no_such_option'; valid options: "),
    (["--json", "/no/such/dir/m.json"], "does not exist"),
    (["--json", "/proc/m.json"], "cannot write /proc/m.json"),
])
def test_bad_input_gives_one_line_and_no_output(tmp_path, args, message):
    plot = tmp_path / "p.png"
    code, stdout, stderr = run_cli("run", "--quiet", "--sensors", "30", "--region-size", "40",
                                   "--plot", str(plot), *args) if "--sensors" not in args \
        else run_cli("run", "--quiet", "--region-size", "40", "--plot", str(plot), *args)
    assert code != 0
    assert len(stderr.strip().splitlines()) == 1, stderr
    assert stderr.startswith("sedmag: error: ") and message in stderr
    assert "Traceback" not in stderr
    assert not plot.exists()
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("kind", sorted(BAD_FILES))
def test_bad_deployment_files(tmp_path, kind):
    f = tmp_path / f"{kind}.txt"
    f.write_text(BAD_FILES[kind])
    out = tmp_path / "m.json"
    code, _, stderr = run_cli("run", "--deployment", str(f), "--json", str(out))
    assert code == 1
    assert len(stderr.strip().splitlines()) == 1
    assert {"malformed": "expected 'id x y'", "empty": "no sensors",
            "disconnected": "components"}[kind] in stderr
    assert not out.exists()


def test_directory_as_output_is_refused(tmp_path):
    code, _, stderr = run_cli("run", "--quiet", "--json", str(tmp_path))
    assert code == 2 and "is a directory" in stderr


def test_sweep_prints_a_table_and_writes_rows(tmp_path):
    rows = tmp_path / "rows.jsonl"
    main(["sweep", "--sensors", "40", "--seeds", "2", "--workers", "1", "--quiet", "--rows",
          str(rows)])
    lines = rows.read_text().splitlines()
    assert len(lines) == 2
    assert {json.loads(line)["seed"] for line in lines} == {0, 1}


def test_density_sets_the_count_from_the_region_area(tmp_path):
    path = tmp_path / "m.json"
    main(["run", "--density", "0.02", "--region-size", "50", "--quiet", "--json", str(path)])
    m = json.loads(path.read_text())
    assert m["sensors"] == 50
    assert m["scenario"]["density_per_m2"] == pytest.approx(0.02)


def test_sweep_figure_is_a_png(tmp_path):
    fig = tmp_path / "sweep.png"
    main(["sweep", "--sensors", "40", "--sensors", "60", "--seeds", "2", "--workers", "1",
          "--quiet", "--planner", "sedmag", "--planner", "zcurve", "--figure", str(fig)])
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("name", planner_names())
def test_every_planner_runs_with_every_output(tmp_path, name):
    paths = [tmp_path / n for n in ("m.json", "t.csv", "p.png")]
    main(["run", "--planner", name, "--sensors", "40", "--region-size", "50", "--seed", "1",
          "--quiet", "--json", str(paths[0]), "--trace", str(paths[1]), "--plot",
          str(paths[2])])
    metrics = json.loads(paths[0].read_text())
    assert metrics["planner"] == name
    assert paths[1].read_text().startswith("drone,step,x,y,event,target\n")
    assert paths[2].read_bytes()[:4] == b"\x89PNG"


def test_region_polygon_option(tmp_path):
    path = tmp_path / "m.json"
    main(["run", "--planner", "zcurve", "--sensors", "60", "--quiet", "--json", str(path),
          "--region", "0,0 60,0 60,30 30,30 30,60 0,60"])
    assert json.loads(path.read_text())["scenario"]["region_area_m2"] == pytest.approx(2700)


@pytest.mark.parametrize("region, message", [("0,0 1,1", "at least 3"),
                                             ("0,0 a,b 1,1", "expected vertices"),
                                             ("0,0 10,0 0,10 10,10", "not a valid polygon")])
def test_bad_regions(region, message):
    code, _, stderr = run_cli("run", "--quiet", "--region", region)
    assert code != 0 and message in stderr and len(stderr.strip().splitlines()) == 1


def test_sweep_compares_one_planner_under_two_option_sets(tmp_path, capsys):
    rows = tmp_path / "rows.jsonl"
    main(["sweep", "--planner", "ssedmag", "--planner", "ssedmag:fly_to_localized=false",
          "--density", "0.02", "--region-size", "50", "--seeds", "2", "--workers", "1",
          "--min-beacons", "3", "--min-beacons", "4", "--quiet", "--rows", str(rows)])
    table = capsys.readouterr().out
    lines = [json.loads(line) for line in rows.read_text().splitlines()]
    assert len(lines) == 2 * 2 * 2
    assert {r["series"] for r in lines} == {"ssedmag", "ssedmag:fly_to_localized=false"}
    assert {r["min_beacons"] for r in lines} == {3, 4}
    options = {r["series"]: json.loads(r["planner_options"]) for r in lines}
    assert options["ssedmag"]["fly_to_localized"] is True
    assert options["ssedmag:fly_to_localized=false"]["fly_to_localized"] is False
    assert table.count("| ssedmag:fly_to_localized=false |") == 2  # one row per k
    assert "[" in table  # intervals, not "± 0"


def test_sweep_takes_runs_options(tmp_path, intel_lab, capsys):
    rows = tmp_path / "rows.jsonl"
    main(["sweep", "--planner", "sedmag", "--deployment", str(intel_lab), "--seeds", "1",
          "--workers", "1", "--quiet", "-o", "order_method=exact-dft",
          "-o", "exact_max_expansions=2000", "--rows", str(rows)])
    row = json.loads(rows.read_text())
    assert row["sensors"] == 54 and row["deployment_sha256"]
    assert json.loads(row["planner_options"])["order_method"] == "exact-dft"
    main(["sweep", "--planner", "zcurve", "--sensors", "30", "--seeds", "1", "--workers", "1",
          "--quiet", "--region", "0,0 40,0 40,40 0,40", "--rows", str(rows)])
    assert json.loads(rows.read_text())["region_area_m2"] == pytest.approx(1600)


@pytest.mark.parametrize("args, message", [
    (["--planner", "nope"], "unknown planner 'nope'"),
    (["--planner", "sedmag:bogus=1"], "bogus"),
    (["--sensors", "30", "--density", "0.01"], "not both"),
    (["--figure", "x.jpg"], "must end in .png or .pdf or .svg"),
])
def test_sweep_bad_input_is_one_line(tmp_path, args, message):
    base = ["sweep", "--seeds", "1", "--workers", "1", "--quiet", "--region-size", "40"]
    if "--sensors" not in args:
        base += ["--sensors", "30"]
    code, _, stderr = run_cli(*base, *args, cwd=tmp_path)
    assert code != 0 and message in stderr and stderr.count("\n") == 1, stderr
    assert "Traceback" not in stderr


def test_sweep_figure_name_gives_its_format(tmp_path):
    fig = tmp_path / "sweep.pdf"
    main(["sweep", "--sensors", "30", "--seeds", "2", "--workers", "1", "--quiet",
          "--region-size", "40", "--figure", str(fig)])
    assert fig.read_bytes()[:5] == b"%PDF-"


def test_sweep_mission_error_names_the_series_in_one_line(tmp_path):
    (tmp_path / "apart.txt").write_text("1 0 0\n2 50 0\n")  # not connected
    code, _, stderr = run_cli("sweep", "--seeds", "1", "--workers", "1", "--quiet",
                              "--deployment", str(tmp_path / "apart.txt"), cwd=tmp_path)
    assert code != 0 and "series 'sedmag' (planner 'sedmag')" in stderr, stderr
    assert stderr.count("\n") == 1


def test_run_mission_reports_progress_up_to_the_localized_count(small_scenario):
    from sedmag import get_planner, run_mission

    seen = []
    r = run_mission(small_scenario, get_planner("sedmag"), seed=4,
                    progress=lambda done, total: seen.append((done, total)))
    assert seen and all(total == r.sensors for _, total in seen)
    counts = [done for done, _ in seen]
    assert counts == sorted(counts) and counts[-1] == round(r.localized_ratio * r.sensors)
    assert len(set(counts)) > 3  # it moves during the mission, not only at the end


@pytest.mark.parametrize("terminal, quiet, shown", [(True, False, True), (True, True, False),
                                                    (False, False, False)])
def test_progress_bar_on_a_terminal_unless_quiet(monkeypatch, capsys, terminal, quiet,
                                                  shown):
    """``sedmag run`` draws a bar on stderr (sensors localized / total) only when stderr
    is a terminal and --quiet is not given."""
    import sedmag.cli.run as cli_run

    monkeypatch.setattr(cli_run, "_stderr_is_terminal", lambda: terminal)
    monkeypatch.setattr(cli_run, "PROGRESS_DELAY_S", 0.0)
    main(["run", "--sensors", "40", "--region-size", "40", "--seed", "1",
          *(["--quiet"] if quiet else [])])
    err = capsys.readouterr().err
    assert ("localized" in err and "/40" in err) == shown, err
