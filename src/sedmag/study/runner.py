"""Run a study into its store: only the missing missions, with a progress bar, stopping
cleanly on Ctrl-C (a second Ctrl-C quits at once).

This is the one code path of ``sedmag reproduce`` and ``sedmag sweep``.
"""

from __future__ import annotations

import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sedmag.core.errors import SedmagError
from sedmag.study.executors import Executor, Interrupted, make_executor
from sedmag.study.journal import row_identity
from sedmag.study.spec import Study
from sedmag.study.store import Store, provenance
from sedmag.study.tasks import MissionTask

__all__ = ["MissionCrash", "RunSummary", "run_study"]

log = logging.getLogger(__name__)


class MissionCrash(RuntimeError):
    """A mission raised something that is not a user error: a bug. The message names the
    mission and the exception; the worker's traceback is :attr:`worker_traceback` (and a
    note of the exception, printed with ``SEDMAG_TRACEBACK=1``)."""

    def __init__(self, mission: str, worker_traceback: str) -> None:
        lines = [line for line in worker_traceback.strip().splitlines() if line.strip()]
        last = lines[-1].strip() if lines else "unknown error"
        super().__init__(f"mission {mission} crashed: {last}")
        self.worker_traceback = worker_traceback
        self.add_note(f"the worker's traceback:\n{worker_traceback}")


@dataclass(frozen=True)
class RunSummary:
    """What one run did.

    Attributes
    ----------
    total : missions of the study.
    previously_done : missions already in the store when the run started.
    ran : missions this run added.
    seconds : wall time of this run's missions, s.
    executor : where they ran.
    store : the store directory.
    rows : every row of the store, in task order.
    """

    total: int
    previously_done: int
    ran: int
    seconds: float
    executor: str
    store: Path
    rows: list[dict[str, Any]]

    @property
    def missions_per_second(self) -> float:
        return self.ran / self.seconds if self.seconds > 0 else float("nan")


@contextmanager
def _sigint(executor: Executor) -> Iterator[threading.Event]:
    """First SIGINT sets the returned event; a second kills the workers and exits."""
    stop = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handler(signum: int, frame: object) -> None:
        if stop.is_set():
            executor.abandon()
            os.write(2, b"\nsedmag: aborted\n")
            os._exit(130)
        stop.set()
        if sys.stderr.isatty():  # a person is watching: say it is stopping (scripts get
            # the one closing line, the CLI's error contract)
            os.write(2, b"\nsedmag: stopping; finished missions are kept (Ctrl-C again to "
                        b"quit at once)\n")
        if getattr(executor, "in_mission", False):
            raise KeyboardInterrupt  # out of this process's own mission, not the store

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield stop
    finally:
        signal.signal(signal.SIGINT, signal.SIG_DFL if previous is None else previous)


def _describe(task: MissionTask) -> str:
    point = ", ".join(f"{k}={v}" for k, v in task.scenario.items()
                      if k in ("sensors", "density", "drones", "sigma", "min_beacons"))
    return f"series {task.series!r} (planner {task.planner!r}), seed {task.seed}, {point}"


def run_study(study: Study, store_dir: str | Path, *, workers: int = 2,
              scheduler: str | None = None, restart: bool = False,
              progress: bool = True) -> RunSummary:
    """Run the missions of ``study`` that ``store_dir`` does not hold yet.

    Parameters
    ----------
    study : the study.
    store_dir : the store directory (created if missing).
    workers : local worker processes (capped at the machine's cores), or the size of a
        ``LocalCluster``.
    scheduler : ``None`` (local processes), ``"local"`` (a Dask LocalCluster) or a Dask
        scheduler address (``tcp://host:8786``).
    restart : discard a store made from another definition of the study.
    progress : show a progress bar on stderr.

    Raises
    ------
    Interrupted
        After Ctrl-C; every finished mission is in the store.
    SedmagError
        For a bad study, a store of another definition, or a mission's user error (with
        the mission named).
    MissionCrash
        If a mission hit a bug.
    """
    tasks = study.tasks(provenance())
    by_id = {t.task_id: t for t in tasks}
    expected = {t.task_id: row_identity(t) for t in tasks}
    definition = study.definition()
    executor = make_executor(workers, scheduler)
    executor.prepare()  # a wrong --scheduler fails before the store is made
    try:
        return _run(study, tasks, by_id, store_dir, definition, expected, executor, restart,
                    progress)
    finally:
        executor.kill()


def _run(study: Study, tasks: list[MissionTask], by_id: dict[str, MissionTask],
         store_dir: str | Path, definition: dict[str, Any],
         expected: dict[str, dict[str, Any]], executor: Executor, restart: bool,
         progress: bool) -> RunSummary:
    from tqdm import tqdm

    with Store.open(store_dir, definition, restart=restart, expected=expected) as store:
        missing = [t for t in tasks if t.task_id not in store.rows]
        before = len(tasks) - len(missing)
        if before:
            log.info("study %s: %d of %d missions are already in %s; running the other %d",
                     study.name, before, len(tasks), store.path, len(missing))
        log.info("study %s: %d missions on %s", study.name, len(missing),
                 executor.description)
        start = time.perf_counter()
        ran = 0
        bar = tqdm(total=len(tasks), initial=before, unit="mission", leave=True,
                   disable=not progress, file=sys.stderr, dynamic_ncols=True,
                   desc=study.name, smoothing=0.05)
        try:
            with _sigint(executor) as stop:
                try:
                    outcomes = executor.outcomes(missing, stop.is_set) if missing else ()
                    for status, tid, payload in outcomes:
                        if status == "ok":
                            log.debug("mission %s done", _describe(by_id[tid]))
                            store.append(payload)
                            ran += 1
                            bar.update()
                        elif status == "error":
                            raise SedmagError(f"study {study.name}: "
                                              f"{_describe(by_id[tid])}: {payload}")
                        else:
                            raise MissionCrash(_describe(by_id[tid]), payload)
                except Interrupted:
                    raise Interrupted(
                        f"interrupted: {len(store.rows)} of {len(tasks)} missions are in "
                        f"{store.path}; rerun the same command to run the rest") from None
        finally:
            bar.close()
            store.export_parquet()
        return RunSummary(len(tasks), before, ran, time.perf_counter() - start,
                          executor.description, store.path, store.sorted_rows())
