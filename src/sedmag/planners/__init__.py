"""Planner registry: every planner, SEDMAG's variants and the baselines, by name, and
your own (:mod:`sedmag.planners.registry`).

``get_planner(name, **options)`` builds one; ``planner_names()`` lists them;
``register_planner(name, factory)`` adds one. ``PLANNERS`` is the read-only mapping of
the built-in ones, from name to a factory (a frozen dataclass type whose fields are the
planner's options); installed packages add theirs through the entry-point group
``sedmag.planners``, and ``module:Class`` import references work wherever a name does.
"""

from __future__ import annotations

from sedmag.planners.registry import (
    BUILTIN,
    ENTRY_POINT_GROUP,
    get_planner,
    planner_names,
    planner_options,
    register_planner,
    resolve,
    unregister_planner,
)

__all__ = ["ENTRY_POINT_GROUP", "PLANNERS", "get_planner", "planner_names", "planner_options",
           "register_planner", "resolve", "unregister_planner"]

#: The built-in planners, by name (read-only).
PLANNERS = BUILTIN
