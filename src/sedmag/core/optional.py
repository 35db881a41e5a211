"""Optional dependencies: import one, or say in one line which extra installs it."""

from __future__ import annotations

import importlib
from types import ModuleType

from sedmag.core.errors import SedmagError

__all__ = ["MissingDependency", "require"]


class MissingDependency(SedmagError, ImportError):
    """An optional dependency is not installed; the message names the extra."""


def require(module: str, extra: str, what: str) -> ModuleType:
    """Import ``module`` for ``what`` (e.g. ``"MissionResult.to_frame()"``), or raise
    :class:`MissingDependency` saying ``pip install 'sedmag[extra]'``."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingDependency(f"{what} needs {module}, which is not installed; install it "
                                f"with: pip install 'sedmag[{extra}]'") from None
