"""Outputs are all-or-nothing across crashes (SIGKILL included), Ctrl-C stops cleanly,
and the exact visiting-order search does not depend on the machine's load."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import sedmag.planning.ordering.exact
from contract import HANG_GUARD_S, run_in_process
from sedmag import Scenario, get_planner, run_mission
from sedmag.core.errors import OutputError
from sedmag.io.commit import (
    STAGING_PREFIX,
    Output,
    _new_lock,
    check_outputs,
    commit_files,
    recover_stale,
)
from sedmag.planning.ordering import exact_dft_order

SRC = str(Path(__file__).resolve().parents[1] / "src")


def hidden(directory: Path) -> list[str]:
    return [p.name for p in directory.iterdir() if p.name.startswith(".")]


def old_files(directory: Path) -> list[Path]:
    paths = [directory / n for n in ("m.json", "t.csv", "p.png")]
    for p in paths:
        p.write_text("old")
    return paths


def crash_child(directory: Path, patch: str) -> int:
    """Run commit_files over three files in a child that SIGKILLs itself as ``patch``
    says; its exit status (negative: killed by that signal)."""
    head = textwrap.dedent(f"""
        import os, signal, sys
        sys.path.insert(0, {SRC!r})
        import sedmag.io.commit as out
        calls = [0]
    """)
    tail = textwrap.dedent(f"""
        d = {str(directory)!r}
        out.commit_files([(d + "/m.json", "new"), (d + "/t.csv", "new"),
                          (d + "/p.png", b"new")])
    """)
    code = head + patch + tail
    return subprocess.run([sys.executable, "-c", code], timeout=HANG_GUARD_S).returncode


KILL_ON_SECOND_WRITE = """
real_write = out._write
def _write(path, content, mode):
    calls[0] += 1
    if calls[0] == 2:
        os.kill(os.getpid(), signal.SIGKILL)
    real_write(path, content, mode)
out._write = _write
"""

KILL_BETWEEN_RENAMES = """
real_replace = os.replace
def replace(a, b):
    real_replace(a, b)
    if not str(b).endswith(("lock", "MANIFEST.json")):
        calls[0] += 1
        if calls[0] == 1:
            os.kill(os.getpid(), signal.SIGKILL)
out.os.replace = replace
"""


def test_commit_writes_every_file_and_leaves_nothing_hidden(tmp_path):
    commit_files([(tmp_path / "a.json", "A"), (tmp_path / "b.png", b"B")])
    assert (tmp_path / "a.json").read_text() == "A"
    assert (tmp_path / "b.png").read_bytes() == b"B"
    assert hidden(tmp_path) == []


def test_sigkill_before_the_manifest_changes_no_target(tmp_path):
    paths = old_files(tmp_path)
    assert crash_child(tmp_path, KILL_ON_SECOND_WRITE) == -signal.SIGKILL
    assert [p.read_text() for p in paths] == ["old"] * 3
    assert len([n for n in hidden(tmp_path) if n.startswith(STAGING_PREFIX)]) == 1
    notes = recover_stale([tmp_path])
    assert notes and "removed an incomplete staging directory" in notes[0]
    assert [p.read_text() for p in paths] == ["old"] * 3
    assert hidden(tmp_path) == []


def test_sigkill_between_renames_is_rolled_forward_by_the_next_run(tmp_path):
    paths = old_files(tmp_path)
    assert crash_child(tmp_path, KILL_BETWEEN_RENAMES) == -signal.SIGKILL
    assert sorted(p.read_text() for p in paths) == ["new", "old", "old"]  # mid-commit
    # the next command that writes here finishes the interrupted set first
    code, _, stderr = run_in_process(["run", "--quiet", "--sensors", "10", "--region-size",
                                      "20", "--json", "other.json"], tmp_path)
    assert code == 0, stderr
    assert "sedmag: note: finished an interrupted write of 3 files" in stderr
    assert [p.read_bytes() for p in paths] == [b"new"] * 3
    assert hidden(tmp_path) == []


def test_staging_spread_over_two_directories_recovers_from_either(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    one.mkdir()
    two.mkdir()
    code = textwrap.dedent(f"""
        import os, signal, sys
        sys.path.insert(0, {SRC!r})
        import sedmag.io.commit as out
        real_replace = os.replace
        def replace(a, b):
            real_replace(a, b)
            if str(b).endswith("MANIFEST.json"):
                os.kill(os.getpid(), signal.SIGKILL)
        out.os.replace = replace
        out.commit_files([({str(one)!r} + "/a", "A"), ({str(two)!r} + "/b", "B")])
    """)
    assert subprocess.run([sys.executable, "-c", code], timeout=HANG_GUARD_S).returncode < 0
    assert not (one / "a").exists() and not (two / "b").exists()
    recover_stale([two])  # the secondary finds the primary's manifest
    assert (one / "a").read_text() == "A" and (two / "b").read_text() == "B"
    assert hidden(one) == [] and hidden(two) == []


def test_a_live_writers_staging_directory_is_left_alone(tmp_path):
    stage = tmp_path / f"{STAGING_PREFIX}live"
    stage.mkdir()
    held = _new_lock(stage)
    assert recover_stale([tmp_path]) == []
    assert stage.exists()
    held.close()  # the writer is gone
    assert recover_stale([tmp_path])
    assert not stage.exists()


def test_failed_write_changes_nothing_and_cleans_up(tmp_path, monkeypatch):
    import sedmag.io.commit as out

    paths = old_files(tmp_path)
    real = out._write
    calls = []

    def failing(path, content, mode):
        calls.append(path)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        real(path, content, mode)

    monkeypatch.setattr(out, "_write", failing)
    with pytest.raises(OutputError, match="cannot write .*t.csv: No space left"):
        commit_files([(paths[0], "new"), (paths[1], "new"), (paths[2], "new")])
    assert [p.read_text() for p in paths] == ["old"] * 3
    assert hidden(tmp_path) == []


def test_interrupt_after_the_commit_point_still_finishes_the_set(tmp_path, monkeypatch):
    import sedmag.io.commit as out

    paths = old_files(tmp_path)
    real = os.replace
    calls = []

    def interrupted(a, b):
        real(a, b)
        if not str(b).endswith(("lock", "MANIFEST.json")):
            calls.append(b)
            if len(calls) == 1:
                raise KeyboardInterrupt

    monkeypatch.setattr(out.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        commit_files([(p, "new") for p in paths])
    monkeypatch.undo()
    assert [p.read_text() for p in paths] == ["new"] * 3
    assert hidden(tmp_path) == []


def test_check_outputs_refuses_same_file_through_another_name(tmp_path):
    (tmp_path / "sub").mkdir()
    a = Output("--json", tmp_path / "m.json", lambda: "")
    b = Output("--trace", tmp_path / "sub" / ".." / "m.json", lambda: "")
    with pytest.raises(OutputError, match="--json and --trace name the same file"):
        check_outputs([a, b])
    (tmp_path / "m.json").write_text("x")
    os.symlink(tmp_path / "m.json", tmp_path / "link.csv")
    c = Output("--trace", tmp_path / "link.csv", lambda: "")
    with pytest.raises(OutputError, match="same file"):
        check_outputs([a, c])


def test_failed_mission_leaves_no_file_and_no_staging(tmp_path):
    field = tmp_path / "in"
    field.mkdir()
    (field / "apart.txt").write_text("1 0 0\n2 50 0\n")  # two sensors out of range
    out = tmp_path / "out"
    out.mkdir()
    code, _, stderr = run_in_process(["run", "--quiet", "--deployment",
                                      str(field / "apart.txt"), "--json", "m.json", "--trace",
                                      "t.csv", "--plot", "p.png"], out)
    assert code == 1 and "connected" in stderr
    assert os.listdir(out) == []


# --- Ctrl-C ---------------------------------------------------------------------------


@pytest.fixture
def start():
    """Start ``python -m sedmag ARGS`` children; whatever is left is killed at the end
    (with any worker processes), so a failing test leaves nothing running."""
    started: list[subprocess.Popen[str]] = []

    def _start(args: list[str], cwd: Path) -> subprocess.Popen[str]:
        proc = subprocess.Popen([sys.executable, "-m", "sedmag", *args], cwd=cwd, text=True,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        started.append(proc)
        return proc

    yield _start
    for proc in started:
        if proc.poll() is None:
            for child in _children(proc.pid):
                os.kill(child, signal.SIGKILL)
            proc.kill()
            proc.communicate()


def _wait_busy(proc: subprocess.Popen[str], cpu_s: float = 4.0) -> None:
    """Wait until the child has used ``cpu_s`` of CPU (imports done, mission running:
    importing numba, scipy and shapely alone took over 1.5 CPU-s on a fresh clone)."""
    deadline = time.monotonic() + HANG_GUARD_S
    while time.monotonic() < deadline:
        fields = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        if (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK") >= cpu_s:
            return
        time.sleep(0.1)
    raise AssertionError("the child never got busy")


def _children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


def _gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return True
    return state == "Z"


BIG_RUN = ["run", "--quiet", "--sensors", "6000", "--region-size", "500", "--json", "m.json",
           "--trace", "t.csv"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["sigint", "sigterm"])
def test_a_stop_signal_ends_a_mission_with_one_line_and_no_file(tmp_path, start, sig):
    proc = start(BIG_RUN, tmp_path)
    _wait_busy(proc)
    proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=HANG_GUARD_S)
    assert proc.returncode == 128 + sig  # 130 for SIGINT
    assert stderr == "sedmag: aborted\n"
    assert os.listdir(tmp_path) == []


def _importing_numpy(proc: subprocess.Popen[str]) -> None:
    """Wait until the child maps numpy's compiled core: it is loading the CLI's
    dependencies (1-2 CPU-s), long before the CLI's own signal handling exists."""
    deadline = time.monotonic() + HANG_GUARD_S
    while time.monotonic() < deadline:
        if "_multiarray_umath" in Path(f"/proc/{proc.pid}/maps").read_text():
            return
        time.sleep(0.005)
    raise AssertionError("the child never imported numpy")


def test_ctrl_c_while_the_command_loads_is_one_line_too(tmp_path, start):
    proc = start(BIG_RUN, tmp_path)
    _importing_numpy(proc)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=HANG_GUARD_S)
    assert (proc.returncode, stderr) == (130, "sedmag: aborted\n")
    assert os.listdir(tmp_path) == []


def test_second_sigint_exits_at_once(tmp_path, start):
    proc = start(BIG_RUN, tmp_path)
    _wait_busy(proc)
    proc.send_signal(signal.SIGINT)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=HANG_GUARD_S)
    assert proc.returncode == 130
    assert os.listdir(tmp_path) == []


def test_sigint_stops_a_sweep_and_its_workers(tmp_path, start):
    proc = start(["sweep", "--quiet", "--sensors", "2000", "--seeds", "4", "--workers", "2",
                   "--rows", "r.jsonl"], tmp_path)
    deadline = time.monotonic() + HANG_GUARD_S
    while len(_children(proc.pid)) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    workers = _children(proc.pid)
    assert workers, "the sweep started no workers"
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=HANG_GUARD_S)
    assert proc.returncode == 130
    assert stderr == "sedmag: aborted\n"
    time.sleep(0.5)
    assert all(_gone(w) for w in workers)
    assert os.listdir(tmp_path) == []


# --- the exact search: budgeted by expansions, not by the clock --------------------------


def _graph(n: int = 40, size: float = 40.0):
    from sedmag import build_deployment
    from sedmag.world.truth import World

    sc = Scenario(sensors=n, region=((0, 0), (size, 0), (size, size), (0, size)))
    seqs = np.random.SeedSequence(0).spawn(3)
    world = World(build_deployment(sc, np.random.default_rng(seqs[0])), sc,
                  np.random.default_rng(seqs[1]))
    return world.hello().links


def test_exact_search_is_the_same_on_a_slow_machine(monkeypatch):
    g = _graph()
    fast = exact_dft_order(g, 0, max_expansions=3000)
    clock = [0.0]

    def slow() -> float:  # every reading of the clock is an hour later
        clock[0] += 3600.0
        return clock[0]

    monkeypatch.setattr(sedmag.planning.ordering.exact.time, "monotonic", slow)
    slowed = exact_dft_order(g, 0, max_expansions=3000)
    assert fast.stopped_by == slowed.stopped_by == "expansions"
    assert fast.expanded == slowed.expanded == 3000
    assert np.array_equal(fast.order, slowed.order)
    timed = exact_dft_order(g, 0, max_expansions=3000, time_limit_s=10.0)
    assert timed.stopped_by == "time" and timed.expanded < 3000


def test_planner_reports_whether_the_exact_order_is_reproducible():
    sc = Scenario(sensors=25, region=((0, 0), (30, 0), (30, 30), (0, 30)))
    a, b = (run_mission(sc, get_planner("sedmag", order_method="exact-dft",
                                        exact_max_expansions=500), seed=4) for _ in range(2))
    assert a.planner_info["reproducible"] is True
    assert a.planner_info["order_expansions"] <= 500
    assert json.dumps(a.planner_info) == json.dumps(b.planner_info)
    assert a.path_length_m == b.path_length_m
    timed = run_mission(sc, get_planner("ssedmag", order_method="exact-dft",
                                        exact_time_limit_s=5.0), seed=4)
    assert timed.planner_info["reproducible"] is False


def test_a_stop_inside_compiled_code_is_a_stop_not_a_crash(monkeypatch):
    """A Ctrl-C while numba code calls back into Python (e.g. unpickling a cached
    constant) reaches us as a SystemError caused by the KeyboardInterrupt; the study
    runner counted it as a crashed mission (seen on a run of the whole suite)."""
    import sedmag.study.tasks as tasks
    from sedmag.core.errors import stop_signal_cause

    def wrapped() -> SystemError:
        try:
            try:
                raise KeyboardInterrupt
            except KeyboardInterrupt as ki:
                raise SystemError("returned a result with an exception set") from ki
        except SystemError as exc:
            return exc

    assert isinstance(stop_signal_cause(wrapped()), KeyboardInterrupt)
    assert stop_signal_cause(ValueError("a bug")) is None

    def boom(task):
        raise wrapped()

    monkeypatch.setattr(tasks, "run_task", boom)
    with pytest.raises(KeyboardInterrupt):
        tasks.run_task_safe(type("Task", (), {"task_id": "t"})())
