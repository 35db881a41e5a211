"""Where a planner comes from: one resolver for every way of naming one.

A *planner spec* is any of

- a built-in name (``"sedmag"``, ``"zcurve"``, ...: :data:`BUILTIN`);
- a name registered at run time with :func:`register_planner`;
- a name of the entry-point group ``sedmag.planners`` of an installed package
  (``[project.entry-points."sedmag.planners"] myplanner = "mypkg.plan:MyPlanner"``);
- an import reference ``"module:attribute"`` (``"mypkg.plan:MyPlanner"``), imported
  without registering (the current directory is searched after ``sys.path``);
- (from Python) a planner factory (a class, or any callable returning a planner) or a
  planner instance.

:func:`resolve` turns a spec into ``(name, factory)``; everything else (``get_planner``,
``planner_names``, the study's tasks, ``check_planner``) goes through it. A factory is
checked when it is registered (callable; a class must have ``plan``) and what it builds
is checked when it is built (a ``name`` and a ``plan(brief, rng)``), so a factory that
is not a planner is one clear :class:`~sedmag.core.errors.PlannerError`.

Worker processes resolve built-in names, entry points and import references themselves;
a planner that exists only in this process (registered at run time, or given as an
object) travels to them by value: :func:`portable` serializes its factory with
cloudpickle, which also carries classes defined in ``__main__`` (a notebook, a script).
"""

from __future__ import annotations

import copy
import dataclasses
import importlib
import logging
import os
import re
import sys
from collections.abc import Callable, Iterator, Mapping
from functools import cache
from importlib.metadata import EntryPoint, entry_points
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from sedmag.core.errors import PlannerError
from sedmag.core.validation import option_names

if TYPE_CHECKING:
    from sedmag.protocol import Planner

__all__ = ["BUILTIN", "ENTRY_POINT_GROUP", "Factory", "build", "checked", "entry_point_names",
           "from_portable", "get_planner", "is_import_reference", "planner_names",
           "planner_options", "portable", "register_planner", "resolve",
           "unregister_planner"]

log = logging.getLogger("sedmag")

Factory = Callable[..., "Planner"]

#: The entry-point group that installed packages put their planners in.
ENTRY_POINT_GROUP = "sedmag.planners"

#: Where each built-in planner's class lives: imported when the planner is first looked up,
#: so that importing the registry (and the CLI) loads no planner, and a zcurve mission never
#: loads SEDMAG's modules (scipy.stats, the compiled grid).
_BUILTIN_CLASSES: dict[str, str] = {
    "sedmag": "sedmag.planners.sedmag:SedmagPlanner",
    "ssedmag": "sedmag.planners.ssedmag:SsedmagPlanner",
    "ssedmag-reduced": "sedmag.planners.ssedmag:SsedmagReducedPlanner",
    "ssedmag-reduced-balanced": "sedmag.planners.ssedmag:SsedmagReducedBalancedPlanner",
    "zcurve": "sedmag.planners.static:ZcurvePlanner",
    "dreams": "sedmag.planners.dreams:DreamsPlanner",
    "scan": "sedmag.planners.static:ScanPlanner",
    "double-scan": "sedmag.planners.static:DoubleScanPlanner",
    "hilbert": "sedmag.planners.static:HilbertPlanner",
    "circles": "sedmag.planners.static:CirclesPlanner",
    "lmat": "sedmag.planners.static:LmatPlanner",
    "cover": "sedmag.planners.cover:CoverPlanner",
}


class _Builtins(Mapping[str, Factory]):
    """The read-only mapping of the built-in planners; a class is imported on first use."""

    def __init__(self, where: Mapping[str, str]) -> None:
        self._where = MappingProxyType(dict(where))
        self._loaded: dict[str, Factory] = {}

    def __getitem__(self, name: str) -> Factory:
        factory = self._loaded.get(name)
        if factory is None:
            module_name, _, attr = self._where[name].partition(":")
            factory = getattr(importlib.import_module(module_name), attr)
            self._loaded[name] = factory
        return factory

    def __iter__(self) -> Iterator[str]:
        return iter(self._where)

    def __len__(self) -> int:
        return len(self._where)

    def __contains__(self, name: object) -> bool:
        return name in self._where

    def __repr__(self) -> str:
        return f"BUILTIN({', '.join(self._where)})"


#: The planners that ship with sedmag, by name (read-only; loaded on first use).
BUILTIN: Mapping[str, Factory] = _Builtins(_BUILTIN_CLASSES)

#: Planners registered in this process with :func:`register_planner`.
_REGISTERED: dict[str, Factory] = {}

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]*")
_REFERENCE = re.compile(r"[A-Za-z_][\w.]*:[A-Za-z_][\w.]*")


def is_import_reference(spec: object) -> bool:
    """Whether ``spec`` is a ``module:attribute`` import reference."""
    return isinstance(spec, str) and _REFERENCE.fullmatch(spec) is not None


@cache
def _entry_points() -> dict[str, list[EntryPoint]]:
    out: dict[str, list[EntryPoint]] = {}
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in BUILTIN:
            log.warning("entry point %s = %s (package %s) is ignored: %r is a built-in "
                        "planner", ep.name, ep.value, _dist(ep), ep.name)
            continue
        if not any(e.value == ep.value for e in out.get(ep.name, [])):
            out.setdefault(ep.name, []).append(ep)
    return out


def _dist(ep: EntryPoint) -> str:
    dist = getattr(ep, "dist", None)
    return getattr(dist, "name", None) or "?"


def entry_point_names() -> list[str]:
    """Planner names from installed packages' ``sedmag.planners`` entry points."""
    return sorted(_entry_points())


def planner_names() -> list[str]:
    """Every planner name: the built-in ones (in registry order), then those registered
    in this process, then those of installed packages' entry points."""
    names = list(BUILTIN) + [n for n in _REGISTERED if n not in BUILTIN]
    return names + [n for n in entry_point_names() if n not in names]


def _check_factory(factory: Any, what: str) -> Factory:
    """``factory`` if it can be a planner factory, else one clear PlannerError."""
    if isinstance(factory, type):
        if not callable(getattr(factory, "plan", None)):
            raise PlannerError(f"{what}: {factory.__module__}.{factory.__qualname__} is not a "
                               f"planner (a planner has a 'name' and a 'plan(brief, rng)' "
                               f"method)")
        return factory
    if callable(getattr(factory, "plan", None)):
        raise PlannerError(f"{what}: {factory!r} is a planner instance, not a factory; "
                           f"register its class (or a function that builds one)")
    if not callable(factory):
        raise PlannerError(f"{what}: {factory!r} is not a planner factory (a planner class, "
                           f"or a function that returns a planner)")
    return factory  # type: ignore[no-any-return]


def register_planner(name: str, factory: Factory, *, overwrite: bool = False) -> None:
    """Make ``factory`` the planner ``name`` everywhere a planner name is taken
    (``get_planner``, ``sweep``, studies, ``check_planner``), in this process and in the
    worker processes it starts.

    Parameters
    ----------
    name : letters, digits and ``_ . + -`` (no ``:``, which marks import references and
        sweep options).
    factory : a planner class, or any callable that builds a planner from keyword options.
    overwrite : replace an earlier registration or an installed package's entry point of
        the same name (the built-in planners cannot be replaced).

    Raises
    ------
    PlannerError
        For a bad name, a name that is taken (without ``overwrite``), or a factory that
        is not a planner's.
    """
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise PlannerError(f"register_planner: name {name!r}: use letters, digits and "
                           f"'_.+-' (no ':' or spaces)")
    factory = _check_factory(factory, f"register_planner({name!r})")
    if name in BUILTIN:
        raise PlannerError(f"register_planner: {name!r} is a built-in planner and cannot be "
                           f"replaced; pick another name")
    taken = name in _REGISTERED or name in _entry_points()
    if taken and not overwrite:
        where = "registered" if name in _REGISTERED else "an installed entry point"
        raise PlannerError(f"register_planner: planner {name!r} is already {where}; pass "
                           f"overwrite=True to replace it")
    if taken:
        log.info("planner %r replaced by %r", name, factory)
    _REGISTERED[name] = factory


def unregister_planner(name: str) -> None:
    """Forget a planner registered with :func:`register_planner` (no-op if there is none)."""
    _REGISTERED.pop(name, None)


def _unknown(name: object) -> PlannerError:
    return PlannerError(f"unknown planner {name!r}; choose one of: " + ", ".join(planner_names())
                        + " (or give an import reference, module:Class)")


def _import_reference(ref: str) -> Factory:
    module_name, _, attribute = ref.partition(":")
    cwd = os.getcwd()
    if cwd not in sys.path and "" not in sys.path:
        sys.path.append(cwd)  # like `python -m`: a module beside the user is found
    try:
        obj: Any = importlib.import_module(module_name)
    except Exception as exc:
        raise PlannerError(f"planner {ref!r}: cannot import {module_name!r} "
                           f"({type(exc).__name__}: {exc})") from None
    for part in attribute.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise PlannerError(f"planner {ref!r}: module {module_name!r} has no attribute "
                               f"{attribute!r}") from None
    return _check_factory(obj, f"planner {ref!r}")


def _entry_point(name: str) -> Factory:
    found = _entry_points()[name]
    if len(found) > 1:
        raise PlannerError(f"planner {name!r} is defined by several installed packages: "
                           + ", ".join(f"{_dist(ep)} ({ep.value})" for ep in found))
    ep = found[0]
    try:
        obj = ep.load()
    except Exception as exc:
        raise PlannerError(f"planner {name!r} (entry point {ep.value} of package {_dist(ep)}):"
                           f" cannot import it ({type(exc).__name__}: {exc})") from None
    return _check_factory(obj, f"planner {name!r} (entry point {ep.value})")


@dataclasses.dataclass(frozen=True)
class _Fixed:
    """The factory of a planner instance: copies of it (options replace dataclass
    fields)."""

    planner: Any

    def __call__(self, **options: Any) -> Planner:
        if dataclasses.is_dataclass(self.planner):
            return dataclasses.replace(self.planner, **options)  # type: ignore[type-var, return-value]
        if options:
            raise PlannerError(f"planner {self.planner.name!r}: an instance that is not a "
                               f"dataclass takes no options")
        return copy.deepcopy(self.planner)  # type: ignore[no-any-return]


def _name_of(factory: Factory) -> str:
    name = getattr(factory, "name", None)
    if isinstance(name, str):
        return name
    return checked(factory(), repr(factory)).name


def resolve(spec: Any) -> tuple[str, Factory]:
    """``(name, factory)`` of a planner spec (see the module docstring).

    Raises
    ------
    PlannerError
        For an unknown name, an import that fails, or something that is not a planner.
    """
    if isinstance(spec, str):
        if spec in BUILTIN:
            return spec, BUILTIN[spec]
        if spec in _REGISTERED:
            return spec, _REGISTERED[spec]
        if spec in _entry_points():
            return spec, _entry_point(spec)
        if is_import_reference(spec):
            return spec, _import_reference(spec)
        raise _unknown(spec)
    if isinstance(spec, _Fixed):
        return spec.planner.name, spec
    if not isinstance(spec, type) and callable(getattr(spec, "plan", None)):
        if not isinstance(getattr(spec, "name", None), str):
            raise PlannerError(f"planner {spec!r} has no 'name' (a string)")
        return spec.name, _Fixed(spec)
    if spec is None or not callable(spec):
        raise PlannerError(f"planner {spec!r}: must be a planner name, an import reference "
                           f"(module:Class), a planner or a planner factory; choose a name "
                           f"from: " + ", ".join(planner_names()))
    factory = _check_factory(spec, f"planner {spec!r}")
    return _name_of(factory), factory


def checked(planner: Any, name: str) -> Planner:
    """``planner`` if it is a planner, else one clear PlannerError naming ``name``."""
    if not (callable(getattr(planner, "plan", None))
            and isinstance(getattr(planner, "name", None), str)):
        raise PlannerError(f"planner {name!r}: its factory returned {planner!r}, which is not "
                           f"a planner (a planner has a 'name' and a 'plan(brief, rng)' "
                           f"method)")
    return planner  # type: ignore[no-any-return]


def _options_of(factory: Factory) -> list[str] | None:
    """Option names of a factory; None when they cannot be known (any callable)."""
    if isinstance(factory, _Fixed):
        target: Any = type(factory.planner)
    else:
        target = factory
    if dataclasses.is_dataclass(target) and isinstance(target, type):
        return option_names(target, exclude=("name",))
    return None


def planner_options(spec: Any) -> list[str]:
    """The option names (``-o KEY=VALUE`` keys) of a planner, sorted.

    Every init field of the planner's dataclass except ``name``, which is the planner's
    registry identity and is not an option; ``[]`` for a factory whose options cannot be
    read (not a dataclass).
    """
    return _options_of(resolve(spec)[1]) or []


def build(name: str, factory: Factory, options: Mapping[str, Any]) -> Planner:
    """``factory(**options)``, with the options checked against the planner's fields."""
    valid = _options_of(factory)
    if valid is not None:
        unknown = sorted(set(options) - set(valid))
        if unknown:
            raise PlannerError(f"planner {name!r} has no option {unknown[0]!r}; valid "
                               f"options: " + ", ".join(valid))
    try:
        planner = factory(**options)
    except TypeError as exc:
        if valid is not None or not options:
            raise
        raise PlannerError(f"planner {name!r}: options {sorted(options)} refused "
                           f"({exc})") from None
    return checked(planner, name)


def get_planner(name: Any, /, **options: Any) -> Planner:
    """Build the planner ``name`` (any planner spec: a name, an import reference, a
    factory or an instance) with ``options``.

    Options are checked against the planner's declared fields and limits
    (:mod:`sedmag.core.validation`) when it is built.

    Raises
    ------
    PlannerError
        For an unknown name (the message lists the known ones), a failed import, a
        factory that is not a planner's, or an unknown option (the message lists the
        valid ones).
    ConfigError
        For an option of the wrong type or out of its range (the message names it).
    """
    spec_name, factory = resolve(name)
    return build(spec_name, factory, options)


def portable(spec: Any) -> bytes | None:
    """What a fresh worker process needs to build ``spec`` besides its name: ``None``
    when the worker can resolve the name itself (a built-in, an entry point, an import
    reference), else the factory serialized by value (cloudpickle), for a planner that
    exists only in this process (registered at run time, or given as an object)."""
    if isinstance(spec, str) and (spec in BUILTIN or is_import_reference(spec)
                                  or (spec not in _REGISTERED and spec in _entry_points())):
        return None
    import cloudpickle

    factory = resolve(spec)[1]
    _by_value_if_unimportable(type(factory.planner) if isinstance(factory, _Fixed)
                              else factory)
    return cloudpickle.dumps(factory)  # type: ignore[no-any-return]


def _by_value_if_unimportable(obj: Any) -> None:
    """cloudpickle sends classes of importable modules by reference; a module whose top
    package a fresh process cannot find (one loaded from a file path) goes by value."""
    import cloudpickle

    module = sys.modules.get(getattr(obj, "__module__", None) or "")
    if module is None or module.__name__ == "__main__":
        return
    top = module.__name__.split(".")[0]
    for finder in sys.meta_path:  # not importlib.util.find_spec: it answers from sys.modules
        try:
            if getattr(finder, "find_spec", None) and finder.find_spec(top, None):
                return
        except (ImportError, ValueError, AttributeError):
            continue
    cloudpickle.register_pickle_by_value(module)


def from_portable(name: str, blob: bytes | None) -> Factory:
    """The factory of :func:`portable`'s output (``None``: resolve ``name``)."""
    if blob is None:
        return resolve(name)[1]
    import pickle

    return pickle.loads(blob)  # type: ignore[no-any-return]
