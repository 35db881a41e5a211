"""Start-up (issue 22 item 1): what ``import sedmag.cli`` loads, the note of a first
mission that must compile, and ``sedmag warmup`` (numba's cache filled once, ahead).

Each check runs in a fresh interpreter; the cache checks point ``NUMBA_CACHE_DIR`` at an
empty directory, so they do not depend on (nor touch) the package's own cache.
"""

from __future__ import annotations

import os
import pty
import subprocess
import sys
from pathlib import Path

import pytest

#: Modules ``import sedmag.cli`` must not load: they are loaded by the commands that
#: need them (scipy.stats 0.5-1 CPU s, numba 0.5 s, the planners, the study layer).
HEAVY = ("scipy.stats", "matplotlib", "numba", "pandas", "pyarrow", "dask", "plotly",
         "sedmag.study", "sedmag.io.plots", "sedmag.world.mission", "sedmag.planners.sedmag",
         "sedmag.planners.ssedmag", "sedmag.planning.analysis")


def _python(code: str, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, **env}, check=True, timeout=600)


def _sedmag(*args: str, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "sedmag", *args], capture_output=True,
                          text=True, env={**os.environ, **env}, timeout=600)


def _sedmag_on_a_terminal(*args: str, **env: str) -> tuple[int, str]:
    """``sedmag ARGS`` with stderr on a pseudo-terminal (as a user at a terminal sees it):
    its exit status and what it wrote there."""
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "sedmag", *args], stdout=subprocess.DEVNULL,
                            stderr=slave, env={**os.environ, **env})
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # EIO: the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    return proc.wait(timeout=600), b"".join(chunks).decode(errors="replace")


def _cache_files(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file())


def test_importing_the_cli_loads_no_heavy_module():
    out = _python("import sys, sedmag.cli; "
                  f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))")
    assert out.stdout.split() == []


def test_a_planner_loads_its_own_modules_only():
    out = _python("import sys; from sedmag.planners import get_planner; get_planner('zcurve'); "
                  f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))")
    assert "scipy.stats" not in out.stdout.split()
    assert "sedmag.planners.sedmag" not in out.stdout.split()


def test_a_cold_cache_is_seen_without_compiling(tmp_path):
    code = ("from sedmag.cli.warmup import compile_note, kernels; "
            "print(compile_note()); print(sum(bool(d.signatures) for d in kernels().values()))")
    out = _python(code, NUMBA_CACHE_DIR=str(tmp_path))
    note, compiled = out.stdout.splitlines()
    assert note.startswith("compiling kernels once, about ")
    assert "`sedmag warmup` does it ahead" in note
    assert compiled == "0"  # the check itself compiled nothing
    assert _cache_files(tmp_path) == []


@pytest.mark.slow
def test_warmup_fills_the_cache_and_a_first_mission_then_compiles_nothing(tmp_path):
    cache = tmp_path / "numba"
    cache.mkdir()
    code, stderr = _sedmag_on_a_terminal("run", "--planner", "zcurve", "--sensors", "40",
                                         "--seed", "1", NUMBA_CACHE_DIR=str(cache))
    assert code == 0, stderr
    assert "sedmag: note: compiling kernels once, about " in stderr
    warm = _sedmag("warmup", NUMBA_CACHE_DIR=str(cache))
    assert warm.returncode == 0, warm.stderr
    assert "every kernel is in numba's cache" in warm.stdout
    before = _cache_files(cache)
    stamps = [p.stat().st_mtime_ns for p in sorted(cache.rglob("*"))]
    assert sum(f.endswith(".nbi") for f in before) >= 30  # every kernel's index
    again = _sedmag("run", "--planner", "sedmag", "--sensors", "480", "--seed", "5000",
                    NUMBA_CACHE_DIR=str(cache))
    assert again.returncode == 0, again.stderr
    assert "compiling" not in again.stderr
    assert _cache_files(cache) == before  # nothing new compiled, nothing rewritten
    assert [p.stat().st_mtime_ns for p in sorted(cache.rglob("*"))] == stamps
