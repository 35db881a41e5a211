"""Results as data frames: a store as a ``pandas.DataFrame``, and the nested Parquet
columns.

The store's journal keeps nested values as JSON text (``planner_options``, ``scenario``,
``planner_info``, ``faults``, ``per_drone``: :data:`JSON_COLUMNS`), so that a row is one
line with exact floats. Both views of a store parse them back: :func:`load` into Python
dicts and lists, and the Parquet export (:func:`nest_json_columns`) into Arrow structs
and lists (:mod:`sedmag.study.arrow`), which ``pandas.read_parquet`` and ``pyarrow``
read as typed fields.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from sedmag.core.optional import require
from sedmag.study.arrow import JSON_COLUMNS
from sedmag.study.store import StoreError

__all__ = ["load", "load_rows", "store_dir"]


def store_dir(path: str | Path) -> Path:
    """The store directory of ``path``: the store itself (it holds ``missions.jsonl``)
    or a ``sedmag reproduce --out`` directory (its ``store/``)."""
    p = Path(path)
    for candidate in (p, p / "store"):
        if (candidate / "missions.jsonl").is_file() or (candidate / "manifest.json").is_file():
            return candidate
    raise StoreError(f"no results store in {p} (expected {p}/missions.jsonl or "
                     f"{p}/store/missions.jsonl)")


def _parse(value: Any) -> Any:
    if isinstance(value, str):
        try:
            return json.loads(value)
        except json.JSONDecodeError:
            return value
    return value


def load_rows(path: str | Path) -> list[dict[str, Any]]:
    """The rows of the store at ``path`` (:func:`store_dir`) in task order, with the
    :data:`JSON_COLUMNS` parsed; read without the store's lock (a partial last line of
    a running study is left out).

    Raises
    ------
    StoreError
        If there is no store there, or a journal line is not JSON.
    """
    journal = store_dir(path) / "missions.jsonl"
    data = journal.read_bytes() if journal.exists() else b""
    rows = []
    for number, line in enumerate(data[: data.rfind(b"\n") + 1].splitlines(), start=1):
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            raise StoreError(f"store journal {journal}: line {number} is not JSON") from None
        rows.append({k: _parse(v) if k in JSON_COLUMNS else v for k, v in row.items()})
    return sorted(rows, key=lambda r: r.get("task_index", 0))


def load(path: str | Path) -> Any:
    """The store at ``path`` (a store directory, or a ``sedmag reproduce --out``
    directory) as a ``pandas.DataFrame``: one row per mission in task order, the columns
    of :data:`~sedmag.study.tasks.ROW_SCHEMA`; the nested columns hold dicts and lists
    (``df["planner_info"].str["order_method"]``, ``pandas.json_normalize``).

    Raises
    ------
    MissingDependency
        Without pandas (``pip install 'sedmag[pandas]'``).
    StoreError
        If there is no store at ``path``.
    """
    pd = require("pandas", "pandas", "sedmag.study.load()")
    from sedmag.study.tasks import ROW_SCHEMA

    rows = load_rows(path)
    names = [n for n, _, _ in ROW_SCHEMA]
    extra = [k for r in rows[:1] for k in r if k not in names]
    return pd.DataFrame(rows, columns=[n for n in names if not rows or n in rows[0]] + extra)
