"""The results store: durable appends, torn lines, changed definitions, the lock, and
the Parquet export that pandas reads with the documented schema."""

import json

import pandas as pd
import pytest

from sedmag.study.store import Store, StoreError, canonical_rows, read_rows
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
    with pytest.raises(StoreError, match="line 1: not JSON.*--restart"):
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


# --- a store edited by hand (issue 20): every row is checked, the error names the file,
# the line and the fix, and nothing is deleted ---------------------------------------

EXPECTED = {f"id{i}": {"task_index": i, "study": "t", "series": "A", "planner": "sedmag",
                       "seed": i, "deployment_sha256": "x"} for i in range(3)}


def _store_with_rows(path, count=2):
    with Store.open(path, DEFINITION) as store:
        for i in range(count):
            store.append(_row(i))
    return path / "missions.jsonl"


def _bad_row(**change):
    row = _row(1)
    for k, v in change.items():
        if v is _DROP:
            del row[k]
        else:
            row[k] = v
    return (json.dumps(row) + "\n").encode()


_DROP = object()


@pytest.mark.parametrize(("line", "problem"), [
    (b"123\n", "a JSON number, not a row object"),
    (b"[1,2]\n", "a JSON array, not a row object"),
    (b'{"a":1}\n', "no column 'task_id'"),
    (b"\n", "not JSON"),
    (b'{"task_id": "id1", "task_id": "id1"}\n', "'task_id' appears twice"),
    (b"NaN\n", "not JSON"),
    (b"[" * 100_000 + b"\n", "not JSON"),
    (b"1" * 5000 + b"\n", "not JSON"),
    (b"\xff\xfe{\x00\n", "NUL bytes"),
    (b"\x80abc\n", "byte 1 is not UTF-8"),
    (_bad_row(rmse_m=_DROP), "no column 'rmse_m'"),
    (_bad_row(rmse_m="abc"), "rmse_m='abc' is not a number"),
    (_bad_row(extra=1), "column 'extra' is not in the row schema"),
    (_bad_row(sensors=None), "sensors is null"),
    (_bad_row(sensors=0), "sensors=0 is out of range"),
    (_bad_row(seed=2 ** 64), "seed=18446744073709551616 does not fit 64 bits"),
    (_bad_row(drones=True), "drones=True is not an integer"),
    (_bad_row(sensors=2.0), "sensors=2.0 is not an integer"),
    (_bad_row(unlocalized=41), "unlocalized=41 is more than sensors=40"),
    (_bad_row(study="\ud800"), "study is not valid text"),
    (_bad_row(rmse_m=10 ** 20), "is not a finite number"),
    (b'{"rmse_m": Infinity}\n', "not JSON"),
])
def test_a_damaged_journal_line_is_one_error_naming_the_line(tmp_path, line, problem):
    journal = _store_with_rows(tmp_path, 1)
    journal.write_bytes(journal.read_bytes() + line + (json.dumps(_row(2)) + "\n").encode())
    before = journal.read_bytes()
    with pytest.raises(StoreError) as info:
        Store.open(tmp_path, DEFINITION)
    message = str(info.value)
    assert f"store journal {journal}: line 2: " in message, message
    assert problem in message, message
    assert "--restart" in message and "\n" not in message and len(message) < 400
    assert journal.read_bytes() == before  # nothing cut off or deleted
    with Store.open(tmp_path, DEFINITION, restart=True) as store:  # the fix it names
        assert store.rows == {}


def test_a_binary_or_utf16_journal_is_refused_not_rerun(tmp_path):
    journal = _store_with_rows(tmp_path)
    text = journal.read_text()
    for data, problem in ((text.encode("utf-16"), "NUL bytes"),
                          (bytes(range(256)) * 4, "line 1: ")):
        journal.write_bytes(data)
        with pytest.raises(StoreError, match=problem):
            Store.open(tmp_path, DEFINITION)
        assert journal.read_bytes() == data
    journal.write_bytes(b"\x00\x01\x02 no newline at all")  # not a torn row: refused
    with pytest.raises(StoreError, match="line 1 is not a row .*no newline"):
        Store.open(tmp_path, DEFINITION)


def test_a_torn_last_line_is_any_prefix_of_a_row(tmp_path):
    journal = _store_with_rows(tmp_path)
    whole = journal.read_bytes()
    row = (json.dumps(_row(2), separators=(",", ":"))).encode()
    for cut in (1, 5, 11, 12, len(row) // 2, len(row)):
        journal.write_bytes(whole + row[:cut])
        with Store.open(tmp_path, DEFINITION) as store:
            assert sorted(store.rows) == ["id0", "id1"]
        assert journal.read_bytes() == whole


def test_a_row_of_another_study_is_refused(tmp_path):
    journal = _store_with_rows(tmp_path)
    with Store.open(tmp_path, DEFINITION, expected=EXPECTED) as store:
        assert len(store.rows) == 2
    good = journal.read_bytes()
    foreign = {"task_id": "ffff", "study": "other", "series": "B"}
    for change, problem in ((foreign, "mission 'ffff' (study 'other', series 'B', seed 1) "
                                      "is not a mission of study 't'"),
                            ({"study": "other"}, "has study='other', but it is 't'"),
                            ({"task_index": 7}, "has task_index=7"),
                            ({"seed": 9}, "has seed=9"),
                            ({"deployment_sha256": None}, "has deployment_sha256=None")):
        journal.write_bytes(good + (json.dumps(_row(1, **change)) + "\n").encode())
        with pytest.raises(StoreError, match="line 3: ") as info:
            Store.open(tmp_path, DEFINITION, expected=EXPECTED)
        assert problem in str(info.value)
        with pytest.raises(StoreError, match="line 3: "):
            read_rows(tmp_path, DEFINITION, EXPECTED)


def test_a_repeated_row_must_repeat_it_exactly(tmp_path):
    journal = _store_with_rows(tmp_path)
    lines = journal.read_bytes().splitlines(keepends=True)
    journal.write_bytes(b"".join(lines + lines[:1]))  # e.g. cat journal >> journal
    with Store.open(tmp_path, DEFINITION) as store:
        assert len(store.rows) == 2
    journal.write_bytes(b"".join(lines) + (json.dumps(_row(0, rmse_m=3.0)) + "\n").encode())
    with pytest.raises(StoreError, match="line 3: mission id0 is also on line 1 with other"):
        Store.open(tmp_path, DEFINITION)


@pytest.mark.parametrize(("text", "problem"), [
    ("[]", "holds list JSON, not the store's manifest object"),
    ("{", "is not valid UTF-8 JSON"),
    ("\ufeff{}".encode("utf-16").decode("latin-1"), "is not valid UTF-8 JSON"),
    (None, "has no 'sessions'"),
    ({"sessions": {}}, "'sessions' has the wrong type"),
    ({"schema": [["task_id", "str", ""]]}, "describes rows with other columns"),
])
def test_a_damaged_manifest_is_one_error_and_keeps_the_journal(tmp_path, text, problem):
    journal = _store_with_rows(tmp_path)
    mpath = tmp_path / "manifest.json"
    manifest = json.loads(mpath.read_text())
    if text is None:
        del manifest["sessions"]
        text = json.dumps(manifest)
    elif isinstance(text, dict):
        text = json.dumps({**manifest, **text})
    mpath.write_text(text, encoding="latin-1")
    before = journal.read_bytes()
    for call in (lambda: Store.open(tmp_path, DEFINITION),
                 lambda: read_rows(tmp_path, DEFINITION)):
        with pytest.raises(StoreError) as info:
            call()
        message = str(info.value)
        assert str(mpath) in message and problem in message, message
        assert "--restart" in message and "discarding its 2 missions" in message
        assert journal.read_bytes() == before and mpath.read_text("latin-1") == text


def test_a_deleted_manifest_does_not_delete_the_journal(tmp_path):
    journal = _store_with_rows(tmp_path)
    (tmp_path / "manifest.json").unlink()
    before = journal.read_bytes()
    with pytest.raises(StoreError, match=r"manifest.json is missing but missions.jsonl holds "
                                         r"2 missions; restore .* or rerun with --restart"):
        Store.open(tmp_path, DEFINITION)
    with pytest.raises(StoreError, match="manifest.json is missing but"):
        read_rows(tmp_path, DEFINITION)
    assert journal.read_bytes() == before
    with Store.open(tmp_path, DEFINITION, restart=True) as store:
        assert store.rows == {} and not journal.read_bytes()
    journal.write_bytes(b"")  # an empty journal without a manifest holds nothing: reused
    (tmp_path / "manifest.json").unlink()
    (tmp_path / "missions.parquet").unlink(missing_ok=True)
    Store.open(tmp_path, DEFINITION).close()
