"""The examples run against today's API (one broke unseen when sweep rows changed)."""

from __future__ import annotations

import importlib.util
import pathlib
import sys

from sedmag import Scenario

EXAMPLES = pathlib.Path(__file__).resolve().parent.parent / "examples"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # (dataclasses look their module up)
    spec.loader.exec_module(module)
    return module


def test_the_energy_models_example_measures_both_models_of_a_mission():
    energy = _load("energy_models")
    rows = [energy._mission((Scenario(), "zcurve", 80, seed)) for seed in (0, 1)]
    assert set(energy.METRICS) <= set(rows[0])
    assert rows[0]["energy_rotary_wing_j"] > rows[0]["energy_paper_j"] > 0
    summary = energy.summarize(rows)[("zcurve", 80)]
    assert summary["energy_paper_j"] == rows[0]["energy_paper_j"]  # a fixed route
    assert summary["energy_paper_j_ci95"] == 0.0


def test_my_planner_is_registered_swept_against_sedmag_and_compared(capsys):
    from sedmag.planners import unregister_planner

    example = _load("my_planner")
    try:
        rows = example.main(["--sensors", "30", "--seeds", "2", "--workers", "2"])
    finally:
        unregister_planner("lattice")
    assert [r["planner"] for r in rows] == ["lattice", "sedmag"] * 2
    assert all(r["failure_ratio"] == 0 for r in rows if r["planner"] == "lattice")
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("| sensors | metric | lattice | sedmag |")
    assert len(lines) == 2 + len(example.METRICS)
    assert lines[2].startswith("| 30 | failure_ratio | 0 | 0 | +0 [+0, +0] | 0/2 |")
    assert len(pathlib.Path(example.__file__).read_text().splitlines()) < 80


def test_the_compare_planners_notebook_executes(tmp_path):
    """examples/compare_planners.ipynb runs top to bottom (about 30 s on 2 cores): its
    planner, defined in a cell, passes check_planner, sweeps on 2 workers, and the
    notebook draws its figure."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(EXAMPLES / "compare_planners.ipynb", as_version=4)
    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    assert any("image/png" in o.get("data", {}) for o in outputs)
    table = next(o.text for o in outputs if o.output_type == "stream" and "| sensors" in o.text)
    assert "| 30 | 0.003 | lattice | 3 |" in table and "| 60 | 0.006 | sedmag | 3 |" in table
