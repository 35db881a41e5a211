"""``sedmag warmup``: compile every compiled (numba) kernel once, into numba's cache.

The kernels are declared ``numba.njit(cache=True)``: the first process that calls one
compiles it (about 1.5-2 CPU s a kernel on the project's 2-core machine, 15-20 s for a
first mission) and writes it to numba's cache (``__pycache__`` beside the module, or
``NUMBA_CACHE_DIR``); every later process loads it in milliseconds. ``sedmag warmup``
pays that once, ahead: a tiny mission of every built-in planner, then the sparse
visiting-order solver (used above 2,000 sensors) on a 320-node lattice.

:func:`cold_kernels` is the cheap test behind ``sedmag run``'s note "compiling kernels
once": it reads numba's cache index of each kernel a mission always compiles (a few
small files), and compiles nothing.
"""

from __future__ import annotations

import importlib
import time
from typing import Any

import click

__all__ = ["KERNEL_MODULES", "MISSION_KERNEL_MODULES", "SECONDS_PER_KERNEL", "cold_kernels",
           "compile_note", "compiling_note", "kernels", "warmup"]

#: The modules that hold compiled kernels.
KERNEL_MODULES = (
    "sedmag.field.generators",
    "sedmag.physics.grid",
    "sedmag.physics.localization",
    "sedmag.world.truth",
    "sedmag.world.truth_kernels",
    "sedmag.planning.graph",
    "sedmag.planning.ordering.oracle_kernels",
    "sedmag.planning.ordering.tour_kernels",
)

#: The modules whose kernels every generated-field mission compiles (a 480-sensor sedmag
#: mission compiles exactly these; the graph and sparse-order kernels only some planners
#: and large fields need).
MISSION_KERNEL_MODULES = KERNEL_MODULES[:5]

#: Compile time of one kernel, CPU s: a first 480-sensor sedmag mission compiled its ten
#: kernels in 17.4 CPU s (18.4 s wall) on the 2-core machine, 2026-12-22, under load.
SECONDS_PER_KERNEL = 1.7


def kernels(modules: tuple[str, ...] = KERNEL_MODULES) -> dict[str, Any]:
    """The compiled kernels (numba dispatchers) of ``modules``, by ``module.name``."""
    from numba.core.dispatcher import Dispatcher

    out: dict[str, Any] = {}
    for name in modules:
        module = importlib.import_module(name)
        for attr, obj in sorted(vars(module).items()):
            if isinstance(obj, Dispatcher) and obj.__module__ == name:
                out[f"{name}.{attr}"] = obj
    return out


def _cached(dispatcher: Any) -> bool:
    """Whether numba's cache holds a compiled version of ``dispatcher`` that is valid for
    its source as it is now (its index file exists and matches the source's stamp)."""
    if dispatcher.signatures:  # compiled (or loaded) in this process
        return True
    cache = getattr(dispatcher, "_cache", None)
    try:
        return bool(cache._cache_file._load_index())  # type: ignore[union-attr]
    except Exception:  # noqa: BLE001 - numba internals: an unreadable index is a cold one
        return False


def cold_kernels(modules: tuple[str, ...] = MISSION_KERNEL_MODULES) -> list[str]:
    """The kernels of ``modules`` that a call would compile (not in numba's cache)."""
    return [name for name, d in kernels(modules).items() if not _cached(d)]


def compile_note(modules: tuple[str, ...] = MISSION_KERNEL_MODULES) -> str | None:
    """The note a mission that must compile prints first, or None when the cache is warm."""
    cold = cold_kernels(modules)
    if not cold:
        return None
    seconds = max(5, round(SECONDS_PER_KERNEL * len(cold) / 5) * 5)
    return f"compiling kernels once, about {seconds} s; `sedmag warmup` does it ahead"


def compiling_note() -> None:
    """Say on stderr, before a mission that must compile, that it does (and how long).
    The commands call it when stderr is a terminal (as for the progress bar), so that a
    refused input still ends in one line on a script's stderr."""
    note = compile_note()
    if note is not None:
        click.echo(f"sedmag: note: {note}", err=True)


def _tiny_missions() -> None:
    from sedmag.core.config import Scenario
    from sedmag.planners import get_planner, planner_names
    from sedmag.planners.registry import BUILTIN
    from sedmag.world.mission import run_mission

    for name in planner_names():
        if name in BUILTIN:
            run_mission(Scenario(sensors=60), get_planner(name), seed=0)


def _sparse_order() -> None:
    import numpy as np
    from scipy.sparse import coo_matrix

    from sedmag.planning.ordering.scalable import scalable_order

    rows, cols = 16, 20  # 320 nodes: above the all-pairs limit (300), as large fields are
    rng = np.random.default_rng(0)
    idx = np.arange(rows * cols).reshape(rows, cols)
    a = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    b = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    w = 10.0 + rng.random(a.size)
    n = rows * cols
    g = coo_matrix((np.concatenate([w, w]), (np.concatenate([a, b]), np.concatenate([b, a]))),
                   shape=(n, n)).tocsr()
    scalable_order(g, 0, rng=rng, dense_max_n=0, n_kicks=20)


def warmup() -> tuple[float, float, list[str]]:
    """Compile every kernel (or load it from numba's cache): ``(wall s, CPU s, kernels
    still not compiled)``."""
    wall, cpu = time.perf_counter(), time.process_time()
    _tiny_missions()
    _sparse_order()
    missing = [name for name, d in kernels().items() if not _cached(d)]
    return time.perf_counter() - wall, time.process_time() - cpu, missing


@click.command("warmup")
def warmup_command() -> None:
    """Compile the kernels once (into numba's cache), so that no mission waits for it."""
    cold = cold_kernels(KERNEL_MODULES)
    click.echo(f"sedmag warmup: {len(cold)} of {len(kernels())} kernels to compile ...",
               err=True)
    wall, cpu, missing = warmup()
    click.echo(f"compiled kernels in {wall:.1f} s ({cpu:.1f} CPU s); "
               + (f"not compiled: {', '.join(missing)}" if missing else
                  "every kernel is in numba's cache"))
