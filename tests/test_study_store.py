"""The results store: durable appends, torn lines, changed definitions, the lock, and
the Parquet export that pandas reads with the documented schema."""

import json

import pandas as pd
import pytest

from sedmag.study.store import Store, StoreError, canonical_rows
from sedmag.study.tasks import ROW_SCHEMA

DEFINITION = {"name": "t", "seeds": [0, 1]}


def _row(i, **extra):
    fill = {"str": "x", "int": 1, "float": 0.5, "bool": False}
    row = {name: fill[kind] for name, kind, _ in ROW_SCHEMA}
    row.update(task_id=f"id{i}", task_index=i, study="t", series="A", planner="sedmag",
               seed=i, sensors=40, unlocalized=0, rmse_m=0.25 + i / 7, wall_time_s=1.0 + i,
               planning_time_s=0.5)
    row.update(extra)
    return row


def test_rows_survive_reopening_and_a_torn_last_line_is_dropped(tmp_path):
    with Store.open(tmp_path, DEFINITION) as store:
        store.append(_row(0))
        store.append(_row(1))
    journal = tmp_path / "missions.jsonl"
    with open(journal, "a") as fh:
        fh.write('{"task_id": "id2", "task_ind')  # killed mid-write
    with Store.open(tmp_path, DEFINITION) as store:
        assert sorted(store.rows) == ["id0", "id1"]
        assert store.rows["id1"]["rmse_m"] == 0.25 + 1 / 7  # floats round-trip exactly
        store.append(_row(2))
    lines = journal.read_text().splitlines()
    assert [json.loads(line)["task_id"] for line in lines] == ["id0", "id1", "id2"]


def test_a_row_is_appended_once(tmp_path):
    with Store.open(tmp_path, DEFINITION) as store:
        store.append(_row(0))
        with pytest.raises(StoreError, match="already"):
            store.append(_row(0))


def test_a_corrupt_line_in_the_middle_is_an_error(tmp_path):
    with Store.open(tmp_path, DEFINITION) as store:
        store.append(_row(0))
    journal = tmp_path / "missions.jsonl"
    journal.write_text("garbage\n" + journal.read_text())
    with pytest.raises(StoreError, match="line 1 is not JSON"):
        Store.open(tmp_path, DEFINITION)


def test_a_changed_definition_is_refused_unless_restarting(tmp_path):
    with Store.open(tmp_path, DEFINITION) as store:
        store.append(_row(0))
    changed = {**DEFINITION, "seeds": [0, 1, 2]}
    with pytest.raises(StoreError, match="another definition.*--restart") as info:
        Store.open(tmp_path, changed)
    assert "1 missions" in str(info.value)
    with Store.open(tmp_path, changed, restart=True) as store:
        assert store.rows == {}
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["definition"] == changed
    assert manifest["sessions"][-1]["sedmag_version"]


def test_one_writer_at_a_time(tmp_path):
    with Store.open(tmp_path, DEFINITION):
        with pytest.raises(StoreError, match="in use"):
            Store.open(tmp_path, DEFINITION)
    Store.open(tmp_path, DEFINITION).close()  # released


def test_parquet_export_has_the_documented_schema_in_task_order(tmp_path):
    with Store.open(tmp_path, DEFINITION) as store:
        for i in (2, 0, 1):
            store.append(_row(i))
        path = store.export_parquet()
    df = pd.read_parquet(path)
    assert list(df.columns) == [name for name, _, _ in ROW_SCHEMA]
    assert df["task_index"].tolist() == [0, 1, 2]
    pandas_kinds = {"str": ("object", "string", "str"), "int": ("int64",),
                    "float": ("float64",), "bool": ("bool",)}
    for name, kind, _ in ROW_SCHEMA:
        assert str(df[name].dtype) in pandas_kinds[kind], (name, df[name].dtype)
    import pyarrow.parquet as pq

    arrow = {f.name: str(f.type) for f in pq.read_schema(path)}
    assert arrow["drones"] == "int64" and arrow["rmse_m"] == "double"
    assert pd.read_json(tmp_path / "missions.jsonl", lines=True).shape[0] == 3


def test_canonical_rows_ignore_order_and_wall_time():
    a = [_row(0), _row(1)]
    b = [_row(1, wall_time_s=99.0), _row(0, planning_time_s=7.0)]
    assert canonical_rows(a) == canonical_rows(b)
    assert canonical_rows(a) != canonical_rows([_row(0), _row(1, rmse_m=0.0)])


def test_rows_can_be_read_while_a_run_holds_the_store(tmp_path):
    from sedmag.study.store import read_rows

    with Store.open(tmp_path, DEFINITION) as store:
        store.append(_row(1))
        store.append(_row(0))
        with open(tmp_path / "missions.jsonl", "a") as fh:
            fh.write('{"task_id": "id9"')  # a line being written right now
        assert [r["task_id"] for r in read_rows(tmp_path, DEFINITION)] == ["id0", "id1"]
        with pytest.raises(StoreError, match="another definition"):
            read_rows(tmp_path, {**DEFINITION, "seeds": [5]})
    with pytest.raises(StoreError, match="no readable store"):
        read_rows(tmp_path / "nothing", DEFINITION)
