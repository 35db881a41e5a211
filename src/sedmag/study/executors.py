"""Where missions run: this process, local worker processes, or a Dask cluster.

Every executor has one method, :meth:`Executor.outcomes`, an iterator of
``(status, task_id, payload)`` tuples (:func:`~sedmag.study.tasks.run_task_safe`) in
completion order. It polls ``should_stop`` at least every :data:`POLL_S` seconds; when it
returns true the executor stops its workers and raises :class:`Interrupted`. Rows do not
depend on the executor: each mission is a pure function of its task.

Local workers ignore SIGINT (the terminal sends Ctrl-C to the whole process group; the
parent decides what to do), and each runs a watchdog thread that ends it as soon as its
parent is gone, so a SIGKILLed run leaves no orphans.

Where the platform has it (Linux, macOS), local workers are forked from a ``forkserver``
that first imports :mod:`sedmag.study.preload` (the mission stack, with the world's
compiled kernels loaded): the import is paid once per run instead of once per worker
(issue 22 item 4; ``benchmarks/sweep_overhead.py``). Elsewhere they are spawned.
"""

from __future__ import annotations

import logging
import logging.handlers
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Protocol

from sedmag.core.errors import ConfigError, SedmagError
from sedmag.study.tasks import MAX_MISSIONS, MissionTask, check_missions, run_task_safe

__all__ = ["DaskExecutor", "Executor", "InProcessExecutor", "Interrupted",
           "LocalProcessExecutor", "POLL_S", "cap_workers", "make_executor", "available_cores",
           "worker_count", "check_sweep_size", "MAX_SWEEP_TASKS"]

#: How often (s) an executor checks whether to stop.
POLL_S = 0.2

#: How long (s) to try to reach a ``--scheduler`` address before giving up.
CONNECT_TIMEOUT_S = 10.0

Outcome = tuple[str, str, Any]


class Interrupted(SedmagError):
    """The run was stopped (Ctrl-C); every finished mission is in the store."""


class Executor(Protocol):
    """Runs tasks; see the module docstring."""

    description: str

    def outcomes(self, tasks: Sequence[MissionTask],
                 should_stop: Callable[[], bool]) -> Iterator[Outcome]: ...

    def prepare(self) -> None:
        """Check that the executor can run (connect to a scheduler): called before any file
        is made, so a wrong address fails first."""

    def kill(self) -> None:
        """Stop every worker this executor started and release its resources."""

    def abandon(self) -> None:
        """Kill this executor's worker processes without waiting (second Ctrl-C)."""


#: The most missions one sweep may hold: the one cap of studies and sweeps,
#: :data:`~sedmag.study.tasks.MAX_MISSIONS` (this name is kept for compatibility).
MAX_SWEEP_TASKS = MAX_MISSIONS


def available_cores() -> int:
    """CPU cores this process may run on (its affinity mask where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def worker_count(requested: int, tasks: int | None = None) -> tuple[int, str | None]:
    """Worker processes to start for ``requested`` (>= 1): at most the available cores
    (more only compete for them; results are the same for any count) and at most one
    per task.

    Returns
    -------
    (workers, note): ``note`` says so when the request was capped at the cores, else None.

    Raises
    ------
    ConfigError
        For ``requested < 1``.
    """
    if isinstance(requested, bool) or not isinstance(requested, int) or requested < 1:
        raise ConfigError(f"workers={requested!r}: must be an integer >= 1")
    cores = available_cores()
    workers = min(requested, cores)
    note = (f"--workers {requested} capped at {cores}, the CPU cores available"
            if workers < requested else None)
    if tasks is not None:
        workers = max(1, min(workers, tasks))
    return workers, note


def check_sweep_size(count: int) -> None:
    """Refuse a sweep of more than :data:`~sedmag.study.tasks.MAX_MISSIONS` missions."""
    check_missions(count, "the sweep", "use fewer seeds, sensor counts, grid values or "
                                       "planners, or several sweeps")


def cap_workers(workers: int) -> int:
    """``workers`` capped at the cores available (at least 1)."""
    return worker_count(max(1, int(workers)))[0]


class InProcessExecutor:
    """Missions one after the other in this process (``--workers 1``).

    While a mission runs, ``in_mission`` is true: a Ctrl-C then raises
    ``KeyboardInterrupt`` inside it (:mod:`sedmag.study.runner`), so a long mission does
    not delay the stop; its half-done work is dropped.
    """

    description = "1 worker (this process)"
    in_mission = False

    def outcomes(self, tasks: Sequence[MissionTask],
                 should_stop: Callable[[], bool]) -> Iterator[Outcome]:
        for task in tasks:
            if should_stop():
                raise Interrupted("stopped")
            self.in_mission = True
            try:
                outcome = run_task_safe(task)
            except KeyboardInterrupt:
                raise Interrupted("stopped") from None
            finally:
                self.in_mission = False
            yield outcome

    def prepare(self) -> None:
        pass

    def kill(self) -> None:
        pass

    def abandon(self) -> None:
        pass


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: it exists
        return True
    return True


def _watch_parent(parent: int, started_by: int) -> None:
    """End this worker once the run (``parent``) is gone: it was started by the run
    itself (spawned) or by the run's forkserver (which ends with the run); either way
    its parent process changes, or the run's process no longer exists."""
    while True:
        if os.getppid() != started_by or not _alive(parent):
            os._exit(1)
        time.sleep(0.5)


def _worker_init(parent: int, log_queue: Any = None, log_level: int = logging.WARNING) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent, os.getppid()), daemon=True).start()
    if log_queue is not None:  # the parent shows the library's info: send records there
        logger = logging.getLogger("sedmag")
        logger.addHandler(logging.handlers.QueueHandler(log_queue))
        logger.setLevel(log_level)


class _Relay(logging.Handler):
    """Hands a worker's log record to this process's logger of the same name."""

    def emit(self, record: logging.LogRecord) -> None:
        logging.getLogger(record.name).handle(record)


#: The module a forkserver imports before it forks the workers.
PRELOAD_MODULE = "sedmag.study.preload"

#: The environment variable that names the sweep's planners to that module.
PRELOAD_PLANNERS_ENV = "SEDMAG_PRELOAD_PLANNERS"


def _context() -> Any:
    """The multiprocessing context of local workers: a forkserver that preloads
    :data:`PRELOAD_MODULE` where the platform has one, else spawn."""
    import multiprocessing

    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        # "__main__" as spawn does: a script's own module is imported in the workers too
        ctx.set_forkserver_preload(["__main__", PRELOAD_MODULE])
        return ctx
    return multiprocessing.get_context("spawn")


class LocalProcessExecutor:
    """Missions on ``workers`` local processes (capped at the machine's cores).

    At most two tasks per worker are in flight, so a stop cancels little and the
    parent's memory stays small for any study size.
    """

    def __init__(self, workers: int) -> None:
        self.workers = cap_workers(workers)
        self.description = f"{self.workers} local worker processes"
        self._pool: ProcessPoolExecutor | None = None
        self._listener: logging.handlers.QueueListener | None = None

    def outcomes(self, tasks: Sequence[MissionTask],
                 should_stop: Callable[[], bool]) -> Iterator[Outcome]:
        # the forkserver (started with the first worker) loads these planners' kernels
        os.environ[PRELOAD_PLANNERS_ENV] = ",".join(sorted({t.planner for t in tasks
                                                   if t.factory is None}))
        ctx = _context()
        library = logging.getLogger("sedmag")
        log_queue = None
        if library.isEnabledFor(logging.INFO):  # -v: the workers' records are shown too
            log_queue = ctx.Queue()
            self._listener = logging.handlers.QueueListener(log_queue, _Relay())
            self._listener.start()
        self._pool = ProcessPoolExecutor(self.workers, mp_context=ctx,
                                         initializer=_worker_init,
                                         initargs=(os.getpid(), log_queue,
                                                   library.getEffectiveLevel()))
        pending: set[Future[Outcome]] = set()
        queue = iter(tasks)
        try:
            while True:
                while len(pending) < 2 * self.workers:
                    task = next(queue, None)
                    if task is None:
                        break
                    pending.add(self._pool.submit(run_task_safe, task))
                if not pending:
                    return
                done, pending = wait(pending, timeout=POLL_S, return_when=FIRST_COMPLETED)
                for future in done:
                    yield future.result()
                if should_stop():
                    raise Interrupted("stopped")
        finally:
            self.kill()

    def prepare(self) -> None:
        pass

    def kill(self) -> None:
        listener, self._listener = self._listener, None
        pool, self._pool = self._pool, None
        if pool is None:
            if listener is not None:
                listener.stop()
            return
        # ProcessPoolExecutor has no public way to end running workers before Python
        # 3.14 (terminate_workers); its process table is the documented-by-source way.
        processes = list(getattr(pool, "_processes", {}).values())
        for p in processes:
            if p.is_alive():
                p.kill()
        pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            p.join(timeout=5)
        if listener is not None:
            listener.stop()  # after the workers: their last records are shown

    def abandon(self) -> None:
        pool = self._pool
        for p in list(getattr(pool, "_processes", {}).values()) if pool else []:
            try:
                os.kill(p.pid, signal.SIGKILL)
            except (OSError, TypeError):
                pass


class DaskExecutor:
    """Missions on a Dask cluster: an existing scheduler (``address``) or a
    ``LocalCluster`` of ``workers`` single-threaded processes (``address="local"``)."""

    def __init__(self, address: str, workers: int) -> None:
        self.address = address
        self.workers = cap_workers(workers)
        self._client: Any = None
        self._cluster: Any = None
        self.description = ("Dask LocalCluster" if address == "local"
                            else f"Dask scheduler {address}")

    def _connect(self) -> Any:
        from distributed import Client, LocalCluster

        for name in ("distributed", "tornado"):
            logging.getLogger(name).setLevel(logging.ERROR)
        if self.address == "local":
            # The cluster's processes inherit an ignored SIGINT (Python keeps it ignored
            # at start-up): Ctrl-C is this process's to handle, not theirs.
            main = threading.current_thread() is threading.main_thread()
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
            try:
                self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                             processes=True, dashboard_address=None,
                                             silence_logs=logging.ERROR)
            finally:
                if main:
                    signal.signal(signal.SIGINT, previous)
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(self.address, timeout=f"{CONNECT_TIMEOUT_S}s")
            except (OSError, ValueError, TypeError) as exc:  # refused, timed out, malformed
                raise SedmagError(f"--scheduler {self.address}: cannot connect ({exc}); give "
                                  f"a running scheduler's address (tcp://host:8786) or "
                                  f"'local'") from None
        return self._client

    def prepare(self) -> None:
        """Connect to an existing scheduler now (a LocalCluster starts when needed)."""
        if self.address != "local" and self._client is None:
            self._connect()

    def outcomes(self, tasks: Sequence[MissionTask],
                 should_stop: Callable[[], bool]) -> Iterator[Outcome]:
        from distributed import wait as dask_wait

        client = self._client or self._connect()
        threads = max(1, sum(client.nthreads().values()))
        self.description += f" ({threads} worker threads)"
        pending: set[Any] = set()
        queue = iter(tasks)
        try:
            while True:
                while len(pending) < 2 * threads:
                    task = next(queue, None)
                    if task is None:
                        break
                    pending.add(client.submit(run_task_safe, task, pure=False,
                                              key=f"sedmag-{task.task_id}-{os.getpid()}"))
                if not pending:
                    return
                try:
                    done, not_done = dask_wait(list(pending), timeout=POLL_S,
                                               return_when="FIRST_COMPLETED")
                except TimeoutError:
                    done, not_done = set(), pending
                pending = set(not_done)
                for future in done:
                    yield future.result()
                if should_stop():
                    client.cancel(list(pending))
                    self.abandon()  # our own LocalCluster's workers: no need to wait
                    raise Interrupted("stopped")
        finally:
            self.kill()

    def kill(self) -> None:
        client, self._client = self._client, None
        cluster, self._cluster = self._cluster, None
        if client is not None:
            client.close(timeout=5)
        if cluster is not None:
            cluster.close(timeout=5)

    def abandon(self) -> None:
        """A LocalCluster's worker processes are children of its nannies; they end when
        this process does (an existing scheduler's workers belong to their user)."""
        cluster = self._cluster
        for proc in getattr(cluster, "workers", {}).values() if cluster else []:
            pid = getattr(proc, "pid", None)  # a Nanny: its worker process
            if pid:
                try:
                    os.kill(pid, signal.SIGKILL)
                except OSError:
                    pass


def make_executor(workers: int, scheduler: str | None = None) -> Executor:
    """The executor for ``--workers`` and ``--scheduler``."""
    if scheduler:
        return DaskExecutor(scheduler, workers)
    if cap_workers(workers) == 1:
        return InProcessExecutor()
    return LocalProcessExecutor(workers)
