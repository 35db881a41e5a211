"""What a sweep's local workers share: imported once by their forkserver, before it forks
them (:class:`~sedmag.study.executors.LocalProcessExecutor`, issue 22 item 4).

Importing this module imports the mission stack (the world, the registry and the
built-in SEDMAG planners' modules) and flies one tiny mission of each planner named in
the environment variable :data:`PLANNERS_ENV` (comma-separated; set by the executor to
the sweep's planners; zcurve if unset), which loads their compiled kernels from numba's
cache (or compiles them, once, on a cold cache).
Every worker forked afterwards starts with all of it in memory instead of paying it
itself (about 1 CPU s a worker on the project's 2-core machine). A failure here is
logged and ignored: each worker then loads what it needs, as a spawned one does.
"""

from __future__ import annotations

import logging

from sedmag.study.executors import PRELOAD_PLANNERS_ENV as PLANNERS_ENV

log = logging.getLogger(__name__)


def preload() -> None:
    """Import the mission stack and load the kernels of the planners of
    :data:`PLANNERS_ENV` (one 30-sensor mission each)."""
    import importlib
    import os

    from sedmag.core.config import Scenario
    from sedmag.planners import get_planner
    from sedmag.study import tasks  # noqa: F401 - what every worker unpickles
    from sedmag.world.mission import run_mission

    for name in ("sedmag.planners.sedmag", "sedmag.planners.ssedmag"):
        importlib.import_module(name)
    for name in os.environ.get(PLANNERS_ENV, "zcurve").split(","):
        try:
            planner = get_planner(name)
        except Exception:  # noqa: BLE001 - not a registered name: its worker loads it
            continue
        run_mission(Scenario(sensors=30), planner, seed=0)


try:
    preload()
except Exception:  # noqa: BLE001 - never take the forkserver down: workers load lazily
    log.warning("sweep worker preload failed; each worker loads the mission stack itself",
                exc_info=True)
