"""The package's exceptions: one base class, so the CLI can turn any user mistake into
one line on stderr."""

__all__ = ["SedmagError", "ConfigError", "ConfigTypeError", "DeploymentError", "PlannerError",
           "ProtocolViolation", "OutputError", "stop_signal_cause"]


class SedmagError(Exception):
    """Base of every error a user can cause (bad option, bad file, impossible scenario)."""


class ConfigError(SedmagError, ValueError):
    """A configuration value is out of range."""


class DeploymentError(SedmagError, ValueError):
    """A deployment cannot be built or loaded (bad file, disconnected graph, ...)."""


class PlannerError(SedmagError, ValueError):
    """An unknown planner, or a planner that broke the simulator's rules."""


class ProtocolViolation(PlannerError):
    """A planner broke the simulator's rules (a non-finite move, an unknown action, a
    mission that never ends): a bug in the planner, not a user's mistake. The CLI reports
    it as an internal error (exit status 70); it stays a :class:`PlannerError` for code
    that catches those."""


class ConfigTypeError(ConfigError, TypeError):
    """A configuration value has the wrong type (e.g. ``sensors="abc"``)."""


class OutputError(SedmagError):
    """An output file cannot be written (or two outputs name the same file)."""


def stop_signal_cause(exc: BaseException) -> BaseException | None:
    """The stop signal's exception (a ``KeyboardInterrupt`` or the CLI's ``Interrupted``,
    any ``BaseException`` that is not an ``Exception``) in ``exc``'s chain of causes, or
    None. A Ctrl-C that lands while compiled (numba) code calls back into Python
    surfaces as a ``SystemError`` caused by it: that is a stop, not a crash."""
    seen: set[int] = set()
    cur: BaseException | None = exc
    while cur is not None and id(cur) not in seen:
        if not isinstance(cur, Exception):
            return cur
        seen.add(id(cur))
        cur = cur.__cause__ or cur.__context__
    return None
