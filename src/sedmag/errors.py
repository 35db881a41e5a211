"""The package's exceptions: one base class, so the CLI can turn any user mistake into
one line on stderr."""

__all__ = ["SedmagError", "ConfigError", "ConfigTypeError", "DeploymentError", "PlannerError",
           "OutputError"]


class SedmagError(Exception):
    """Base of every error a user can cause (bad option, bad file, impossible scenario)."""


class ConfigError(SedmagError, ValueError):
    """A configuration value is out of range."""


class DeploymentError(SedmagError, ValueError):
    """A deployment cannot be built or loaded (bad file, disconnected graph, ...)."""


class PlannerError(SedmagError, ValueError):
    """An unknown planner, or a planner that broke the simulator's rules."""


class ConfigTypeError(ConfigError, TypeError):
    """A configuration value has the wrong type (e.g. ``sensors="abc"``)."""


class OutputError(SedmagError):
    """An output file cannot be written (or two outputs name the same file)."""
