"""``sedmag.errors``, the documented home of the exception hierarchy: the classes live in
:mod:`sedmag.core.errors` and are the same objects here."""

from sedmag.core.errors import (
    ConfigError,
    ConfigTypeError,
    DeploymentError,
    OutputError,
    PlannerError,
    ProtocolViolation,
    SedmagError,
    stop_signal_cause,
)

__all__ = ["SedmagError", "ConfigError", "ConfigTypeError", "DeploymentError",
           "PlannerError", "ProtocolViolation", "OutputError", "stop_signal_cause"]
