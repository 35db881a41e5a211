"""Reinforcement-learning environments on sedmag's simulator (docs/rl.md).

:class:`SedmagEnv` (a ``gymnasium.Env``, one drone) and :class:`SedmagParallelEnv` (a
``pettingzoo.ParallelEnv``, several) fly missions whose actions are move-and-beacon and
whose observations are only what the protocol gives a planner (:mod:`sedmag.env.view`).
They need the optional extra ``sedmag[rl]`` (gymnasium, pettingzoo); importing them
without it raises an ImportError that says so.

This layer sits above :mod:`sedmag.world`: it runs the simulator, and only its
:mod:`~sedmag.env.view` builds what an agent sees.
"""

from __future__ import annotations

import importlib
from typing import Any

from sedmag.env.episode import EnvOptions, RewardConfig

__all__ = ["EnvOptions", "RewardConfig", "SedmagEnv", "SedmagParallelEnv"]

_LAZY = {"SedmagEnv": ("sedmag.env.single", "gymnasium"),
         "SedmagParallelEnv": ("sedmag.env.parallel", "pettingzoo")}

_EXTRA = "pip install 'sedmag[rl]'"


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'sedmag.env' has no attribute {name!r}")
    module, needs = _LAZY[name]
    try:
        value = getattr(importlib.import_module(module), name)
    except ImportError as exc:
        missing = exc.name or ""
        if missing.split(".")[0] in ("gymnasium", "pettingzoo"):
            raise ImportError(f"sedmag.env.{name} needs {missing.split('.')[0]} (the "
                              f"optional extra sedmag[rl]): {_EXTRA}") from exc
        raise
    globals()[name] = value
    return value
