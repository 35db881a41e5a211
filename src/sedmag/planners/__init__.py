"""Planner registry: every planner, SEDMAG's variants and the baselines, by name.

``get_planner(name, **options)`` builds one; ``planner_names()`` lists them. The
registry is an immutable mapping from name to a factory (a frozen dataclass type whose
fields are the planner's options).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

from sedmag.core.errors import PlannerError
from sedmag.core.validation import option_names
from sedmag.planners import static
from sedmag.planners.dreams import DreamsPlanner
from sedmag.planners.sedmag import SedmagPlanner
from sedmag.planners.ssedmag import (
    SsedmagPlanner,
    SsedmagReducedBalancedPlanner,
    SsedmagReducedPlanner,
)
from sedmag.protocol import Planner

__all__ = ["PLANNERS", "get_planner", "planner_names", "planner_options"]

PLANNERS: Mapping[str, Callable[..., Planner]] = MappingProxyType({
    "sedmag": SedmagPlanner,
    "ssedmag": SsedmagPlanner,
    "ssedmag-reduced": SsedmagReducedPlanner,
    "ssedmag-reduced-balanced": SsedmagReducedBalancedPlanner,
    "zcurve": static.ZcurvePlanner,
    "dreams": DreamsPlanner,
    "scan": static.ScanPlanner,
    "double-scan": static.DoubleScanPlanner,
    "hilbert": static.HilbertPlanner,
    "circles": static.CirclesPlanner,
    "lmat": static.LmatPlanner,
})


def planner_names() -> list[str]:
    """Registered planner names, in registry order."""
    return list(PLANNERS)


def planner_options(name: str) -> list[str]:
    """The option names (``-o KEY=VALUE`` keys) of planner ``name``, sorted.

    Every init field of the planner's dataclass except ``name``, which is the planner's
    registry identity and is not an option.
    """
    factory = _factory(name)
    if not dataclasses.is_dataclass(factory) or not isinstance(factory, type):
        return []
    return option_names(factory, exclude=("name",))


def _factory(name: str) -> Callable[..., Planner]:
    if not isinstance(name, str):
        raise PlannerError(f"planner name {name!r}: must be a string; choose one of: "
                           + ", ".join(planner_names()))
    factory = PLANNERS.get(name)
    if factory is None:
        raise PlannerError(f"unknown planner {name!r}; choose one of: "
                           + ", ".join(planner_names()))
    return factory


def get_planner(name: str, /, **options: Any) -> Planner:
    """Build the planner registered as ``name`` with ``options``.

    Options are checked against the planner's declared fields and limits
    (:mod:`sedmag.core.validation`) when it is built.

    Raises
    ------
    PlannerError
        For an unknown name (the message lists the known ones) or an unknown option (the
        message lists the valid ones).
    ConfigError
        For an option of the wrong type or out of its range (the message names it).
    """
    factory = _factory(name)
    valid = planner_options(name)
    unknown = sorted(set(options) - set(valid))
    if unknown:
        raise PlannerError(f"planner {name!r} has no option {unknown[0]!r}; valid options: "
                           + ", ".join(valid))
    return factory(**options)
