"""Hostile input, round three (issue 20): stores edited by hand, studies and sweeps too big
to run, numbers at the edge of floating point, given to the real command line.

Every refusal keeps the contract (tests/contract.py): one ``sedmag: error:`` line, a user
error's exit status, no traceback, and nothing made or deleted.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from contract import assert_refused, run_in_process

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
