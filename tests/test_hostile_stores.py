"""Hostile input, round three (issue 20): stores edited by hand, studies and sweeps too big
to run, numbers at the edge of floating point, given to the real command line.

Every refusal keeps the contract (tests/contract.py): one ``sedmag: error:`` line, a user
error's exit status, no traceback, and nothing made or deleted.
"""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
from pathlib import Path

import pytest

from contract import HANG_GUARD_S, assert_refused, run_in_process, run_subprocess

TINY = """[study]
name = "tiny"
seeds = 2
[scenario]
region_size = 30
sensors = 12
[[series]]
planner = "zcurve"
"""


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A directory with tiny.toml and its finished study in out/ (2 missions)."""
    root = tmp_path_factory.mktemp("finished")
    (root / "tiny.toml").write_text(TINY)
    code, out, err = run_in_process(["reproduce", "tiny.toml", "--out", "out", "--quiet",
                                     "--workers", "1"], root)
    assert code == 0, err
    return root


@pytest.fixture
def copy(finished, tmp_path) -> Path:
    shutil.copytree(finished, tmp_path, dirs_exist_ok=True)
    return tmp_path


def _reproduce(cwd: Path, *extra: str) -> tuple[int, str, str]:
    return run_in_process(["reproduce", "tiny.toml", "--out", "out", "--quiet",
                           "--workers", "1", *extra], cwd)


def _refused(cwd: Path, message: str, *extra: str) -> None:
    store = cwd / "out" / "store"
    before = {p.name: p.read_bytes() for p in store.iterdir()}
    files = set(p.name for p in cwd.iterdir())
    for args in ((), ("--report-only",)):
        code, _, err = _reproduce(cwd, *extra, *args)
        assert_refused(code, err, files, cwd, message)
        assert code == 1
        assert {p.name: p.read_bytes() for p in store.iterdir()} == before  # nothing lost


@pytest.mark.parametrize(("line", "message"), [
    (b"123\n", "line 3: a JSON number, not a row object"),
    (b"[1,2]\n", "line 3: a JSON array"),
    (b'{"a":1}\n', "line 3: no column 'task_id'"),
])
def test_a_journal_line_edited_by_hand_is_refused(copy, line, message):
    journal = copy / "out" / "store" / "missions.jsonl"
    journal.write_bytes(journal.read_bytes() + line)
    _refused(copy, f"{journal.relative_to(copy)}: {message}")


def test_a_row_with_a_wrong_type_or_a_missing_column_is_refused(copy):
    journal = copy / "out" / "store" / "missions.jsonl"
    good = journal.read_bytes()
    rows = [json.loads(line) for line in good.splitlines()]
    rows[0]["rmse_m"] = "abc"
    journal.write_bytes(b"".join((json.dumps(r) + "\n").encode() for r in rows))
    _refused(copy, "line 1: rmse_m='abc' is not a number")
    del rows[0]["rmse_m"]
    journal.write_bytes(b"".join((json.dumps(r) + "\n").encode() for r in rows))
    _refused(copy, "line 1: no column 'rmse_m'")
    journal.write_bytes(good.decode().encode("utf-16"))
    _refused(copy, "line 1: NUL bytes")


def test_a_row_of_another_study_is_not_merged(copy):
    """It was: "3 of 2 missions" and an extra grid point in the report."""
    other = copy / "other"
    other.mkdir()
    (other / "tiny.toml").write_text(TINY.replace("sensors = 12", "sensors = 14"))
    code, _, err = _reproduce(other)
    assert code == 0, err
    journal = copy / "out" / "store" / "missions.jsonl"
    foreign = (other / "out" / "store" / "missions.jsonl").read_bytes().splitlines()[0]
    journal.write_bytes(journal.read_bytes() + foreign + b"\n")
    shutil.rmtree(other)
    _refused(copy, "line 3: mission")
    code, _, err = _reproduce(copy)
    assert "is not a mission of study 'tiny' (a row of another study or of another " \
           "definition)" in err


@pytest.mark.parametrize("damage", ["[]", "no sessions", "deleted"])
def test_a_damaged_or_deleted_manifest_is_refused_not_rerun(copy, damage):
    """A deleted manifest used to delete the journal and rerun every mission."""
    mpath = copy / "out" / "store" / "manifest.json"
    if damage == "deleted":
        mpath.unlink()
        message = "manifest.json is missing but missions.jsonl holds 2 missions"
    elif damage == "[]":
        mpath.write_text("[]")
        message = "holds list JSON, not the store's manifest object"
    else:
        manifest = json.loads(mpath.read_text())
        del manifest["sessions"]
        mpath.write_text(json.dumps(manifest))
        message = "has no 'sessions'"
    _refused(copy, message)
    code, _, err = _reproduce(copy, "--restart")  # the fix the message names
    assert code == 0, err
    assert "(2 of 2 missions" in _reproduce(copy)[1]


# --- bounds: one cap on the missions of any study or sweep ---------------------------

def _values(n: int, start: float, step: float, integer: bool = False) -> str:
    return "[" + ", ".join(str(int(start + i * step)) if integer else repr(start + i * step)
                           for i in range(n)) + "]"


def _refused_study(tmp_path: Path, text: str | bytes, message: str, *extra: str,
                   seconds: float | None = None) -> str:
    """``reproduce`` of the study ``text`` is refused; with ``seconds``, in a child that
    must be done by then (today's main ran such studies for hours, or ran out of
    memory)."""
    (tmp_path / "s.toml").write_bytes(text.encode() if isinstance(text, str) else text)
    before = set(p.name for p in tmp_path.iterdir())
    args = ["reproduce", "s.toml", "--out", "out", "--quiet", *extra]
    if seconds is None:
        code, _, err = run_in_process(args, tmp_path)
    else:
        try:
            code, _, err = run_subprocess(args, tmp_path, timeout=seconds)
        except subprocess.TimeoutExpired:
            pytest.fail(f"not refused within {seconds} s")
    assert_refused(code, err, before, tmp_path, message)
    assert code == 1
    return err


def test_a_huge_study_grid_fails_fast(tmp_path):
    """sensors(100) x sigma(100) x min_beacons(100) x altitude(10) hung for 180 s."""
    grid = (f"[grid]\nsensors = {_values(100, 20, 1, True)}\n"
            f"sigma = {_values(100, 0.1, 0.1)}\nmin_beacons = {_values(100, 3, 1, True)}\n"
            f"altitude = {_values(10, 1.0, 0.1)}\n")
    _refused_study(tmp_path, TINY.replace("[[series]]", grid + "[[series]]"),
                   "s.toml: the study (100 sensors x 100 sigma x 100 min_beacons x 10 "
                   "altitude x 2 seeds x 1 series) has 20000000 missions; at most 100000 "
                   "(sedmag.study.MAX_MISSIONS)", seconds=HANG_GUARD_S)


def test_a_study_of_200_000_missions_is_refused(tmp_path):
    grid = f"[grid]\nsensors = {_values(200, 20, 1, True)}\n"
    _refused_study(tmp_path, TINY.replace("seeds = 2", "seeds = 1000").replace(
        "[[series]]", grid + "[[series]]"), "has 200000 missions; at most 100000",
        seconds=HANG_GUARD_S)


def test_a_trillion_seeds_is_an_error_naming_the_seeds(tmp_path):
    _refused_study(tmp_path, TINY.replace("seeds = 2", "seeds = 1000000000000"),
                   "s.toml: [study] seeds: 1000000000000 is too many; a study has at most "
                   "100000 missions", seconds=HANG_GUARD_S)


def test_studies_and_sweeps_share_one_cap(tmp_path, monkeypatch):
    import sedmag.study.tasks

    monkeypatch.setattr(sedmag.study.tasks, "MAX_MISSIONS", 3)
    _refused_study(tmp_path, TINY.replace("seeds = 2", "seeds = 4"),
                   "has 4 missions; at most 3 (sedmag.study.MAX_MISSIONS)")
    before = set(p.name for p in tmp_path.iterdir())
    code, _, err = run_in_process(["sweep", "--sensors", "12", "--seeds", "2", "--planner",
                                   "zcurve", "--planner", "scan", "--quiet"], tmp_path)
    assert_refused(code, err, before, tmp_path,
                   "the sweep has 4 missions; at most 3 (sedmag.study.MAX_MISSIONS)")


def test_a_study_built_in_python_is_capped_too(monkeypatch):
    import sedmag.study.tasks
    from sedmag.core.errors import ConfigError
    from sedmag.study.spec import Series, Study

    study = Study(name="big", title="", description="", seeds=tuple(range(1000)),
                  scenario={}, grid={"sensors": tuple(range(20, 220))},
                  series=(Series("z", "zcurve"),), figures=())
    assert study.mission_count() == 200_000
    with pytest.raises(ConfigError, match="has 200000 missions"):
        study.tasks()
    with pytest.raises(ConfigError, match="has 200000 missions"):
        study.definition()
    assert sedmag.study.tasks.MAX_MISSIONS == sedmag.study.MAX_MISSIONS == 100_000
    from sedmag.study.executors import MAX_SWEEP_TASKS

    assert MAX_SWEEP_TASKS == 100_000


# --- numbers at the edge, seeds, schedulers, study file encodings --------------------

def test_a_tiny_sigma_does_not_overflow_the_bound(tmp_path):
    """--sigma 1e-250 was an OverflowError in the CRLB (exit 70)."""
    code, _, err = run_in_process(["run", "--sensors", "12", "--region-size", "30",
                                   "--sigma", "1e-250", "--json", "m.json", "--quiet"],
                                  tmp_path)
    assert code == 0, err
    metrics = json.loads((tmp_path / "m.json").read_text())
    assert metrics["crlb_rmse_m"] is not None and 0 <= metrics["crlb_rmse_m"] < 1e-200
    code, out, err = run_in_process(["sweep", "--sensors", "12", "--region-size", "30",
                                     "--sigma", "1e-250", "--seeds", "1", "--workers", "1",
                                     "--quiet"], tmp_path)
    assert code == 0 and "Traceback" not in err, err


def test_the_bound_is_proportional_to_sigma_down_to_the_smallest_float():
    import numpy as np

    from sedmag.core.config import RadioConfig
    from sedmag.physics.bounds import position_crlb, position_crlb_ragged

    rng = np.random.default_rng(1)
    pos = rng.uniform(0, 20, (5, 2))
    way = rng.uniform(0, 20, (5, 4, 2))
    mask = np.ones((5, 4), dtype=bool)
    one = position_crlb(pos, way, mask, 1.0, RadioConfig(sigma_db=1.0))
    for sigma in (1e-300, 1e-250, 1e-160, 1e-75, 1e-5, 3.0, 20.0):
        radio = RadioConfig(sigma_db=sigma)
        got = position_crlb(pos, way, mask, 1.0, radio)
        assert np.allclose(got, one * sigma, rtol=1e-12, atol=0), sigma
        ragged = position_crlb_ragged(pos, np.arange(0, 21, 4), way.reshape(-1, 2), 1.0, radio)
        assert np.allclose(ragged, got, rtol=1e-12, atol=0)


@pytest.mark.parametrize("command", [
    ["run", "--sensors", "12", "-o", "sweep_rounds=" + "9" * 5000],
    ["sweep", "--sensors", "12", "--seeds", "1", "--planner",
     "sedmag:sweep_rounds=" + "9" * 5000],
])
def test_a_5000_digit_option_is_a_usage_error(tmp_path, command):
    code, _, err = run_in_process([*command, "--quiet"], tmp_path)
    assert_refused(code, err, set(), tmp_path,
                   "--option sweep_rounds: a number of 5000 digits is out of range")
    assert code == 2


def test_a_first_seed_beyond_64_bits_is_refused_before_the_store(tmp_path):
    code, _, err = run_in_process(["sweep", "--sensors", "12", "--seeds", "1", "--first-seed",
                                   str(2 ** 128), "--store", "st", "--quiet"], tmp_path)
    assert_refused(code, err, set(), tmp_path, f"--first-seed {2 ** 128}: too large")
    code, _, err = run_in_process(["sweep", "--sensors", "12", "--seeds", "2", "--first-seed",
                                   str(2 ** 63 - 1), "--store", "st", "--quiet"], tmp_path)
    assert_refused(code, err, set(), tmp_path, "the last seed, first-seed + seeds - 1")


@pytest.mark.parametrize(("first", "message"), [
    (2 ** 64, "[study] first_seed: 18446744073709551616 is too large"),
    (2 ** 63 - 1, "[study] first_seed: 9223372036854775807 is too large"),  # with seeds = 2
    (-5, "[study] first_seed: -5 must be >= 0"),
])
def test_a_study_first_seed_out_of_range_leaves_no_store(tmp_path, first, message):
    _refused_study(tmp_path, TINY.replace("seeds = 2", f"seeds = 2\nfirst_seed = {first}"),
                   message)


@pytest.mark.parametrize(("address", "message"), [
    ("tcp://127.0.0.1:1", "--scheduler tcp://127.0.0.1:1: cannot connect"),
    ("nonsense", "--scheduler nonsense: cannot connect (missing port number"),
])
def test_a_wrong_scheduler_fails_before_the_store_is_made(tmp_path, monkeypatch, address,
                                                         message):
    import sedmag.study.executors

    monkeypatch.setattr(sedmag.study.executors, "CONNECT_TIMEOUT_S", 1.0)
    _refused_study(tmp_path, TINY, message, "--scheduler", address)
    before = set(p.name for p in tmp_path.iterdir())
    code, _, err = run_in_process(["sweep", "--sensors", "12", "--seeds", "1", "--store",
                                   "st", "--quiet", "--scheduler", address], tmp_path)
    assert_refused(code, err, before, tmp_path, message)


@pytest.mark.parametrize(("data", "message"), [
    (TINY.encode("utf-16"), "s.toml: UTF-16 text; save it as UTF-8"),
    (TINY.encode("utf-16-le"), "s.toml: a binary file (it contains NUL bytes)"),
    (bytes(range(256)), "s.toml: a binary file"),
    (b"\x80" + TINY.encode(), "s.toml: not UTF-8 text (byte 0x80 at offset 0)"),
    (b"a = " + b"9" * 5000 + b"\n", "s.toml: not a usable TOML file: Exceeds the limit"),
    (b"a = " + b"[" * 100_000 + b"]" * 100_000 + b"\n", "s.toml: not a usable TOML file: "
                                                         "nested too deep"),
])
def test_a_study_file_that_is_not_utf8_toml_is_one_error(tmp_path, data, message):
    _refused_study(tmp_path, data, message)


def test_a_study_file_with_a_byte_order_mark_is_read(tmp_path):
    (tmp_path / "s.toml").write_bytes(b"\xef\xbb\xbf" + TINY.encode())
    from sedmag.study.files import load_study

    assert load_study(str(tmp_path / "s.toml")).name == "tiny"


# --- a planner's bug is an internal error, and the bug of issue 20 is fixed -----------

def test_ssedmag_reduced_survives_the_mission_that_moved_to_nan(tmp_path):
    """It ended with exit 1, "MoveTo to a non-finite point (nan, nan)": a sensor that had
    localized, whose estimate the drone had not fetched, with no known neighbour, passed
    the neighbourhood test and the drone flew to its (unknown) estimate."""
    code, _, err = run_in_process(["run", "--planner", "ssedmag-reduced", "--sensors", "240",
                                   "--drones", "4", "--seed", "5004", "--beacon-loss", "0.8",
                                   "--dead-sensors", "0.2", "--json", "m.json", "--quiet"],
                                  tmp_path)
    assert code == 0, err
    m = json.loads((tmp_path / "m.json").read_text())
    assert m["faults"]["sensors_remaining"] == 0


def _nan_mover(monkeypatch):
    import math

    from sedmag.planners.static.planners import ZcurvePlanner
    from sedmag.protocol import MoveTo

    def plan(self, brief, rng):
        yield MoveTo(math.nan, math.nan)
        return {}

    monkeypatch.setattr(ZcurvePlanner, "plan", plan)


@pytest.mark.parametrize("command", [
    ["run", "--planner", "zcurve", "--sensors", "12", "--json", "m.json"],
    ["sweep", "--planner", "zcurve", "--sensors", "12", "--seeds", "1", "--workers", "1",
     "--rows", "r.jsonl"],
])
def test_a_planner_breaking_the_rules_is_an_internal_error(tmp_path, monkeypatch, command):
    _nan_mover(monkeypatch)
    code, _, err = run_in_process([*command, "--quiet"], tmp_path)
    assert code == 70, err
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err and "File " not in err, err
    assert lines[0].startswith("sedmag: error: internal error: "), err
    assert "MoveTo to a non-finite point (nan, nan)" in lines[0]
    assert "(please report it; SEDMAG_TRACEBACK=1 shows the traceback)" in lines[0]
    assert list(tmp_path.iterdir()) == []
    from sedmag.core.errors import PlannerError, ProtocolViolation
    from sedmag.world.mission import run_mission

    assert issubclass(ProtocolViolation, PlannerError)  # code catching PlannerError still does
    from sedmag import Scenario, get_planner

    with pytest.raises(ProtocolViolation, match="non-finite"):
        run_mission(Scenario(sensors=12), get_planner("zcurve"), seed=0)


# --- a stop signal as a command finishes (decided: the commit point decides) ----------

RUN = ["run", "--planner", "zcurve", "--sensors", "12", "--region-size", "30", "--json",
       "m.json", "--trace", "t.csv"]


def _signal_at(monkeypatch, where: str, sig: int = signal.SIGTERM) -> None:
    """Send ``sig`` to this process at a moment of the commit: ``before`` the commit
    point, ``at`` it (as the manifest becomes durable) or ``after`` every rename."""
    import os

    import sedmag.io.commit as commit

    name = {"before": "_write", "at": "_committing", "after": "_roll_forward"}[where]
    original = getattr(commit, name)

    sent = []

    def kill() -> None:  # once, and never with the default action: it would end the run
        if not sent:
            sent.append(sig)
            assert signal.getsignal(sig) not in (signal.SIG_DFL, None), "no stop handler"
            os.kill(os.getpid(), sig)

    def wrapped(*args):
        if where == "before":
            kill()
        out = original(*args)
        if where != "before":  # at: just before the manifest is renamed into place
            kill()
        return out

    monkeypatch.setattr(commit, name, wrapped)


@pytest.mark.parametrize("where", ["at", "after"])
def test_a_sigterm_once_the_outputs_are_committed_lets_the_run_finish(tmp_path, monkeypatch,
                                                                      where):
    """It exited 143 with no message, after the outputs were written."""
    _signal_at(monkeypatch, where)
    code, out, err = run_in_process(RUN, tmp_path)
    assert code == 0, err
    assert err == ("sedmag: note: SIGTERM arrived after the outputs were written; they are "
                   "complete, so the command finished\n")
    assert json.loads((tmp_path / "m.json").read_text())["sensors"] == 12
    assert (tmp_path / "t.csv").read_text().startswith("drone,step,x,y,event,target")
    assert "rmse_m" in out  # the metrics table too
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.json", "t.csv"]


def test_a_sigterm_before_the_commit_point_aborts_with_no_output(tmp_path, monkeypatch):
    _signal_at(monkeypatch, "before")
    code, _, err = run_in_process(RUN, tmp_path)
    assert (code, err) == (143, "sedmag: aborted\n")
    assert list(tmp_path.iterdir()) == []


def test_a_sigterm_as_soon_as_the_output_exists_is_a_success(tmp_path):
    """The real process: SIGTERM the moment m.json appears (after the commit point)."""
    import sys
    import time

    proc = subprocess.Popen([sys.executable, "-m", "sedmag", *RUN, "--quiet"], cwd=tmp_path,
                            text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + HANG_GUARD_S
        while not (tmp_path / "m.json").exists() and proc.poll() is None:
            assert time.monotonic() < deadline
            time.sleep(0.0005)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=HANG_GUARD_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err
    assert err in ("", "sedmag: note: SIGTERM arrived after the outputs were written; they "
                       "are complete, so the command finished\n")
    assert json.loads((tmp_path / "m.json").read_text())["sensors"] == 12
