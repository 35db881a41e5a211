"""Parameter constraints declared as data, checked in one place.

Every configuration and planner dataclass declares, in a class attribute ``limits``, the
allowed values of its fields (scikit-learn's ``_parameter_constraints`` idea); its type
comes from the field's annotation. :func:`check_fields` checks both when the object is
built, so a bad value fails where it is made (the CLI's ``-o KEY=VALUE`` options too),
with a message that names the field, the value and what is allowed.

Supported annotations: ``int``, ``float``, ``bool``, ``str``, ``X | None`` of those; any
other annotation is checked by the field's own code. ``bool`` is never accepted as a
number (``True`` is an ``int`` in Python), an ``int`` field refuses ``2.5`` and ``1e9``
(a float), and every number must be finite.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import types
import typing
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from sedmag.core.errors import ConfigError, ConfigTypeError

__all__ = ["Interval", "OneOf", "check_fields", "check_planner_object", "check_seed",
           "declared_limits", "option_names"]


@dataclass(frozen=True)
class Interval:
    """Numbers between ``low`` and ``high`` (``None``: unbounded on that side).

    ``closed`` says which ends are allowed: ``"both"``, ``"left"``, ``"right"`` or
    ``"neither"``. ``unit`` is appended to the bounds in messages.
    """

    low: float | None = None
    high: float | None = None
    closed: str = "both"
    unit: str = ""

    def allows(self, value: float) -> bool:
        """Whether ``value`` is inside the interval."""
        if self.low is not None:
            if value < self.low or (value == self.low and self.closed in ("right", "neither")):
                return False
        if self.high is not None:
            if value > self.high or (value == self.high and self.closed in ("left", "neither")):
                return False
        return True

    def describe(self) -> str:
        """The interval in words, e.g. ``"> 0 m"`` or ``"in [1, 1000]"``."""
        unit = f" {self.unit}" if self.unit else ""
        left = "[" if self.closed in ("both", "left") else "("
        right = "]" if self.closed in ("both", "right") else ")"
        if self.low is not None and self.high is not None:
            return f"in {left}{_num(self.low)}, {_num(self.high)}{right}{unit}"
        if self.low is not None:
            return f"{'>=' if left == '[' else '>'} {_num(self.low)}{unit}"
        if self.high is not None:
            return f"{'<=' if right == ']' else '<'} {_num(self.high)}{unit}"
        return "a finite number"


@dataclass(frozen=True)
class OneOf:
    """One of a fixed set of strings."""

    options: tuple[str, ...]

    def allows(self, value: str) -> bool:
        """Whether ``value`` is one of the options."""
        return value in self.options

    def describe(self) -> str:
        """The options in words."""
        return "one of " + ", ".join(repr(o) for o in self.options)


Limit = Interval | OneOf


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else f"{x:g}"


def declared_limits(cls: type) -> dict[str, Limit]:
    """The ``limits`` of ``cls`` merged over its bases (subclasses override)."""
    out: dict[str, Limit] = {}
    for klass in reversed(cls.__mro__):
        out.update(getattr(klass, "limits", {}) if "limits" in vars(klass) else {})
    return out


def option_names(cls: type, *, exclude: Iterable[str] = ()) -> list[str]:
    """Sorted init field names of dataclass ``cls`` without ``exclude``."""
    skip = set(exclude)
    return sorted(f.name for f in dataclasses.fields(cls) if f.init and f.name not in skip)


def _base_types(annotation: Any) -> tuple[tuple[type, ...], bool]:
    """(allowed simple types, None allowed) of an annotation, or ((), ...) if not simple."""
    args = typing.get_args(annotation)
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        simple = tuple(a for a in args if a is not type(None))
        if all(a in (int, float, bool, str) for a in simple):
            return simple, type(None) in args
        return (), True
    if annotation in (int, float, bool, str):
        return (annotation,), False
    return (), True


_TYPE_WORDS = {int: "an integer", float: "a number", bool: "true or false", str: "a string"}


def _type_ok(value: Any, kinds: tuple[type, ...]) -> bool:
    if isinstance(value, bool):
        return bool in kinds
    if int in kinds and isinstance(value, numbers.Integral):
        return True
    if float in kinds and isinstance(value, numbers.Real):
        return True
    return str in kinds and isinstance(value, str)


def check_fields(obj: Any, *, owner: str | None = None,
                 limits: Mapping[str, Limit] | None = None) -> None:
    """Check every field of dataclass ``obj`` against its type and declared limit.

    Parameters
    ----------
    obj : a dataclass instance.
    owner : prefix of messages (e.g. ``"planner 'sedmag'"``); default none.
    limits : the constraints; default :func:`declared_limits` of ``obj``'s class.

    Raises
    ------
    ConfigTypeError
        A value of the wrong type (also a :class:`TypeError`).
    ConfigError
        A value outside its limit, or a non-finite float.
    """
    cls = type(obj)
    hints = typing.get_type_hints(cls)
    limits = declared_limits(cls) if limits is None else limits
    prefix = f"{owner}: " if owner else ""
    for f in dataclasses.fields(cls):
        value = getattr(obj, f.name)
        kinds, none_ok = _base_types(hints.get(f.name, Any))
        if value is None:
            if not none_ok:
                raise ConfigTypeError(f"{prefix}{f.name}=None: must be "
                                      + " or ".join(_TYPE_WORDS[k] for k in kinds))
            continue
        if kinds and not _type_ok(value, kinds):
            want = " or ".join(_TYPE_WORDS[k] for k in kinds if not (k is int and float in kinds))
            raise ConfigTypeError(f"{prefix}{f.name}={value!r}: must be {want}")
        limit = limits.get(f.name)
        if isinstance(value, numbers.Real) and not isinstance(value, bool) \
                and not math.isfinite(float(value)):
            hint = f" {limit.describe()}" if isinstance(limit, Interval) else ""
            raise ConfigError(f"{prefix}{f.name}={value!r}: must be a finite number{hint}")
        if limit is not None and not limit.allows(value):
            raise ConfigError(f"{prefix}{f.name}={value!r}: must be {limit.describe()}")


def check_seed(seed: Any) -> int:
    """``seed`` as an ``int`` >= 0, or a :class:`~sedmag.core.errors.ConfigError`.

    ``None`` is refused: numpy would draw fresh entropy and the mission could not be
    reproduced. Whoever wants a fresh seed asks for one explicitly and records it, e.g.
    ``seed=numpy.random.SeedSequence().entropy``.
    """
    if seed is None:
        raise ConfigTypeError("seed=None: give an integer seed >= 0 (a mission is "
                              "reproducible only from its seed; for a fresh one use "
                              "numpy.random.SeedSequence().entropy and record it)")
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise ConfigTypeError(f"seed={seed!r}: must be an integer >= 0")
    if seed < 0:
        raise ConfigError(f"seed={seed}: must be an integer >= 0")
    return int(seed)


def check_planner_object(planner: Any) -> None:
    """Refuse what is not a planner object (``None``, a name, a class), saying what to do."""
    if isinstance(planner, str):
        raise ConfigTypeError(f"planner={planner!r} is a name, not a planner; build one with "
                              f"sedmag.get_planner({planner!r})")
    if isinstance(planner, type):
        raise ConfigTypeError(f"planner={planner.__name__} is a class; pass an instance, "
                              f"e.g. {planner.__name__}()")
    if not (callable(getattr(planner, "plan", None))
            and isinstance(getattr(planner, "name", None), str)):
        raise ConfigTypeError(f"planner={planner!r}: must be a planner (an object with a "
                              f"'name' and a 'plan(brief, rng)' method; see "
                              f"sedmag.get_planner)")
