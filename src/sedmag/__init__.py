"""sedmag: plan and simulate drone missions that localize ground IoT sensors.

The front door is :func:`run_mission`::

    from sedmag import Scenario, get_planner, run_mission
    result = run_mission(Scenario(sensors=240), get_planner("sedmag"), seed=1)
    print(result.metrics())
"""

from sedmag._version import __version__
from sedmag.config import DroneConfig, LocalizationConfig, RadioConfig, Scenario
from sedmag.deployment import Deployment, generate_deployment, load_deployment
from sedmag.errors import ConfigError, DeploymentError, PlannerError, SedmagError
from sedmag.planners import get_planner, planner_names
from sedmag.protocol import MissionBrief, Planner
from sedmag.results import DroneStats, MissionResult
from sedmag.simulator import build_deployment, run_mission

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
    "generate_deployment",
    "get_planner",
    "load_deployment",
    "planner_names",
    "run_mission",
]
