"""What a study is, as data: its series, figures and the paper's claims, and the
:class:`Study` itself (its grid of missions as tasks). Parsed from TOML by
:mod:`sedmag.study.files`; read by the runner, the aggregation and the report.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sedmag.core.errors import ConfigError, SedmagError
from sedmag.core.inputs import InputError
from sedmag.study.tasks import (
    MissionTask,
    canonical_json,
    check_missions,
    file_sha256,
)

__all__ = ["Claim", "FigureSpec", "Series", "Study", "StudyError", "X_COLUMNS", "Y_COLUMNS"]

#: Row columns a figure may put on its x axis or filter on with ``where``.
X_COLUMNS = ("density_per_m2", "sensors", "drones", "sigma_db", "altitude_m", "min_beacons")


#: Row columns a figure may plot.
Y_COLUMNS = ("failure_ratio", "localized_ratio", "rmse_m", "mean_error_m", "max_error_m",
             "crlb_rmse_m", "beacons_per_sensor", "beacon_points", "path_length_m",
             "energy_j", "latency_s")


class StudyError(ConfigError):
    """A study file that cannot be used."""


@dataclass(frozen=True)
class Series:
    """One line of the figures: a planner under one option set (and scenario overrides).

    ``planner`` is a planner name or import reference; from Python it may also be a
    planner instance or factory: it is then replaced by the planner's name, and the
    factory, serialized by value, goes with every task to the workers (``factory``).
    """

    label: str
    planner: str
    options: Mapping[str, Any] = field(default_factory=dict)
    scenario: Mapping[str, Any] = field(default_factory=dict)
    factory: bytes | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.planner, str):
            from sedmag.planners.registry import portable, resolve

            obj = self.planner
            object.__setattr__(self, "planner", resolve(obj)[0])
            object.__setattr__(self, "factory", portable(obj))


@dataclass(frozen=True)
class Claim:
    """The paper's statement about a figure, and optionally how to check it.

    ``check`` is ``None`` for a claim that is not checked automatically.
    """

    text: str
    check: Mapping[str, Any] | None = None


@dataclass(frozen=True)
class FigureSpec:
    """One figure of the report (and its table)."""

    id: str
    title: str
    x: str
    y: str
    series: tuple[str, ...]
    file: str
    paper: str = ""
    where: Mapping[str, Any] = field(default_factory=dict)
    pairs: tuple[tuple[str, str], ...] = ()
    claims: tuple[Claim, ...] = ()


@dataclass(frozen=True)
class Study:
    """A parsed study file.

    Attributes
    ----------
    name, title, description : text.
    seeds : the seeds of every point.
    scenario : base scenario options.
    grid : scenario options that vary, each with its values.
    series : the planners under their option sets.
    figures : what the report draws.
    docs : a link to the project's discussion of the results.
    source : where the file came from (for messages).
    base_dir : directory that relative deployment paths are resolved against.
    """

    name: str
    title: str
    description: str
    seeds: tuple[int, ...]
    scenario: Mapping[str, Any]
    grid: Mapping[str, tuple[Any, ...]]
    series: tuple[Series, ...]
    figures: tuple[FigureSpec, ...]
    docs: str = ""
    source: str = "<study>"
    base_dir: str = "."

    def series_by_label(self) -> dict[str, Series]:
        return {s.label: s for s in self.series}

    def mission_count(self) -> int:
        """Missions of the study: grid points x seeds x series (nothing is built)."""
        return math.prod(len(v) for v in self.grid.values()) * len(self.seeds) * \
            len(self.series)

    def _check_size(self) -> None:
        try:
            check_missions(self.mission_count(), f"{self.source}: the study",
                           "use fewer seeds, grid values or series, or several studies")
        except ConfigError as exc:
            raise StudyError(str(exc)) from None

    def grid_points(self) -> list[dict[str, Any]]:
        """Every combination of the grid's values, in file order."""
        keys = list(self.grid)
        return [dict(zip(keys, values, strict=True))
                for values in itertools.product(*(self.grid[k] for k in keys))]

    def definition(self) -> dict[str, Any]:
        """What determines the missions (not the figures): hashed into the store's
        manifest, so a changed definition is noticed."""
        return {"name": self.name, "seeds": list(self.seeds), "scenario": dict(self.scenario),
                "grid": {k: list(v) for k, v in self.grid.items()},
                "series": [{"label": s.label, "planner": s.planner, "options": dict(s.options),
                            "scenario": dict(s.scenario)} for s in self.series],
                "deployments": self._deployment_hashes()}

    def definition_json(self) -> str:
        return canonical_json(self.definition())

    def deployment_paths(self) -> list[str]:
        """The deployment files the study reads (resolved), sorted."""
        return sorted(self._deployment_paths())

    def _deployment_paths(self) -> set[str]:
        self._check_size()
        paths = set()
        for point in self.grid_points():
            for s in self.series:
                opts = {**self.scenario, **point, **s.scenario}
                if opts.get("deployment"):
                    paths.add(self._resolve(opts["deployment"]))
        return paths

    def _deployment_hashes(self) -> dict[str, str]:
        out = {}
        for p in sorted(self._deployment_paths()):
            out[Path(p).name] = self._sha256(p)
        return out

    def _sha256(self, path: str) -> str:
        try:
            return file_sha256(path, "deployment file")
        except InputError as exc:
            raise StudyError(f"{self.source}: {exc}") from None

    def _resolve(self, path: str) -> str:
        p = Path(path)
        return str(p if p.is_absolute() else (Path(self.base_dir) / p).resolve())

    def tasks(self, provenance: Mapping[str, str | None] | None = None) -> list[MissionTask]:
        """The study's missions, in order: grid point, then seed, then series.

        Raises
        ------
        StudyError
            If the study has more than :data:`~sedmag.study.tasks.MAX_MISSIONS` missions,
            if a series names a planner that is not registered, or a planner option that
            the planner does not have.
        """
        from sedmag.planners.registry import build, from_portable, portable

        self._check_size()
        factories: dict[str, bytes | None] = {}
        for s in self.series:
            try:
                blob = s.factory if s.factory is not None else portable(s.planner)
                build(s.planner, from_portable(s.planner, blob), s.options)
            except SedmagError as exc:
                raise StudyError(f"{self.source}: series {s.label!r}: {exc}") from None
            factories[s.label] = blob
        hashes = {}
        for p in self._deployment_paths():
            hashes[p] = self._sha256(p)
        out: list[MissionTask] = []
        for point in self.grid_points():
            for seed in self.seeds:
                for s in self.series:
                    opts = {**self.scenario, **point, **s.scenario}
                    sha = None
                    if opts.get("deployment"):
                        opts["deployment"] = self._resolve(opts["deployment"])
                        sha = hashes[opts["deployment"]]
                    out.append(MissionTask(self.name, len(out), s.label, s.planner,
                                           dict(s.options), opts, seed, sha, provenance,
                                           factories[s.label]))
        return out
