"""Studies: the paper's evaluation (and your own grids) from one command.

- :mod:`~sedmag.study.files`: TOML study files and the shipped studies
- :mod:`~sedmag.study.tasks`: one mission as a task, and its row (the store's schema)
- :mod:`~sedmag.study.store`: the resumable results store (JSON lines + Parquet);
  :mod:`~sedmag.study.journal` checks what it reads back
- :mod:`~sedmag.study.executors`: this process, local processes, Dask
- :mod:`~sedmag.study.runner`: run the missing missions of a study into its store
- :mod:`~sedmag.study.frames`: a store as a pandas DataFrame (:func:`load`)
- :mod:`~sedmag.study.stats`: bootstrap, Student-t, Clopper-Pearson, paired comparisons
- :mod:`~sedmag.study.aggregate`, :mod:`~sedmag.study.claims`,
  :mod:`~sedmag.study.figures`, :mod:`~sedmag.study.report`: from rows to the report
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from sedmag.study.files import load_study, study_names
    from sedmag.study.frames import load
    from sedmag.study.runner import RunSummary, run_study
    from sedmag.study.spec import Study
    from sedmag.study.store import Store, canonical_rows
    from sedmag.study.tasks import MAX_MISSIONS, ROW_SCHEMA, MissionTask, run_task

__all__ = ["MAX_MISSIONS", "ROW_SCHEMA", "MissionTask", "RunSummary", "Store", "Study",
           "canonical_rows", "load", "load_study", "run_study", "run_task", "study_names"]

#: Where each name of the package lives: loaded on first use, so that a sweep's worker,
#: which needs :mod:`~sedmag.study.tasks` only, does not import scipy.stats (through
#: :mod:`~sedmag.study.files`), about 1 CPU s a worker (issue 22, item 4).
_HOME = {"load_study": "files", "study_names": "files", "load": "frames",
         "RunSummary": "runner", "run_study": "runner", "Study": "spec", "Store": "store",
         "canonical_rows": "store", "MAX_MISSIONS": "tasks", "ROW_SCHEMA": "tasks",
         "MissionTask": "tasks", "run_task": "tasks"}


def __getattr__(name: str) -> Any:
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'sedmag.study' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"sedmag.study.{home}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
