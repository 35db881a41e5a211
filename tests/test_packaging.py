"""The package as published: one version, shipped data by name, and (slow) a wheel that
builds, passes twine's checks and runs from a fresh virtual environment."""

import json
import os
import subprocess
import sys
import tomllib
import venv
from importlib.metadata import metadata, version
from pathlib import Path

import pytest

import sedmag
from sedmag import Scenario, get_planner, run_mission
from sedmag.cli import main
from sedmag.field.shipped import SHIPPED_DEPLOYMENTS, resolve_deployment, shipped_path

ROOT = Path(__file__).resolve().parents[1]


def test_version_has_one_source():
    assert version("sedmag") == sedmag.__version__
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert "version" not in project and "version" in project["dynamic"]
    cff = (ROOT / "CITATION.cff").read_text()
    assert f"\nversion: {sedmag.__version__}\n" in cff
    assert f"## {sedmag.__version__}" in (ROOT / "CHANGELOG.md").read_text()


def test_metadata_is_ready_to_publish():
    meta = metadata("sedmag")
    assert meta["License-Expression"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    assert any(c.startswith("Programming Language :: Python :: 3.11")
               for c in meta.get_all("Classifier"))
    assert meta["Author"] or meta["Author-email"]
    assert any("doi.org/10.1109/JIOT.2020.3032347" in u for u in meta.get_all("Project-URL"))


def test_metrics_record_the_version(small_scenario):
    result = run_mission(small_scenario, get_planner("zcurve"), seed=0)
    assert result.metrics()["sedmag_version"] == sedmag.__version__


def test_shipped_deployment_by_name(tmp_path):
    assert shipped_path("intel-lab").is_file()
    assert set(SHIPPED_DEPLOYMENTS) == {"intel-lab"}
    out = tmp_path / "m.json"
    main(["run", "--deployment", "intel-lab", "--planner", "zcurve", "--quiet", "--json",
          str(out)])
    m = json.loads(out.read_text())
    assert m["sensors"] == 54 and m["scenario"]["deployment"] == "intel-lab"
    # the same through the API
    r = run_mission(Scenario(deployment_file="intel-lab"), get_planner("zcurve"), seed=0)
    assert r.sensors == 54


def test_a_local_file_wins_over_a_shipped_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "intel-lab").write_text("1 0 0\n2 5 0\n3 0 5\n")
    assert resolve_deployment("intel-lab") == "intel-lab"
    assert resolve_deployment("no-such-name") == "no-such-name"


@pytest.mark.slow
def test_build_twine_and_fresh_venv_install(tmp_path):
    """``python -m build``, ``twine check``, then the wheel in a new venv runs a mission on
    its shipped data from a directory outside the source tree."""
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "build", "--outdir", str(dist), str(ROOT)],
                   check=True, capture_output=True, timeout=900)
    wheels = sorted(dist.glob("*.whl"))
    sdists = sorted(dist.glob("*.tar.gz"))
    assert len(wheels) == 1 and len(sdists) == 1
    assert wheels[0].name.startswith(f"sedmag-{sedmag.__version__}-")
    check = subprocess.run([sys.executable, "-m", "twine", "check", "--strict",
                            *map(str, wheels + sdists)], capture_output=True, text=True,
                           timeout=300)
    assert check.returncode == 0, check.stdout + check.stderr
    assert check.stdout.count("PASSED") == 2
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "--quiet", str(wheels[0])], check=True,
                   capture_output=True, timeout=900)
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    run = subprocess.run([str(env_dir / "bin" / "sedmag"), "run", "--deployment", "intel-lab",
                          "--quiet", "--json", "m.json"], cwd=work, capture_output=True,
                         text=True, timeout=600, env=env)
    assert run.returncode == 0, run.stderr
    m = json.loads((work / "m.json").read_text())
    assert m["sensors"] == 54 and m["localized_ratio"] == 1.0
    assert m["sedmag_version"] == sedmag.__version__
    where = subprocess.run([str(py), "-c", "import sedmag; print(sedmag.__file__)"],
                           cwd=work, capture_output=True, text=True, env=env, check=True)
    assert str(env_dir) in where.stdout  # the installed copy ran, not the source tree
