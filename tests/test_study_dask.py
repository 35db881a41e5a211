"""Dask: a real ``dask scheduler`` and two ``dask worker`` processes on localhost, started
here on free ports; the study's store must equal the local-process store."""

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from contract import HANG_GUARD_S
from sedmag.study import canonical_rows, load_study, run_study

DASK = Path(sys.executable).with_name("dask")


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def dask_cluster(tmp_path):
    """(address, processes): a scheduler and two single-threaded workers."""
    exe = str(DASK) if DASK.exists() else shutil.which("dask")
    assert exe, "dask[distributed] is a dependency of sedmag; its CLI must be installed"
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = open(tmp_path / "dask.log", "w")  # noqa: SIM115
    procs = [subprocess.Popen([exe, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], stdout=log, stderr=log)]
    for _ in range(2):
        procs.append(subprocess.Popen([exe, "worker", address, "--nworkers", "1",
                                       "--nthreads", "1", "--no-dashboard",
                                       "--host", "127.0.0.1"], stdout=log, stderr=log,
                                      cwd=tmp_path))
    try:
        from distributed import Client

        deadline = time.monotonic() + HANG_GUARD_S
        while True:
            try:
                with Client(address, timeout="5s") as client:
                    client.wait_for_workers(2, timeout=HANG_GUARD_S)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        yield address, procs
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=HANG_GUARD_S)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        log.close()


def test_dask_scheduler_store_equals_local_store(study_file, tmp_path, dask_cluster):
    address, procs = dask_cluster
    study = load_study(str(study_file(seeds=2)))
    local = run_study(study, tmp_path / "local", workers=2, progress=False)
    remote = run_study(study, tmp_path / "dask", scheduler=address, progress=False)
    assert "Dask scheduler" in remote.executor and "2 worker threads" in remote.executor
    assert remote.ran == local.ran == 12
    assert canonical_rows(remote.rows) == canonical_rows(local.rows)
    assert all(p.poll() is None for p in procs)  # the user's cluster is left running
    assert os.listdir(tmp_path / "dask")  # the store is written by this process


def test_local_cluster_store_equals_local_store(study_file, tmp_path):
    study = load_study(str(study_file(seeds=1)))
    local = run_study(study, tmp_path / "local", workers=1, progress=False)
    cluster = run_study(study, tmp_path / "cluster", workers=2, scheduler="local",
                        progress=False)
    assert "LocalCluster" in cluster.executor
    assert canonical_rows(cluster.rows) == canonical_rows(local.rows)


@pytest.mark.slow
def test_unreachable_scheduler_is_one_clear_error(study_file, tmp_path):
    from sedmag.core.errors import SedmagError

    study = load_study(str(study_file(seeds=1)))
    with pytest.raises(SedmagError, match="cannot connect"):
        run_study(study, tmp_path / "s", scheduler=f"tcp://127.0.0.1:{_free_port()}",
                  progress=False)


@pytest.mark.slow
def test_ctrl_c_on_a_local_cluster_stops_and_leaves_no_workers(study_file, tmp_path):
    import signal
    import uuid

    from proc_helpers import journal_ids, start, wait_gone, wait_rows

    marker = uuid.uuid4().hex
    out = tmp_path / "out"
    proc = start([str(study_file(seeds=6)), "--out", str(out), "--scheduler", "local"],
                 marker, start_new_session=True)
    wait_rows(out / "store", 2, seconds=HANG_GUARD_S)
    os.killpg(proc.pid, signal.SIGINT)
    assert proc.wait(timeout=HANG_GUARD_S) == 130
    stderr = proc.stderr.read()
    assert "interrupted" in stderr and "Traceback" not in stderr
    assert wait_gone(marker, HANG_GUARD_S)
    ids = journal_ids(out / "store")
    assert len(ids) == len(set(ids)) >= 2
    assert len(ids) < 3 * 2 * 6  # stopped early: not every mission of the study ran
