"""Library logging (issue 23, item 7): the library reports through the ``sedmag`` logger,
never ``print``; the CLI shows it with ``-v``, silences notes with ``-q``, and keeps its
one-line error contract by default."""

import ast
import json
import logging
import os
from pathlib import Path

from contract import run_in_process
from sedmag import Scenario, get_planner, run_mission
from sedmag.checks import without_wall_times

SRC = Path(__file__).resolve().parents[1] / "src" / "sedmag"
FAULT = ["run", "--sensors", "40", "--region-size", "50", "--drones", "2",
         "--drone-failure", "1@30", "--quiet", "--json", "m.json"]


def test_no_print_in_library_code():
    found = []
    for path in SRC.rglob("*.py"):
        if "cli" in path.relative_to(SRC).parts:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                    and node.func.id == "print"):
                found.append(f"{path.relative_to(SRC)}:{node.lineno}")
    assert found == []


def test_fault_events_are_logged_to_the_sedmag_logger(caplog):
    scenario = Scenario(sensors=40, region=((0, 0), (50, 0), (50, 50), (0, 50)), drones=2,
                        drone_failure=(1, 30.0))
    with caplog.at_level(logging.INFO, logger="sedmag"):
        run_mission(scenario, get_planner("sedmag"), seed=0)
    events = [r for r in caplog.records if r.name.startswith("sedmag")]
    assert [r.getMessage() for r in events] == [
        "fault: drone 1 failed at 30.0 s; the ground station hands its sensors to the others"]


def test_verbose_shows_fault_events_and_the_default_does_not(tmp_path):
    code, out, err = run_in_process(FAULT, tmp_path)
    assert (code, out, err) == (0, "", "")
    quiet_json = json.loads((tmp_path / "m.json").read_text())
    code, out, err = run_in_process(["-v", *FAULT], tmp_path)
    assert code == 0 and out == ""
    assert err.splitlines() == ["sedmag: info: fault: drone 1 failed at 30.0 s; the ground "
                                "station hands its sensors to the others"]
    assert without_wall_times(json.loads((tmp_path / "m.json").read_text())) == \
        without_wall_times(quiet_json)


def test_quiet_drops_notes(tmp_path):
    args = ["sweep", "--planner", "zcurve", "--sensors", "20", "--region-size", "40",
            "--seeds", "1", "--workers", "100000", "--quiet"]
    code, out, err = run_in_process(args, tmp_path)
    cores = len(os.sched_getaffinity(0))
    assert code == 0 and err.startswith(f"sedmag: note: --workers 100000 capped at {cores}")
    code, out_q, err_q = run_in_process(["-q", *args], tmp_path)
    assert code == 0 and err_q == "" and out_q == out


def test_library_warnings_are_shown_on_success_only(tmp_path, monkeypatch):
    """A warning logged during a command is one ``sedmag: warning:`` line after success,
    and is dropped when the command fails (the error stays the only line)."""
    import sedmag.cli.run as run_module

    real = run_module.get_planner

    def warn_then_build(name, **options):
        logging.getLogger("sedmag.test").warning("something to know")
        return real(name, **options)

    monkeypatch.setattr(run_module, "get_planner", warn_then_build)
    code, _, err = run_in_process(["run", "--sensors", "20", "--region-size", "40",
                                   "--quiet"], tmp_path)
    assert code == 0 and err == "sedmag: warning: something to know\n"
    code, _, err = run_in_process(["run", "--sensors", "20", "--region-size", "40",
                                   "--quiet", "-o", "bogus=1"], tmp_path)
    assert code == 1 and err.count("\n") == 1 and err.startswith("sedmag: error:")
    assert logging.getLogger("sedmag").handlers[-1:] == [
        h for h in logging.getLogger("sedmag").handlers if isinstance(h, logging.NullHandler)]


def test_verbose_and_quiet_together_are_refused(tmp_path):
    code, _, err = run_in_process(["-v", "-q", "planners"], tmp_path)
    assert code == 2 and err == "sedmag: error: give -v or -q, not both\n"


def test_verbose_shows_the_records_of_local_worker_processes(tmp_path):
    args = ["sweep", "--planner", "sedmag", "--sensors", "40", "--region-size", "50",
            "--drones", "2", "--drone-failure", "1@30", "--seeds", "2", "--workers", "2",
            "--quiet"]
    code, out, err = run_in_process(args, tmp_path)
    assert code == 0 and err == ""
    code, out_v, err_v = run_in_process(["-v", *args], tmp_path)
    assert code == 0
    assert err_v.count("sedmag: info: fault: drone 1 failed at 30.0 s") == 2, err_v
    assert "sedmag: info: study sweep: 2 missions on 2 local worker processes" in err_v
    assert [x.split("|")[:4] for x in out_v.splitlines()] == \
        [x.split("|")[:4] for x in out.splitlines()]
