"""The results tables of the docs are what their shipped studies' committed rows give
(`sedmag reproduce --docs`, docs/studies.md): a hand edit or a stale table fails here, and
(slow) a seeded sample of the missions re-run gives the committed rows."""

import math
import pathlib
import random
import shutil

import pytest
from click.testing import CliRunner

from sedmag.cli.reproduce import reproduce
from sedmag.study.docs_results import (
    DATA_COLUMNS,
    DATA_DIR,
    DOCS_PAGES,
    DOCS_STUDIES,
    MARKER,
    DocsError,
    data_row,
    read_data,
    render_page,
    rendered_pages,
    stale_tables,
)
from sedmag.study.docs_tables import docs_tables
from sedmag.study.files import load_study

DOCS = pathlib.Path(__file__).resolve().parents[1] / "docs"


@pytest.fixture(scope="module")
def data():
    return read_data(DOCS / DATA_DIR)


def test_every_docs_table_is_what_its_rows_give(data):
    pages = rendered_pages(DOCS, data)
    stale = {str(p): stale_tables(old, new) for p, (old, new) in pages.items() if old != new}
    assert not stale, f"run `sedmag reproduce --docs --report-only`: {stale}"


def test_every_table_is_in_the_docs_and_every_marker_has_a_table(data):
    names = {m.group("name") for page in DOCS_PAGES
             for m in MARKER.finditer((DOCS / page).read_text())}
    assert names == set(docs_tables(data))


def test_the_committed_rows_are_the_studies_missions_with_30_fields_per_point(data):
    for name in DOCS_STUDIES:
        study = load_study(name)
        tasks = study.tasks()
        assert [r["task_id"] for r in data[name]] == [t.task_id for t in tasks]
        assert len(study.seeds) >= 30
        points = {}
        for r in data[name]:
            key = (r["series"], r["density_per_m2"], r["layout"], r["drones"])
            points.setdefault(key, set()).add(r["seed"])
        assert min(len(s) for s in points.values()) >= 30


def _copy_docs(tmp_path):
    docs = tmp_path / "docs"
    docs.mkdir()
    for page in DOCS_PAGES:
        shutil.copy(DOCS / page, docs / page)
    shutil.copytree(DOCS / DATA_DIR, docs / DATA_DIR)
    return docs


def test_a_table_edited_by_hand_fails_the_check_and_rendering_restores_it(tmp_path):
    docs = _copy_docs(tmp_path)
    page = docs / "results.md"
    text = page.read_text()
    block = next(m for m in MARKER.finditer(text) if m.group("name") == "six-drones")
    body = block.group("body")
    row = next(line for line in body.splitlines() if line.startswith("| 80 | SSEDMAG |"))
    cells = row.split(" | ")
    cells[3] = "0.949 [0.728, 1.170]"  # an RMSE typed in by hand
    edited = text.replace(row, " | ".join(cells))
    assert edited != text
    page.write_text(edited)
    runner = CliRunner()
    res = runner.invoke(reproduce, ["--docs", "--check", "--docs-dir", str(docs)])
    assert res.exit_code == 1
    assert "table 'six-drones' differs" in res.output
    assert page.read_text() == edited  # --check writes nothing
    res = runner.invoke(reproduce, ["--docs", "--report-only", "--docs-dir", str(docs)])
    assert res.exit_code == 0, res.output
    assert "rewrote" in res.output and "six-drones" in res.output
    assert page.read_text() == text
    res = runner.invoke(reproduce, ["--docs", "--check", "--docs-dir", str(docs)])
    assert res.exit_code == 0, res.output


def test_an_edited_row_changes_the_rendered_table(tmp_path):
    docs = _copy_docs(tmp_path)
    csv = docs / DATA_DIR / "docs-six.csv"
    lines = csv.read_text().splitlines()
    cols = lines[0].split(",")
    i = cols.index("rmse_m")
    first = lines[1].split(",")
    first[i] = repr(float(first[i]) + 5.0)
    csv.write_text("\n".join([lines[0], ",".join(first), *lines[2:]]) + "\n")
    res = CliRunner().invoke(reproduce, ["--docs", "--check", "--docs-dir", str(docs)])
    assert res.exit_code == 1 and "six-drones" in res.output


def test_text_outside_the_markers_is_kept_and_bad_markers_are_refused():
    tables = {"t": lambda: "| a |\n|---|\n| 1 |\n"}
    text = "before\n<!-- results:t -->\nold\n<!-- /results:t -->\nafter\n"
    assert render_page(text, tables, "x.md") == \
        "before\n<!-- results:t -->\n| a |\n|---|\n| 1 |\n<!-- /results:t -->\nafter\n"
    with pytest.raises(DocsError, match="no table named 'u'"):
        render_page("<!-- results:u -->\n<!-- /results:u -->\n", tables, "x.md")
    with pytest.raises(DocsError, match="no partner"):
        render_page("<!-- results:t -->\nold\n", tables, "x.md")
    with pytest.raises(DocsError, match="no partner"):
        render_page("<!-- results:t -->\n<!-- /results:u -->\n", tables, "x.md")


def test_missing_rows_are_one_clear_error(tmp_path):
    docs = _copy_docs(tmp_path)
    (docs / DATA_DIR / "docs-one.csv").unlink()
    res = CliRunner().invoke(reproduce, ["--docs", "--report-only", "--docs-dir", str(docs)])
    assert res.exit_code != 0
    assert "docs-one.csv: missing" in str(res.exception) + res.output


@pytest.mark.slow
def test_a_seeded_sample_of_the_docs_missions_reproduces_the_committed_rows(data):
    from sedmag.study.tasks import run_task

    pick = random.Random(25)
    for name in DOCS_STUDIES:
        rows = {r["task_id"]: r for r in data[name]}
        for task in pick.sample(load_study(name).tasks(), 3):
            got, want = data_row(run_task(task)), rows[task.task_id]
            for col, _ in DATA_COLUMNS:
                a, b = got[col], want[col]
                if isinstance(b, float):
                    assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12), (name, col)
                else:
                    assert a == b, (name, task.series, task.seed, col)


def test_docs_takes_no_study_and_check_needs_docs(tmp_path):
    runner = CliRunner()
    res = runner.invoke(reproduce, ["quick", "--docs"])
    assert res.exit_code == 2 and "give no STUDY" in res.output
    res = runner.invoke(reproduce, ["--check"])
    assert res.exit_code == 2 and "--check needs --docs" in res.output
    res = runner.invoke(reproduce, ["--docs", "--check", "--docs-dir", str(tmp_path / "no")])
    assert res.exit_code == 2 and "not a directory" in res.output
