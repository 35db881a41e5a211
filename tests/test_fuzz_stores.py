"""Fuzzing study files and results stores with hypothesis (issue 20): structure-aware
strategies, not only random bytes.

* **Study TOML files**: a valid tiny study, then mutated keys (unknown, missing), values
  (any type, huge and negative integers, NaN, long lists), and encodings (UTF-16, a
  byte-order mark, NUL bytes, cut bytes). ``reproduce`` must accept it or refuse it
  cleanly. To stay fast the executor is a stand-in: it checks every task's scenario,
  flies the first mission for real when the field is tiny, and stops.
* **Store journals and manifests**: a real finished store (2 missions), then valid rows
  with mutated fields, foreign rows, dropped or extra columns, repeated lines, torn last
  lines, binary and UTF-16 bytes, and damaged or deleted manifests. ``reproduce`` (with
  and without ``--report-only``) must succeed or refuse.

The contract: success, or one ``sedmag: error:`` line with a user error's exit status (1
or 2), never 70, never a traceback; a refusal changes no store file, and a success never
drops a journal line that was there (no silent rerun).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from contract import run_in_process
from sedmag.study.tasks import ROW_SCHEMA

#: Examples per test: 30 by default (seconds); SEDMAG_FUZZ_EXAMPLES=500 for a deeper run.
FAST = settings(max_examples=int(os.environ.get("SEDMAG_FUZZ_EXAMPLES", "30")), deadline=None,
                derandomize=True,
                suppress_health_check=[HealthCheck.too_slow,
                                       HealthCheck.function_scoped_fixture])


class StopBeforeFlying(BaseException):  # noqa: N818 - a signal, not an error
    """Raised by the stand-in executor: the study was accepted."""


def _check_refusal(code: int, stderr: str) -> None:
    lines = stderr.splitlines()
    assert code in (1, 2), stderr
    assert len(lines) == 1, stderr
    assert lines[0].startswith("sedmag: error: "), stderr
    assert "internal error" not in lines[0] and "Traceback" not in stderr, stderr


# --- study files ----------------------------------------------------------------------

def _key(k: str) -> str:
    return k if k and all(c.isalnum() or c in "_-" for c in k) else json.dumps(k)


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") \
            if math.isinf(value) else repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return "{" + ", ".join(f"{_key(k)} = {_toml(v)}" for k, v in value.items()) + "}"


def _study_text(data: dict[str, Any]) -> str:
    out = []
    for table, body in data.items():
        if isinstance(body, list) and body and all(isinstance(b, dict) for b in body):
            for entry in body:
                out.append(f"[[{_key(table)}]]")
                out += [f"{_key(k)} = {_toml(v)}" for k, v in entry.items()]
        elif isinstance(body, dict):
            out.append(f"[{_key(table)}]")
            out += [f"{_key(k)} = {_toml(v)}" for k, v in body.items()]
        else:
            out.insert(0, f"{_key(table)} = {_toml(body)}")
    return "\n".join(out) + "\n"


_text = st.text(st.characters(blacklist_categories=("Cs",)), max_size=12)
_scalar = st.one_of(st.booleans(), st.integers(-2**70, 2**70), st.sampled_from(
    [0, -1, -5, 1, 2, 10**12, 2**63, 2**64, 10**30]), st.floats(allow_nan=True), _text,
    st.sampled_from(["zcurve", "sedmag", "grown", "uniform", "0@5", "1@5", "x@y", ""]))
_values = st.recursive(_scalar, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(_text, inner, max_size=3)), max_leaves=8)
_keys = st.one_of(st.sampled_from(
    ["name", "seeds", "first_seed", "title", "sensors", "density", "drones", "region_size",
     "region", "sigma", "altitude", "min_beacons", "beacon_loss", "dead_sensors",
     "drone_failure", "battery_j", "layout", "deployment", "planner", "label", "options",
     "scenario", "x", "y", "where", "series", "file", "fake"]), _text)
_tables = st.sampled_from(["study", "scenario", "grid", "series", "figure", "bogus"])


@st.composite
def studies(draw: st.DrawFn) -> bytes:
    """A tiny valid study, mutated, in some encoding."""
    data: dict[str, Any] = {
        "study": {"name": "fz", "seeds": draw(st.integers(1, 2)),
                  "first_seed": draw(st.integers(0, 3))},
        "scenario": {"sensors": draw(st.integers(6, 12)),
                     "region_size": draw(st.sampled_from([25, 30.0, 35]))},
        "series": [{"planner": draw(st.sampled_from(["zcurve", "scan"]))}],
    }
    if draw(st.booleans()):
        data["grid"] = {draw(st.sampled_from(["sigma", "min_beacons", "altitude"])):
                        draw(st.sampled_from([[1.0, 2.0], [3, 4], [0.5]]))}
    if draw(st.booleans()):
        data["figure"] = [{"y": "rmse_m", "x": draw(st.sampled_from(["sensors", "sigma_db"]))}]
    for _ in range(draw(st.integers(0, 3))):
        table = draw(_tables)
        op = draw(st.sampled_from(["set", "set", "drop", "table"]))
        body = data.get(table)
        if op == "table":
            data[table] = draw(_values)
            continue
        if isinstance(body, list) and body and isinstance(body[0], dict):
            body = body[0]
        if not isinstance(body, dict):
            body = data.setdefault(table, {}) if table not in data else None
        if body is None:
            continue
        key = draw(_keys)
        if op == "drop" and body:
            body.pop(draw(st.sampled_from(sorted(body))), None)
        else:
            body[key] = draw(_values)
    text = _study_text(data)
    encoding = draw(st.sampled_from(["utf-8"] * 6 + ["utf-8-sig", "utf-16", "nul", "cut"]))
    if encoding == "nul":
        return text.encode() + b"\x00"
    if encoding == "cut":
        raw = text.encode()
        return raw[:draw(st.integers(0, len(raw)))]
    return text.encode(encoding)


class _StandIn:
    """Checks every task, flies the first one when its field is tiny, then stops."""

    description = "stand-in"

    def prepare(self) -> None:
        pass

    def kill(self) -> None:
        pass

    def abandon(self) -> None:
        pass

    def outcomes(self, tasks, should_stop):  # noqa: ANN001, ANN201
        from sedmag.planners import get_planner
        from sedmag.study.tasks import build_scenario, run_task_safe

        for t in tasks:
            build_scenario(t.scenario)
            get_planner(t.planner, **t.options)
        first = tasks[0]
        scenario = build_scenario(first.scenario)
        if scenario.density_per_m2 is None and scenario.sensors <= 12 and (
                scenario.region is None or max(abs(c) for p in scenario.region
                                               for c in p) <= 40):
            yield run_task_safe(first)
        raise StopBeforeFlying


@pytest.fixture
def stand_in(monkeypatch):
    import sedmag.study.runner

    monkeypatch.setattr(sedmag.study.runner, "make_executor", lambda *a, **k: _StandIn())


@FAST
@given(data=studies())
def test_generated_study_files_keep_the_contract(stand_in, data):
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        (cwd / "s.toml").write_bytes(data)
        try:
            code, _, err = run_in_process(["reproduce", "s.toml", "--out", "out", "--quiet",
                                           "--workers", "1"], cwd)
        except StopBeforeFlying:
            event("accepted")
            return
        if code == 0:
            event("flown")
            return
        _check_refusal(code, err)
        assert sorted(os.listdir(cwd)) == ["s.toml"], "a refused study left a file"
        event("refused")


# --- store journals and manifests -----------------------------------------------------

TINY = """[study]
name = "tiny"
seeds = 2
[scenario]
region_size = 30
sensors = 12
[[series]]
planner = "zcurve"
[[figure]]
id = "rmse"
x = "sensors"
y = "rmse_m"
"""


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("fuzzstore")
    (root / "tiny.toml").write_text(TINY)
    code, _, err = run_in_process(["reproduce", "tiny.toml", "--out", "out", "--quiet",
                                   "--workers", "1"], root)
    assert code == 0, err
    return root


_json = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70),
              st.floats(allow_nan=False, allow_infinity=False), _text),
    lambda inner: st.one_of(st.lists(inner, max_size=3),
                            st.dictionaries(_text, inner, max_size=3)), max_leaves=6)
_columns = st.sampled_from([name for name, _, _ in ROW_SCHEMA])


@st.composite
def journal_edits(draw: st.DrawFn, lines: list[bytes]) -> tuple[bytes, int]:
    """The journal's new bytes and how many of its original lines are kept unchanged in
    front (the lines a successful run must keep)."""
    rows = [json.loads(line) for line in lines]
    kind = draw(st.sampled_from(["field", "field", "drop", "extra", "foreign", "repeat",
                                 "torn", "raw", "encoding", "blank"]))
    index = draw(st.integers(0, len(rows) - 1))
    row = dict(rows[index])
    if kind == "field":
        row[draw(_columns)] = draw(st.one_of(_json, st.sampled_from(
            [math.nan, math.inf, 2**64, -1, 0, 10**30, "abc", True])))
    elif kind == "drop":
        del row[draw(_columns)]
    elif kind == "extra":
        row[draw(_text)] = draw(_json)
    elif kind == "foreign":
        for column in draw(st.lists(st.sampled_from(
                ["task_id", "study", "series", "seed", "task_index", "planner",
                 "deployment_sha256"]), min_size=1, max_size=3)):
            row[column] = draw(st.one_of(_text, st.integers(0, 9)))
    if kind in ("field", "drop", "extra", "foreign"):
        new = [json.dumps(r).encode() for r in rows]
        new[index] = json.dumps(row).encode()
        return b"\n".join(new) + b"\n", index
    whole = b"\n".join(lines) + b"\n"
    if kind == "repeat":
        return whole + lines[index] + b"\n", len(lines)
    if kind == "torn":
        return whole + lines[index][:draw(st.integers(1, len(lines[index]) - 1))], len(lines)
    if kind == "blank":
        return whole + b"\n" * draw(st.integers(1, 2)), len(lines)
    if kind == "encoding":
        return whole.decode().encode(draw(st.sampled_from(["utf-16", "utf-32"]))), 0
    junk = draw(st.binary(min_size=1, max_size=40))
    at = draw(st.sampled_from(["end", "newline", "start"]))
    if at == "start":
        return junk + b"\n" + whole, 0
    return whole + junk + (b"\n" if at == "newline" else b""), len(lines)


@st.composite
def manifest_edits(draw: st.DrawFn, manifest: dict[str, Any]) -> bytes | None:
    """The manifest's new bytes, or None to delete it."""
    kind = draw(st.sampled_from(["drop", "value", "whole", "bytes", "delete"]))
    m = dict(manifest)
    if kind == "drop":
        del m[draw(st.sampled_from(sorted(m)))]
    elif kind == "value":
        m[draw(st.sampled_from(sorted(m)))] = draw(_json)
    elif kind == "whole":
        return json.dumps(draw(_json)).encode()
    elif kind == "bytes":
        return draw(st.binary(max_size=60))
    else:
        return None
    return json.dumps(m).encode()


def _store_contract(cwd: Path, journal_before: bytes, kept: int, report_only: bool) -> None:
    store = cwd / "out" / "store"
    files = {p.name: p.read_bytes() for p in store.iterdir()}
    args = ["reproduce", "tiny.toml", "--out", "out", "--quiet", "--workers", "1"]
    code, _, err = run_in_process(args + (["--report-only"] if report_only else []), cwd)
    if code == 0:
        event("accepted")
        journal = (store / "missions.jsonl").read_bytes()
        keep = b"".join(line + b"\n" for line in journal_before.split(b"\n")[:kept])
        assert journal.startswith(keep), "a successful run dropped journal lines"
        return
    event("refused")
    _check_refusal(code, err)
    assert {p.name: p.read_bytes() for p in store.iterdir()} == files, "a refusal changed " \
                                                                         "the store"


@FAST
@given(data=st.data(), report_only=st.booleans())
def test_edited_journals_keep_the_contract(finished, data, report_only):
    lines = (finished / "out" / "store" / "missions.jsonl").read_bytes().splitlines()
    new, kept = data.draw(journal_edits(lines))
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        shutil.copytree(finished, cwd, dirs_exist_ok=True)
        (cwd / "out" / "store" / "missions.jsonl").write_bytes(new)
        _store_contract(cwd, new, kept, report_only)


@FAST
@given(data=st.data(), report_only=st.booleans())
def test_edited_manifests_keep_the_contract(finished, data, report_only):
    manifest = json.loads((finished / "out" / "store" / "manifest.json").read_text())
    new = data.draw(manifest_edits(manifest))
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        shutil.copytree(finished, cwd, dirs_exist_ok=True)
        path = cwd / "out" / "store" / "manifest.json"
        if new is None:
            path.unlink()
        else:
            path.write_bytes(new)
        journal = (cwd / "out" / "store" / "missions.jsonl").read_bytes()
        _store_contract(cwd, journal, journal.count(b"\n"), report_only)
