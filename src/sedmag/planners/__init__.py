"""Planner registry: every planner, SEDMAG's variants and the baselines, by name.

``get_planner(name, **options)`` builds one; ``planner_names()`` lists them. The
registry is an immutable mapping from name to a factory (a frozen dataclass type whose
fields are the planner's options).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

from sedmag.errors import PlannerError
from sedmag.planners.dreams import DreamsPlanner
from sedmag.planners.sedmag import SedmagPlanner
from sedmag.planners.ssedmag import (
    SsedmagPlanner,
    SsedmagReducedBalancedPlanner,
    SsedmagReducedPlanner,
)
from sedmag.planners.static import (
    CirclesPlanner,
    DoubleScanPlanner,
    HilbertPlanner,
    LmatPlanner,
    ScanPlanner,
    ZcurvePlanner,
)
from sedmag.protocol import Planner

__all__ = ["PLANNERS", "get_planner", "planner_names"]

PLANNERS: Mapping[str, Callable[..., Planner]] = MappingProxyType({
    "sedmag": SedmagPlanner,
    "ssedmag": SsedmagPlanner,
    "ssedmag-reduced": SsedmagReducedPlanner,
    "ssedmag-reduced-balanced": SsedmagReducedBalancedPlanner,
    "zcurve": ZcurvePlanner,
    "dreams": DreamsPlanner,
    "scan": ScanPlanner,
    "double-scan": DoubleScanPlanner,
    "hilbert": HilbertPlanner,
    "circles": CirclesPlanner,
    "lmat": LmatPlanner,
})


def planner_names() -> list[str]:
    """Registered planner names, in registry order."""
    return list(PLANNERS)


def get_planner(name: str, **options: Any) -> Planner:
    """Build the planner registered as ``name`` with ``options``.

    Raises
    ------
    PlannerError
        For an unknown name (the message lists the known ones) or a bad option.
    """
    factory = PLANNERS.get(name)
    if factory is None:
        raise PlannerError(f"unknown planner {name!r}; choose one of: "
                           + ", ".join(planner_names()))
    try:
        return factory(**options)
    except TypeError as exc:
        raise PlannerError(f"planner {name!r}: {exc}") from None
