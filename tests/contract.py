"""The CLI's error contract, as one helper the bad-input tests share.

A refused input: non-zero exit, exactly one line on stderr that starts with
``sedmag: error:`` and is not an internal error, no traceback, no file created.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from pathlib import Path

from sedmag.cli import main

#: The timeout of every test's wait that only guards against a hang (a child process, a
#: signal's effect, a worker starting): generous enough never to fire on a slow, loaded
#: machine (a cold kernel cache under a parallel test run made a 60 s guard fire on a
#: sweep of one 15-sensor mission), small enough that a real hang still ends the run. No
#: test asserts on elapsed time: a guard that fires is a hang, never a verdict on speed.
HANG_GUARD_S = 900.0


def run_in_process(args: list[str], cwd: Path) -> tuple[int, str, str]:
    """``sedmag ARGS`` in this process, in ``cwd``; (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    os.chdir(cwd)
    code = 0
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main(args)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 1
    finally:
        os.chdir(old)
    return code, out.getvalue(), err.getvalue()


def run_subprocess(args: list[str], cwd: Path,
                   timeout: float = HANG_GUARD_S) -> tuple[int, str, str]:
    """``python -m sedmag ARGS`` as a child with a timeout (catches hangs)."""
    proc = subprocess.run([sys.executable, "-m", "sedmag", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout)
    return proc.returncode, proc.stdout, proc.stderr


def assert_refused(code: int, stderr: str, files_before: set[str], cwd: Path,
                   message: str | None = None) -> None:
    """The contract for a refused input (see the module docstring)."""
    lines = stderr.splitlines()
    assert code != 0, stderr
    assert len(lines) == 1, stderr
    assert lines[0].startswith("sedmag: error: "), stderr
    assert "internal error" not in lines[0], stderr
    assert "Traceback" not in stderr
    if message is not None:
        assert message in lines[0], stderr
    assert set(os.listdir(cwd)) == files_before, "a refused input left a file behind"
