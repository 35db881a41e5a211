"""Results as data frames (issue 23, item 3): ``MissionResult.to_frame()``,
``sedmag.study.load(DIR)``, ``summarize()`` of ``metrics()`` rows, and a Parquet export
whose nested columns are Arrow structs and lists."""

import math
import sys

import pandas as pd
import pyarrow.parquet as pq
import pytest

from sedmag import Scenario, get_planner, run_mission
from sedmag.core.optional import MissingDependency
from sedmag.study import Study, load, run_study
from sedmag.study.spec import Series
from sedmag.study.store import StoreError
from sedmag.study.sweep import summarize

REGION = ((0.0, 0.0), (40.0, 0.0), (40.0, 40.0), (0.0, 40.0))


@pytest.fixture(scope="module")
def results():
    scenario = Scenario(sensors=20, region=REGION)
    return [run_mission(scenario, get_planner(p), seed=s)
            for s in (0, 1) for p in ("sedmag", "zcurve")]


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    study = Study(name="frames", title="frames", description="", seeds=(0, 1),
                  scenario={"sensors": 20, "region_size": 40.0}, grid={},
                  series=(Series("sedmag", "sedmag"), Series("zcurve", "zcurve")), figures=())
    out = tmp_path_factory.mktemp("frames") / "out"
    summary = run_study(study, out / "store", workers=1, progress=False)
    return out, summary.rows


def test_to_frame_is_one_row_of_flat_columns(results):
    r = results[0]
    df = r.to_frame()
    m = r.metrics()
    assert df.shape[0] == 1
    assert df.loc[0, "rmse_m"] == m["rmse_m"] and df.loc[0, "planner"] == "sedmag"
    assert df.loc[0, "scenario.density_per_m2"] == m["scenario"]["density_per_m2"]
    assert df.loc[0, "per_drone.0.energy_j"] == m["per_drone"][0]["energy_j"]
    assert df.loc[0, "planner_info.order_method"] == m["planner_info"]["order_method"]
    assert not any(isinstance(v, dict) for v in df.iloc[0])
    table = pd.concat([x.to_frame() for x in results], ignore_index=True)
    assert table.shape[0] == 4 and table["seed"].tolist() == [0, 0, 1, 1]


def test_summarize_takes_metrics_rows_frames_and_study_rows_alike(results, store):
    """``summarize`` of missions' metrics() (once a KeyError 'density_per_m2'), of a
    frame, and of the study rows of the same missions give the same numbers."""
    _, rows = store
    from_rows = summarize(rows)
    from_metrics = summarize([r.metrics() for r in results])
    from_frame = summarize(pd.concat([r.to_frame() for r in results], ignore_index=True))
    from_load = summarize(load(store[0]))
    for other in (from_metrics, from_frame, from_load):
        assert len(other) == len(from_rows) == 2
        for a, b in zip(from_rows, other, strict=True):
            for key in ("planner", "sensors", "runs", "density_per_m2", "failure_ratio",
                        "energy_j", "rmse_m", "rmse_m_ci95"):
                assert a[key] == b[key] or (isinstance(a[key], float)
                                            and math.isclose(a[key], b[key])), key


def test_load_gives_the_store_as_a_frame_in_task_order(store):
    out, rows = store
    for path in (out, out / "store"):  # the --out directory or the store itself
        df = load(path)
        assert df.shape[0] == 4
        assert df["task_index"].tolist() == [0, 1, 2, 3]
        assert df["planner"].tolist() == [r["planner"] for r in rows]
        assert df.loc[0, "planner_info"]["order_method"] == "scalable"
        assert df.loc[1, "per_drone"][0]["beacon_points"] == rows[1]["beacon_points"]
        assert df.loc[0, "scenario"] == {"region_size": 40.0, "sensors": 20}


def test_load_of_a_directory_without_a_store_is_one_clear_error(tmp_path):
    with pytest.raises(StoreError, match="no results store in"):
        load(tmp_path)


def test_parquet_keeps_nested_fields_as_arrow_structs_and_lists(store):
    out, rows = store
    path = out / "store" / "missions.parquet"
    schema = pq.read_schema(path)
    kinds = {f.name: f.type for f in schema}
    assert str(kinds["per_drone"]).startswith("list<element: struct<beacon_points: int64")
    assert str(kinds["scenario"]) == "struct<region_size: double, sensors: int64>"
    assert "order_method: string" in str(kinds["planner_info"])
    assert "struct<" in str(kinds["planner_options"])
    df = pd.read_parquet(path)
    assert df.loc[0, "planner_info"]["order_method"] == "scalable"
    assert df.loc[1, "per_drone"][0]["energy_j"] == rows[1]["energy_j"]


def test_conflicting_json_stays_text_in_parquet():
    import pyarrow as pa

    from sedmag.study.arrow import nest_json_columns

    table = pa.table({"planner_info": ['{"a": 1}', '{"a": "x"}'],
                      "scenario": ['{"s": 2}', '{"s": 3}'], "faults": [None, None],
                      "per_drone": ["{}", "{}"]})
    nested = nest_json_columns(table)
    assert nested.schema.field("planner_info").type == pa.string()
    assert str(nested.schema.field("scenario").type) == "struct<s: int64>"
    assert nested.schema.field("faults").type == table.schema.field("faults").type
    assert nested.schema.field("per_drone").type == pa.string()


def test_without_pandas_the_error_names_the_extra(results, store, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(MissingDependency, match=r"pip install 'sedmag\[pandas\]'"):
        results[0].to_frame()
    with pytest.raises(MissingDependency, match=r"sedmag.study.load\(\) needs pandas"):
        load(store[0])
