"""The Parquet export's nested columns: the JSON text of the journal's nested columns
(:data:`JSON_COLUMNS`) as Arrow structs and lists, so ``pyarrow``, ``pandas`` and other
Arrow readers see typed fields (``planner_info.order_method``, each drone's
``energy_j``). A column whose values do not fit one Arrow type (a key that
is a number in one row and text in another) stays JSON text; an empty object is null
(Parquet has no empty struct).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

__all__ = ["JSON_COLUMNS", "nest_json_columns"]

#: Row columns that hold JSON text in the journal and nested values in the frames.
JSON_COLUMNS = ("planner_options", "scenario", "planner_info", "faults", "per_drone")


def _has_empty_struct(kind: Any) -> bool:
    import pyarrow as pa

    if pa.types.is_struct(kind):
        return kind.num_fields == 0 or any(_has_empty_struct(kind.field(i).type)
                                           for i in range(kind.num_fields))
    if pa.types.is_list(kind) or pa.types.is_large_list(kind):
        return _has_empty_struct(kind.value_type)
    return False


def _nested(values: Sequence[Any]) -> Any:
    """An Arrow array of the parsed JSON ``values``, or None if they do not fit one
    Parquet type (not JSON, conflicting types, all null, an empty struct)."""
    import pyarrow as pa

    parsed: list[Any] = []
    for v in values:
        if v is None:
            parsed.append(None)
            continue
        try:
            parsed.append(json.loads(v))
        except (TypeError, json.JSONDecodeError):
            return None
    if all(v is None for v in parsed):
        return None
    if all(isinstance(v, dict) and not v for v in parsed if v is not None):
        return None  # every object empty: Parquet has no empty struct
    parsed = [None if isinstance(v, dict) and not v else v for v in parsed]
    try:
        array = pa.array(parsed)
    except (pa.ArrowInvalid, pa.ArrowTypeError, TypeError, OverflowError):
        return None
    return None if _has_empty_struct(array.type) else array


def nest_json_columns(table: Any) -> Any:
    """``table`` (a ``pyarrow.Table`` of rows) with each of :data:`JSON_COLUMNS` that
    holds JSON text replaced by its nested Arrow value (struct, list); see the module
    docstring."""
    for name in JSON_COLUMNS:
        if name not in table.column_names:
            continue
        array = _nested(table.column(name).to_pylist())
        if array is not None:
            table = table.set_column(table.column_names.index(name), name, array)
    return table
