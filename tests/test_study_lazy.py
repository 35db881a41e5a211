"""A sweep's worker loads what a mission needs, not the study layer (issue 22 item 4).

A local worker (a fresh ``spawn`` interpreter) unpickles
:func:`sedmag.study.tasks.run_task_safe`, which imports the :mod:`sedmag.study` package
first: its names now load on first use, so the worker no longer imports scipy.stats
(through the study files and their claims), about 1 CPU s a worker.
"""

from __future__ import annotations

import importlib
import subprocess
import sys

import sedmag.study


def _fresh(code: str) -> str:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, timeout=300).stdout


def test_what_a_worker_unpickles_loads_no_study_layer():
    out = _fresh("import pickle, sys; from sedmag.study.tasks import run_task_safe; "
                 "pickle.loads(pickle.dumps(run_task_safe)); "
                 "print(' '.join(m for m in ('scipy.stats', 'sedmag.study.files', "
                 "'sedmag.study.runner', 'sedmag.study.store', 'pandas', 'pyarrow') "
                 "if m in sys.modules))")
    assert out.split() == []


def test_every_name_of_the_package_still_loads():
    for name in sedmag.study.__all__:
        home = importlib.import_module(f"sedmag.study.{sedmag.study._HOME[name]}")
        assert getattr(sedmag.study, name) is getattr(home, name)
    assert set(sedmag.study.__all__) <= set(dir(sedmag.study))
    try:
        sedmag.study.no_such_name  # noqa: B018
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:
        raise AssertionError("an unknown name must raise AttributeError")


def test_the_forkserver_preload_loads_the_mission_stack_and_its_kernels():
    """What a forkserver imports once for every worker it forks (Linux, macOS)."""
    out = _fresh("import logging, sys; logging.basicConfig(); import sedmag.study.preload; "
                 "from sedmag.world.truth_kernels import beacon_kernel; "
                 "print('sedmag.world.mission' in sys.modules, "
                 "'sedmag.planners.sedmag' in sys.modules, bool(beacon_kernel.signatures))")
    assert out.split() == ["True", "True", "True"]


def test_local_workers_are_forked_from_a_preloading_server_where_there_is_one():
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor

    from sedmag.study import executors

    ctx = executors._context()
    if "forkserver" not in multiprocessing.get_all_start_methods():
        assert ctx.get_start_method() == "spawn"
        return
    assert ctx.get_start_method() == "forkserver"
    with ProcessPoolExecutor(1, mp_context=ctx) as pool:
        assert pool.submit(os.getppid).result(timeout=120) != os.getpid()  # the server's
