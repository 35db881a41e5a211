"""Reading a store's files back, trusting nothing: the manifest and every journal row are
checked before a run resumes from them or a report is drawn from them.

A store can be edited by hand, copied into, truncated or half-overwritten. What is
checked (docs/inputs.md, "Results stores"):

* ``manifest.json`` is a UTF-8 JSON object with the keys the store writes (``study``,
  ``definition_sha256``, ``definition``, ``schema``, ``created``, ``sessions``), its
  ``schema`` names the columns of :data:`~sedmag.study.tasks.ROW_SCHEMA`, and its
  ``definition_sha256`` is the study's (the study's identity);
* every journal line is UTF-8 JSON text holding one object with exactly the schema's
  columns, each of its type (``null`` only where a real row can hold it:
  :data:`~sedmag.study.tasks.REQUIRED_COLUMNS` never), with finite numbers, counts that
  fit 64 bits and the ranges a mission produces (sensors and drones >= 1, unlocalized
  sensors within the sensors);
* every row is one of the study's missions: its ``task_id`` is a task of the study and
  its index, study, series, planner, seed and deployment hash are that task's.

The one tolerated damage is the one a kill leaves: a last line without its newline that
is the start of a row (the store writes each row with one ``write``); it is cut off when
the store is opened for writing. Anything else is a :class:`StoreError` naming the file,
the line and the fix.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sedmag.core.errors import SedmagError
from sedmag.core.inputs import collection_paused
from sedmag.study.tasks import REQUIRED_COLUMNS, ROW_SCHEMA

__all__ = ["MANIFEST_KEYS", "StoreError", "row_identity", "read_journal", "read_manifest"]

#: The keys of ``manifest.json``, with the JSON types each must have.
MANIFEST_KEYS: dict[str, tuple[type, ...]] = {
    "study": (str, type(None)), "definition_sha256": (str,), "definition": (dict,),
    "schema": (list,), "created": (str,), "sessions": (list,)}

#: Row columns that identify the mission, checked against the study's task.
IDENTITY_COLUMNS = ("task_index", "study", "series", "planner", "seed", "deployment_sha256")

#: Every row starts with this text (``json.dumps`` of a dict whose first key is
#: ``task_id``): a torn last line is a prefix of a row, so it starts with (a part of) it.
_ROW_START = b'{"task_id":'

_INT64 = 2 ** 63
_EXACT_FLOAT_INT = 2 ** 53
_TYPES = dict((name, kind) for name, kind, _ in ROW_SCHEMA)
_COLUMN_ORDER = tuple(_TYPES)
_JSON_NAME = {list: "array", int: "number", float: "number", str: "string", bool: "boolean",
              type(None): "null"}
_KIND_NAME = {"str": "a string", "int": "an integer", "float": "a number", "bool": "true or false"}
_FIX = "repair or delete that line, or rerun with --restart to start the study over"


class StoreError(SedmagError):
    """A store that cannot be used as asked (other study, in use, damaged)."""


def row_identity(task: Any) -> dict[str, Any]:
    """The identity columns a row of ``task`` (a :class:`~sedmag.study.tasks.MissionTask`)
    must hold."""
    return {"task_index": task.index, "study": task.study, "series": task.series,
            "planner": task.planner, "seed": task.seed,
            "deployment_sha256": task.deployment_sha256}


def read_manifest(path: Path, missions: int) -> dict[str, Any]:
    """The checked manifest at ``path``; ``missions`` (lines in the journal) goes into the
    message of a damaged one, so the user knows what ``--restart`` discards."""
    store = path.parent
    discard = f"rerun with --restart to start the study over (discarding its {missions} " \
              f"missions)"
    try:
        text = path.read_bytes().decode("utf-8")
        with collection_paused():
            manifest = json.loads(text, parse_constant=_no_constant)
    except OSError as exc:
        raise StoreError(f"store {store}: cannot read {path}: {exc.strerror}; restore it or "
                         f"{discard}") from None
    except (ValueError, RecursionError):
        raise StoreError(f"store {store}: {path} is not valid UTF-8 JSON; restore it or "
                         f"{discard}") from None
    if not isinstance(manifest, dict):
        raise StoreError(f"store {store}: {path} holds {type(manifest).__name__} JSON, not "
                         f"the store's manifest object; restore it or {discard}")
    for key, types in MANIFEST_KEYS.items():
        if key not in manifest:
            raise StoreError(f"store {store}: {path} has no {key!r}; restore it or {discard}")
        if not isinstance(manifest[key], types):
            raise StoreError(f"store {store}: {path}: {key!r} has the wrong type; restore it "
                             f"or {discard}")
    names = [c[0] if isinstance(c, list) and c else None for c in manifest["schema"]]
    if names != list(_COLUMN_ORDER):
        raise StoreError(f"store {store}: {path} describes rows with other columns (a store "
                         f"of another sedmag version, or edited); {discard}")
    return manifest


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a finite number")


def _pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _RowProblem(f"the key {key!r} appears twice")
        out[key] = value
    return out


class _RowProblem(Exception):
    """What is wrong with one line (turned into a :class:`StoreError` with its number)."""


def read_journal(path: Path, expected: Mapping[str, Mapping[str, Any]] | None = None, *,
                 repair: bool = True) -> dict[str, dict[str, Any]]:
    """The journal's rows by task id, each checked (see the module notes).

    ``expected`` maps each task id of the study to its :func:`row_identity`; ``None``
    checks the schema only. A torn last line is cut off (left in place with
    ``repair=False``, for a reader while a run appends), after every other line passed.

    Raises
    ------
    StoreError
        Naming ``path``, the line number and the fix.
    """
    if not path.exists():
        return {}
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise StoreError(f"store journal {path}: cannot read it: {exc.strerror}") from None
    end = data.rfind(b"\n") + 1
    lines = data[:end].split(b"\n")[:-1]
    tail = data[end:]
    rows: dict[str, dict[str, Any]] = {}
    first_line: dict[str, int] = {}
    for number, line in enumerate(lines, start=1):
        try:
            row = _parse_row(line)
            task_id = row["task_id"]
            if expected is not None:
                _check_identity(row, expected)
            if task_id in rows and rows[task_id] != row:
                raise _RowProblem(f"mission {task_id} is also on line {first_line[task_id]} "
                                  f"with other values")
        except _RowProblem as exc:
            raise StoreError(f"store journal {path}: line {number}: {exc}; {_FIX}") from None
        first_line.setdefault(task_id, number)
        rows[task_id] = row  # an identical repeat adds nothing
    if tail and not _is_row_start(tail):
        raise StoreError(f"store journal {path}: line {len(lines) + 1} is not a row (and "
                         f"has no newline: not a row cut short by a kill); {_FIX}")
    if tail and repair:  # killed mid-write: drop the partial line
        with open(path, "r+b") as fh:
            fh.truncate(end)
    return rows


def _is_row_start(tail: bytes) -> bool:
    n = min(len(tail), len(_ROW_START))
    return tail[:n] == _ROW_START[:n]


def _parse_row(line: bytes) -> dict[str, Any]:
    if b"\x00" in line:
        raise _RowProblem("NUL bytes (a binary or UTF-16 file, not JSON lines)")
    try:
        text = line.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _RowProblem(f"byte {exc.start + 1} is not UTF-8 text") from None
    try:
        with collection_paused():
            row = json.loads(text, parse_constant=_no_constant, object_pairs_hook=_pairs)
    except _RowProblem:
        raise
    except (ValueError, RecursionError):
        raise _RowProblem("not JSON") from None
    if not isinstance(row, dict):
        kind = _JSON_NAME.get(type(row), type(row).__name__)
        raise _RowProblem(f"a JSON {kind}, not a row object")
    missing = [c for c in _COLUMN_ORDER if c not in row]
    if missing:
        raise _RowProblem(f"no column {missing[0]!r}"
                          + (f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""))
    extra = [c for c in row if c not in _TYPES]
    if extra:
        raise _RowProblem(f"column {extra[0][:40]!r} is not in the row schema")
    for name, kind in _TYPES.items():
        _check_value(name, kind, row[name])
    if row["unlocalized"] > row["sensors"]:
        raise _RowProblem(f"unlocalized={row['unlocalized']} is more than "
                          f"sensors={row['sensors']}")
    return row


def _check_value(name: str, kind: str, value: Any) -> None:
    if value is None:
        if name in REQUIRED_COLUMNS:
            raise _RowProblem(f"{name} is null")
        return
    ok = {"str": isinstance(value, str), "bool": isinstance(value, bool),
          "int": isinstance(value, int) and not isinstance(value, bool),
          "float": isinstance(value, int | float) and not isinstance(value, bool)}[kind]
    if not ok:
        raise _RowProblem(f"{name}={_short(value)} is not {_KIND_NAME[kind]}")
    if kind == "str":
        try:
            value.encode("utf-8")
        except UnicodeEncodeError:
            raise _RowProblem(f"{name} is not valid text (a lone surrogate)") from None
    elif kind == "int":
        if not -_INT64 <= value < _INT64:
            raise _RowProblem(f"{name}={_short(value)} does not fit 64 bits")
        low = 1 if name in ("sensors", "drones") else 0  # every int column is a count
        if value < low:
            raise _RowProblem(f"{name}={value} is out of range (must be >= {low})")
    elif kind == "float":
        if isinstance(value, int) and abs(value) > _EXACT_FLOAT_INT \
                or isinstance(value, float) and not math.isfinite(value):
            raise _RowProblem(f"{name}={_short(value)} is not a finite number")


def _check_identity(row: Mapping[str, Any],
                    expected: Mapping[str, Mapping[str, Any]]) -> None:
    task = expected.get(row["task_id"])
    study = next(iter(expected.values()))["study"] if expected else None
    if task is None:
        raise _RowProblem(f"mission {_short(row['task_id'])} (study {_short(row['study'])}, "
                          f"series {_short(row['series'])}, seed {row['seed']}) is not a "
                          f"mission of study {study!r} (a row of another study or of "
                          f"another definition)")
    for column in IDENTITY_COLUMNS:
        if row[column] != task[column] or type(row[column]) is not type(task[column]):
            raise _RowProblem(f"mission {row['task_id']} has {column}={_short(row[column])}, "
                              f"but it is {task[column]!r} in study {task['study']!r}")


def _short(value: Any) -> str:
    if isinstance(value, int) and abs(value) >= 10 ** 30:  # json reads at most 4300 digits
        return f"<an integer of {len(str(abs(value)))} digits>"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
