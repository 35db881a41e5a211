"""An installed package's planner (issue 23, item 1): a tiny package with a
``sedmag.planners`` entry point, pip-installed into a temporary venv that sees this
sedmag; its planner is listed by ``sedmag planners``, runs in ``sedmag sweep`` on 2
workers and in a study file, and the rows equal an in-process run."""

import json
import subprocess
import sys
import sysconfig
import textwrap

import pytest

PACKAGE = {
    "pyproject.toml": """
        [build-system]
        requires = ["setuptools"]
        build-backend = "setuptools.build_meta"

        [project]
        name = "toyplan"
        version = "0.1"

        [project.entry-points."sedmag.planners"]
        toy = "toyplan.plan:ToyPlanner"
        toy-broken = "toyplan.missing:Nope"
    """,
    "toyplan/__init__.py": "",
    "toyplan/plan.py": """
        from dataclasses import dataclass

        from sedmag.protocol import Beacon, Hello, MoveTo


        @dataclass(frozen=True)
        class ToyPlanner:
            name: str = "toy"
            step_m: float = 15.0

            def plan(self, brief, rng):
                yield Hello()
                (x0, y0), (x1, y1) = brief.sector[0], brief.sector[2]
                y, row = y0 + self.step_m / 2, 0
                while y < y1:
                    xs = (x0 + 1, x1 - 1) if row % 2 == 0 else (x1 - 1, x0 + 1)
                    for x in xs:
                        yield MoveTo(x, y)
                        yield Beacon(brief.sensor_range_m)
                    y, row = y + self.step_m, row + 1
    """,
}

STUDY = """
    [study]
    name = "toy-study"
    seeds = 2
    [scenario]
    sensors = 20
    region_size = 40.0
    [[series]]
    planner = "toy"
    [[series]]
    label = "toy-wide"
    planner = "toy"
    options = { step_m = 20.0 }
"""

IN_PROCESS = """
import json, sys
from sedmag import sweep
from sedmag.study import Study, run_study
from sedmag.study.files import load_study
rows = sweep(["toy", "zcurve"], sensors=[20], seeds=2, scenario={"region_size": 40.0},
             workers=1)
study = run_study(load_study(sys.argv[1]), sys.argv[2], workers=1, progress=False)
print(json.dumps({"sweep": rows, "study": study.rows}))
"""

METRICS = ("planner", "seed", "sensors", "localized_ratio", "rmse_m", "beacon_points",
           "path_length_m", "energy_j", "planner_options")


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    """A venv that sees this interpreter's packages (sedmag among them) and has toyplan
    installed with pip."""
    root = tmp_path_factory.mktemp("ep")
    env_dir = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(env_dir)], check=True)
    python = env_dir / "bin" / "python"
    site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()"
                           "['purelib'])"], capture_output=True, text=True, check=True)
    ours = sysconfig.get_paths()["purelib"]
    with open(f"{site.stdout.strip()}/see_sedmag.pth", "w") as fh:
        fh.write(f"import site; site.addsitedir({ours!r})\n")
    pkg = root / "toyplan"
    for name, text in PACKAGE.items():
        (pkg / name).parent.mkdir(parents=True, exist_ok=True)
        (pkg / name).write_text(textwrap.dedent(text))
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q",
                    "--no-deps", "--no-build-isolation", "--no-index", str(pkg)],
                   check=True, capture_output=True, cwd=root)
    return python, root


def _sedmag(venv, *args, cwd):
    python, _ = venv
    return subprocess.run([str(python), "-m", "sedmag", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=600)


def _rows(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def _metrics(rows):
    return [{k: r[k] for k in METRICS} for r in rows]


def test_the_entry_point_planner_is_listed(venv, tmp_path):
    proc = _sedmag(venv, "planners", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    names = proc.stdout.split()
    assert names[:6] == ["sedmag", "ssedmag", "ssedmag-reduced", "ssedmag-reduced-balanced",
                         "zcurve", "dreams"]
    assert "toy" in names and "toy-broken" in names


def test_a_broken_entry_point_is_one_clear_error(venv, tmp_path):
    proc = _sedmag(venv, "run", "--planner", "toy-broken", "--quiet", cwd=tmp_path)
    assert proc.returncode == 1
    assert proc.stderr.count("\n") == 1
    assert proc.stderr.startswith("sedmag: error: planner 'toy-broken' (entry point "
                                  "toyplan.missing:Nope of package toyplan): cannot import")


@pytest.mark.slow  # about 70 s on the shared 2-core machine
def test_the_entry_point_planner_sweeps_on_2_workers_and_in_a_study_as_in_process(venv,
                                                                                tmp_path):
    common = ["--planner", "toy", "--planner", "zcurve", "--sensors", "20", "--region-size",
              "40", "--seeds", "2", "--quiet"]
    two = _sedmag(venv, "sweep", *common, "--workers", "2", "--rows", "two.jsonl",
                  cwd=tmp_path)
    assert two.returncode == 0, two.stderr
    one = _sedmag(venv, "sweep", *common, "--workers", "1", "--rows", "one.jsonl",
                  cwd=tmp_path)
    assert one.returncode == 0, one.stderr
    from sedmag.study.store import canonical_rows

    rows_two, rows_one = _rows(tmp_path / "two.jsonl"), _rows(tmp_path / "one.jsonl")
    assert canonical_rows(rows_two) == canonical_rows(rows_one)
    assert [r["planner"] for r in rows_two] == ["toy", "zcurve"] * 2
    assert rows_two[0]["beacon_points"] == 6  # 3 rows of 2 beacons at step 15 m in 40 m

    (tmp_path / "toy.toml").write_text(textwrap.dedent(STUDY))
    study = _sedmag(venv, "reproduce", "toy.toml", "--out", "out", "--workers", "2",
                    "--quiet", cwd=tmp_path)
    assert study.returncode == 0, study.stderr
    study_rows = _rows(tmp_path / "out" / "store" / "missions.jsonl")

    python, _ = venv
    (tmp_path / "in_process.py").write_text(IN_PROCESS)
    proc = subprocess.run([str(python), "in_process.py", "toy.toml", "store-in-process"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr
    here = json.loads(proc.stdout)
    assert _metrics(here["sweep"]) == _metrics(rows_two)
    assert canonical_rows(here["study"]) == canonical_rows(study_rows)
    assert {r["series"] for r in study_rows} == {"toy", "toy-wide"}
