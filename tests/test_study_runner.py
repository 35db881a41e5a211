"""Running a study into its store: resume, any worker count, errors, SIGKILL and Ctrl-C.

The kill and Ctrl-C tests run ``sedmag reproduce`` as a subprocess with a marker in its
environment, so that any process it left behind (a worker) can be found in /proc.
"""

import json
import os
import random
import signal
import time
import uuid

import pytest

from contract import HANG_GUARD_S
from proc_helpers import journal_ids, start, wait_gone, wait_rows
from sedmag.core.errors import SedmagError
from sedmag.study import canonical_rows, load_study, run_study
from sedmag.study.executors import cap_workers, make_executor


def test_rerun_runs_only_the_missing_missions(study_file, tmp_path):
    study = load_study(str(study_file(seeds=2)))
    first = run_study(study, tmp_path / "s", workers=1, progress=False)
    assert first.ran == first.total == 12 and first.previously_done == 0
    journal = tmp_path / "s" / "missions.jsonl"
    lines = journal.read_text().splitlines(keepends=True)
    journal.write_text("".join(lines[:5]))  # as if killed after 5 missions
    second = run_study(study, tmp_path / "s", workers=1, progress=False)
    assert (second.previously_done, second.ran) == (5, 7)
    assert sorted(journal_ids(tmp_path / "s")) == sorted(r["task_id"] for r in first.rows)
    assert canonical_rows(second.rows) == canonical_rows(first.rows)
    third = run_study(study, tmp_path / "s", workers=1, progress=False)
    assert third.ran == 0


def test_same_rows_for_any_worker_count(study_file, tmp_path):
    study = load_study(str(study_file(seeds=1)))
    one = run_study(study, tmp_path / "one", workers=1, progress=False)
    two = run_study(study, tmp_path / "two", workers=2, progress=False)
    assert "2 local worker processes" in two.executor or cap_workers(2) == 1
    assert canonical_rows(one.rows) == canonical_rows(two.rows)
    row = one.rows[0]
    assert json.loads(row["planner_options"])["name"] == row["planner"]
    assert json.loads(row["scenario"])["region_size"] == 50
    assert row["sedmag_version"] and row["deployment_sha256"] is None


def test_workers_are_capped_at_the_cores():
    assert cap_workers(100000) == (os.cpu_count() or 1)
    executor = make_executor(100000)
    assert getattr(executor, "workers", 1) <= (os.cpu_count() or 1)


def test_a_mission_error_names_the_series_and_keeps_finished_rows(study_file, tmp_path):
    apart = tmp_path / "apart.txt"
    apart.write_text("1 0 0\n2 50 0\n")  # two sensors out of range: not connected
    extra = (f'[[series]]\nlabel = "SEDMAG x2"\nplanner = "sedmag"\n'
             f'scenario = {{ deployment = "{apart}" }}\n')
    study = load_study(str(study_file(seeds=1, extra=extra)))
    with pytest.raises(SedmagError) as info:
        run_study(study, tmp_path / "s", workers=1, progress=False)
    message = str(info.value)
    assert "series 'SEDMAG x2' (planner 'sedmag')" in message and "apart.txt" in message
    assert "\n" not in message
    assert len(journal_ids(tmp_path / "s")) == 3  # the missions before it are kept


def test_a_deployment_file_is_hashed_into_every_row(tmp_path, intel_lab):
    f = tmp_path / "lab.toml"
    f.write_text(f'[study]\nname = "lab"\nseeds = 1\n[scenario]\ndeployment = "{intel_lab}"\n'
                 f'[[series]]\nplanner = "zcurve"\n')
    summary = run_study(load_study(str(f)), tmp_path / "s", workers=1, progress=False)
    import hashlib

    assert summary.rows[0]["deployment_sha256"] == hashlib.sha256(
        intel_lab.read_bytes()).hexdigest()
    assert summary.rows[0]["sensors"] == 54


@pytest.mark.slow
def test_sigkill_five_times_then_rerun_gives_every_mission_once(study_file, tmp_path):
    path = str(study_file(seeds=4))
    reference = run_study(load_study(path), tmp_path / "ref" / "store", workers=1,
                          progress=False)
    out = tmp_path / "killed"
    rng = random.Random(20261213)
    kills = 0
    for _ in range(5):
        marker = uuid.uuid4().hex
        proc = start([path, "--out", str(out), "--workers", "2"], marker)
        time.sleep(rng.uniform(1.0, 3.0))
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            kills += 1
        proc.wait(timeout=HANG_GUARD_S)
        assert wait_gone(marker, HANG_GUARD_S), "a worker outlived its killed parent"
    assert kills >= 3  # the kills landed mid-run
    marker = uuid.uuid4().hex
    proc = start([path, "--out", str(out), "--workers", "2"], marker)
    assert proc.wait(timeout=300) == 0, proc.stderr.read()
    ids = journal_ids(out / "store")
    assert len(ids) == len(set(ids)) == reference.total  # every mission exactly once
    rows = [json.loads(line) for line in (out / "store" / "missions.jsonl").read_text()
            .splitlines()]
    assert canonical_rows(rows) == canonical_rows(reference.rows)
    assert (out / "report.md").exists()


def test_one_ctrl_c_stops_keeps_rows_and_leaves_no_workers(study_file, tmp_path):
    path = str(study_file(seeds=4))
    marker = uuid.uuid4().hex
    out = tmp_path / "out"
    proc = start([path, "--out", str(out), "--workers", "2"], marker,
                  start_new_session=True)
    wait_rows(out / "store", 2)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal does: the whole process group
    code = proc.wait(timeout=HANG_GUARD_S)  # stopped early: fewer rows than missions, below
    stderr = proc.stderr.read()
    assert code == 130, stderr
    assert "interrupted" in stderr and "rerun the same command" in stderr
    assert "Traceback" not in stderr
    assert wait_gone(marker, HANG_GUARD_S), "worker processes left behind"
    ids = journal_ids(out / "store")
    assert 2 <= len(ids) < 24 and len(ids) == len(set(ids))
    assert (out / "store" / "missions.parquet").exists()  # exported on the way out


def test_a_second_ctrl_c_exits_at_once(monkeypatch):
    """The handler itself: the first SIGINT asks to stop, the second kills the workers
    and exits at once (os._exit is replaced to observe it)."""
    from sedmag.study import runner

    class Spy:
        abandoned = False
        in_mission = False

        def abandon(self):
            self.abandoned = True

    exits = []
    monkeypatch.setattr(runner.os, "_exit", lambda code: exits.append(code))
    spy = Spy()
    with runner._sigint(spy) as stop:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        assert stop.is_set() and not exits and not spy.abandoned
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        assert exits == [130] and spy.abandoned
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_ctrl_c_interrupts_a_mission_running_in_this_process(study_file, tmp_path):
    """With --workers 1, Ctrl-C does not wait for the running mission to end."""
    marker = uuid.uuid4().hex
    out = tmp_path / "out"
    big = study_file(seeds=1, name="big.toml").read_text().replace(
        "region_size = 50", "region_size = 400")  # 2,560-3,840 sensors: 5-10 s each
    path = tmp_path / "big.toml"
    path.write_text(big)
    proc = start([str(path), "--out", str(out), "--workers", "1"], marker,
                  start_new_session=True)
    deadline = time.monotonic() + HANG_GUARD_S
    while not (out / "store" / "manifest.json").exists():  # the store opens, then missions
        assert time.monotonic() < deadline
        time.sleep(0.05)
    time.sleep(1.0)  # inside the first mission (several seconds long)
    os.killpg(proc.pid, signal.SIGINT)
    code = proc.wait(timeout=HANG_GUARD_S)
    stderr = proc.stderr.read()
    assert code == 130 and "interrupted" in stderr, stderr
    assert not journal_ids(out / "store")  # the running mission was interrupted, not ended
