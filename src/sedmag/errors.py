"""``sedmag.errors``, the documented home of the exception hierarchy: the classes live in
:mod:`sedmag.core.errors` and are the same objects here."""

from sedmag.core.errors import (
    ConfigError,
    ConfigTypeError,
    DeploymentError,
    OutputError,
    PlannerError,
    SedmagError,
    stop_signal_cause,
)

__all__ = ["SedmagError", "ConfigError", "ConfigTypeError", "DeploymentError",
           "PlannerError", "OutputError", "stop_signal_cause"]
