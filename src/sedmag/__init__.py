"""sedmag: plan and simulate drone missions that localize ground IoT sensors.

The front door is :func:`run_mission`::

    from sedmag import Scenario, get_planner, run_mission
    result = run_mission(Scenario(sensors=240), get_planner("sedmag"), seed=1)
    print(result.metrics())
"""

from __future__ import annotations

import importlib
import logging
from typing import TYPE_CHECKING, Any

from sedmag import _compat
from sedmag.core.version import __version__

_compat.install()  # the import paths of 0.2 (sedmag.simulator, ...), for one release

# What the library reports (notes, fault events, retries) goes to the "sedmag" logger;
# nothing is shown unless the application configures logging (the CLI does: -v, -q).
logging.getLogger("sedmag").addHandler(logging.NullHandler())

if TYPE_CHECKING:
    from sedmag.checks import check_planner
    from sedmag.core.config import DroneConfig, LocalizationConfig, RadioConfig, Scenario
    from sedmag.core.errors import ConfigError, DeploymentError, PlannerError, SedmagError
    from sedmag.field.build import build_deployment
    from sedmag.field.deployment import Deployment
    from sedmag.field.files import load_deployment
    from sedmag.field.generators import generate_deployment
    from sedmag.planners import get_planner, planner_names, register_planner
    from sedmag.protocol import MissionBrief, Planner
    from sedmag.study.sweep import sweep
    from sedmag.world.mission import run_mission
    from sedmag.world.results import DroneStats, MissionResult

# The names below are imported on first use (PEP 562), so that ``import sedmag`` (and the
# ``sedmag`` command's first line of Python) costs milliseconds, not the second or two of
# numpy, scipy, numba and shapely: the command can install its Ctrl-C handling first.
_HOME = {
    "DroneConfig": "sedmag.core.config", "LocalizationConfig": "sedmag.core.config",
    "RadioConfig": "sedmag.core.config", "Scenario": "sedmag.core.config",
    "Deployment": "sedmag.field.deployment", "generate_deployment": "sedmag.field.generators",
    "load_deployment": "sedmag.field.files",
    "ConfigError": "sedmag.core.errors", "DeploymentError": "sedmag.core.errors",
    "PlannerError": "sedmag.core.errors", "SedmagError": "sedmag.core.errors",
    "get_planner": "sedmag.planners", "planner_names": "sedmag.planners",
    "register_planner": "sedmag.planners", "check_planner": "sedmag.checks",
    "sweep": "sedmag.study.sweep",
    "MissionBrief": "sedmag.protocol", "Planner": "sedmag.protocol",
    "DroneStats": "sedmag.world.results", "MissionResult": "sedmag.world.results",
    "build_deployment": "sedmag.field.build", "run_mission": "sedmag.world.mission",
}


def __getattr__(name: str) -> Any:
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'sedmag' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOME))


__all__ = [
    "ConfigError",
    "Deployment",
    "DeploymentError",
    "DroneConfig",
    "DroneStats",
    "LocalizationConfig",
    "MissionBrief",
    "MissionResult",
    "Planner",
    "PlannerError",
    "RadioConfig",
    "Scenario",
    "SedmagError",
    "__version__",
    "build_deployment",
    "check_planner",
    "generate_deployment",
    "get_planner",
    "load_deployment",
    "planner_names",
    "register_planner",
    "run_mission",
    "sweep",
]
