"""The README's Python examples run as written (SimPy-style: documented examples are
tests)."""

import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_blocks_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README should show the Python API"
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
    assert "'planner': 'sedmag'" in capsys.readouterr().out  # the example prints metrics()


def test_readme_names_the_setup_commands():
    text = README.read_text()
    assert "make run" in text and "make test" in text


def test_real_world_python_example_runs(tmp_path, monkeypatch):
    """docs/real-world.md's Python example writes every file it names."""
    import shutil

    root = README.parent
    (tmp_path / "examples").mkdir()
    shutil.copy(root / "examples" / "field.geojson", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    text = (root / "docs" / "real-world.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, "real-world.md", "exec"), {})
    for name in ("f.waypoints", "f.plan", "f.kml", "e.geojson", "p.geojson", "f.html"):
        assert (tmp_path / name).stat().st_size > 0, name
