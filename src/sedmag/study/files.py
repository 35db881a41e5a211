"""Study files: a TOML description of a grid of missions and of what to draw from it.

A study file has these tables (every key is checked; a bad one is reported as one line
naming the file and the key)::

    [study]      name, title, description, seeds (count), first_seed, docs
    [scenario]   base scenario options, in ``sedmag run``'s names (sensors, density,
                 drones, deployment, layout, region_size, region, sigma, altitude,
                 min_beacons)
    [grid]       scenario options with a list of values each: the missions are the
                 product of the grid, the seeds and the series
    [[series]]   label, planner, options (planner options), scenario (overrides)
    [[figure]]   id, paper, title, x, y, series, where, file, pairs, [[figure.claim]]
                 (text, check)

A claim's ``check`` makes the paper's statement a computed verdict; the kinds are in
:mod:`sedmag.study.claims`. The paper's studies ship in the package
(:func:`study_names`).
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from sedmag.core.errors import ConfigError
from sedmag.core.inputs import check_input, collection_paused, read_input_text
from sedmag.study.claims import check_claim_spec
from sedmag.study.spec import X_COLUMNS, Y_COLUMNS, Claim, FigureSpec, Series, Study, StudyError
from sedmag.study.tasks import (
    MAX_MISSIONS,
    MAX_SEED,
    SCENARIO_KEYS,
    check_missions,
    check_scenario_options,
)

__all__ = ["load_study", "parse_study", "study_names", "study_path"]

#: A study's name: it is the default output directory (``./NAME``), so no path
#: separators, no ``..``, not empty.
_PLAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")


def _refuse_unknown(table: dict[str, Any], allowed: Sequence[str], where: str) -> None:
    """One clear line for the first key of ``table`` that is not ``allowed``."""
    for k in table:
        if k not in allowed:
            raise StudyError(f"{where} {k}: unknown key; use one of " + ", ".join(allowed))


def study_names() -> list[str]:
    """Names of the studies shipped in the package (``sedmag reproduce --list``)."""
    root = resources.files("sedmag.study") / "studies"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def study_path(name_or_path: str) -> Path:
    """The file of a shipped study's name, or ``name_or_path`` itself if it is a file."""
    p = Path(name_or_path)
    # a directory of a shipped study's name is its default output (./quick), not a file
    if p.suffix == ".toml" or (p.exists() and not p.is_dir()):
        check_input(p, "study file", error=StudyError)
        return p
    shipped = resources.files("sedmag.study") / "studies" / f"{name_or_path}.toml"
    if not shipped.is_file():
        raise StudyError(f"unknown study {name_or_path!r}; choose one of: "
                         + ", ".join(study_names()) + " (or give a .toml file)")
    return Path(str(shipped))


def load_study(name_or_path: str) -> Study:
    """Read and check a study by shipped name or file path."""
    path = study_path(name_or_path)
    text = _study_text(path)
    try:
        with collection_paused():
            data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{path.name}: not valid TOML: {exc}") from None
    except (ValueError, RecursionError) as exc:  # a 5,000-digit integer, nesting 100,000 deep
        what = "nested too deep" if isinstance(exc, RecursionError) else \
            str(exc).split(";")[0][:120]
        raise StudyError(f"{path.name}: not a usable TOML file: {what}") from None
    return parse_study(data, source=path.name, base_dir=str(path.parent.resolve()))


def _study_text(path: Path) -> str:
    """The study file's text: UTF-8 (a byte-order mark is ignored); UTF-16 or binary files
    are refused with what they seem to be (:func:`~sedmag.core.inputs.read_input_text`)."""
    return read_input_text(path, "study file", error=StudyError)


def _table(data: Mapping[str, Any], key: str, where: str, allowed: Sequence[str],
           required: Sequence[str] = ()) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise StudyError(f"{where}: [{key}]: expected a table")
    _refuse_unknown(value, allowed, f"{where}: [{key}]")
    for k in required:
        if k not in value:
            raise StudyError(f"{where}: [{key}] {k}: missing")
    return value


def _typed(value: Any, types: tuple[type, ...], where: str, what: str) -> Any:
    if isinstance(value, bool) and bool not in types or not isinstance(value, types):
        raise StudyError(f"{where}: expected {what}, got {value!r}")
    return value


def parse_study(data: Mapping[str, Any], *, source: str = "<study>",
                base_dir: str = ".") -> Study:
    """Check a study's parsed TOML and build the :class:`Study`.

    Raises
    ------
    StudyError
        One line naming ``source`` and the offending key.
    """
    for k in data:
        if k not in ("study", "scenario", "grid", "series", "figure"):
            raise StudyError(f"{source}: [{k}]: unknown table; use study, scenario, grid, "
                             f"series, figure")
    head = _table(data, "study", source, ("name", "title", "description", "seeds",
                                          "first_seed", "docs"), ("name", "seeds"))
    name = _typed(head["name"], (str,), f"{source}: [study] name", "a string")
    if not _PLAIN_NAME.fullmatch(name):
        raise StudyError(f"{source}: [study] name: {name[:60]!r} must be a plain name "
                         f"(letters, digits, '.', '_', '-', starting with a letter or digit, "
                         f"at most 100 characters): it names the output directory")
    seeds = _typed(head["seeds"], (int,), f"{source}: [study] seeds", "an integer")
    first = _typed(head.get("first_seed", 0), (int,), f"{source}: [study] first_seed",
                   "an integer")
    if seeds < 1:
        raise StudyError(f"{source}: [study] seeds: {seeds} must be >= 1")
    if seeds > MAX_MISSIONS:
        raise StudyError(f"{source}: [study] seeds: {seeds} is too many; a study has at "
                         f"most {MAX_MISSIONS} missions (sedmag.study.MAX_MISSIONS)")
    if first < 0:
        raise StudyError(f"{source}: [study] first_seed: {first} must be >= 0")
    if first > MAX_SEED - seeds + 1:
        raise StudyError(f"{source}: [study] first_seed: {first} is too large: the last seed, "
                         f"first_seed + seeds - 1, must be at most {MAX_SEED} (2**63 - 1; "
                         f"rows store seeds as 64-bit integers)")
    scenario = _table(data, "scenario", source, tuple(SCENARIO_KEYS))
    check_scenario_options(scenario, f"{source}: [scenario]")
    grid_raw = _table(data, "grid", source, tuple(SCENARIO_KEYS))
    grid: dict[str, tuple[Any, ...]] = {}
    for k, values in grid_raw.items():
        if not isinstance(values, list) or not values:
            raise StudyError(f"{source}: [grid] {k}: expected a non-empty list of values")
        for v in values:
            check_scenario_options({**scenario, k: v}, f"{source}: [grid]")
        grid[k] = tuple(values)
    series = _parse_series(data.get("series"), source, scenario)
    _check_size(source, seeds, grid, series)
    study = Study(name=name, title=str(head.get("title", name)),
                  description=str(head.get("description", "")),
                  seeds=tuple(range(first, first + seeds)), scenario=scenario, grid=grid,
                  series=series, figures=(), docs=str(head.get("docs", "")), source=source,
                  base_dir=base_dir)
    figures = _parse_figures(data.get("figure", []), source, study)
    return Study(**{**study.__dict__, "figures": figures})


def _check_size(source: str, seeds: int, grid: Mapping[str, tuple[Any, ...]],
                series: tuple[Series, ...]) -> None:
    """The mission cap, before the grid's points or any task are built."""
    points = math.prod(len(v) for v in grid.values())
    factors = [f"{len(v)} {k}" for k, v in grid.items()] + [f"{seeds} seeds",
                                                            f"{len(series)} series"]
    try:
        check_missions(points * seeds * len(series),
                       f"{source}: the study ({' x '.join(factors)})",
                       "use fewer seeds, grid values or series, or several studies")
    except ConfigError as exc:
        raise StudyError(str(exc)) from None


def _parse_series(raw: Any, source: str, scenario: Mapping[str, Any]) -> tuple[Series, ...]:
    if not isinstance(raw, list) or not raw:
        raise StudyError(f"{source}: [[series]]: at least one series is needed")
    out: list[Series] = []
    for i, entry in enumerate(raw):
        where = f"{source}: [[series]] #{i + 1}"
        if not isinstance(entry, dict):
            raise StudyError(f"{where}: expected a table")
        for k in entry:
            if k not in ("label", "planner", "options", "scenario"):
                raise StudyError(f"{where} {k}: unknown key; use label, planner, options, "
                                 f"scenario")
        planner = _typed(entry.get("planner"), (str,), f"{where} planner", "a planner name")
        label = _typed(entry.get("label", planner), (str,), f"{where} label", "a string")
        options = _typed(entry.get("options", {}), (dict,), f"{where} options", "a table")
        overrides = _typed(entry.get("scenario", {}), (dict,), f"{where} scenario", "a table")
        check_scenario_options({**scenario, **overrides}, f"{where} scenario:")
        if label in {s.label for s in out}:
            raise StudyError(f"{where} label: {label!r} is used twice")
        out.append(Series(label, planner, dict(options), dict(overrides)))
    return tuple(out)


_FIGURE_KEYS = ("id", "paper", "title", "x", "y", "series", "where", "file", "pairs", "claim")


def _parse_figures(raw: Any, source: str, study: Study) -> tuple[FigureSpec, ...]:
    if not isinstance(raw, list):
        raise StudyError(f"{source}: [[figure]]: expected an array of tables")
    labels = [s.label for s in study.series]
    out: list[FigureSpec] = []
    for i, entry in enumerate(raw):
        where = f"{source}: [[figure]] #{i + 1}"
        if not isinstance(entry, dict):
            raise StudyError(f"{where}: expected a table")
        _refuse_unknown(entry, _FIGURE_KEYS, where)
        fid = _typed(entry.get("id", f"figure{i + 1}"), (str,), f"{where} id", "a string")
        where = f"{source}: [[figure]] {fid}"
        x = _typed(entry.get("x", "density_per_m2"), (str,), f"{where} x", "a column name")
        y = _typed(entry.get("y"), (str,), f"{where} y", "a column name")
        if x not in X_COLUMNS:
            raise StudyError(f"{where} x: {x!r} is not one of " + ", ".join(X_COLUMNS))
        if y not in Y_COLUMNS:
            raise StudyError(f"{where} y: {y!r} is not one of " + ", ".join(Y_COLUMNS))
        series = tuple(_typed(entry.get("series", labels), (list,), f"{where} series",
                              "a list of series labels"))
        for s in series:
            if s not in labels:
                raise StudyError(f"{where} series: {s!r} is not a series label of the study")
        where_filter = _typed(entry.get("where", {}), (dict,), f"{where} where", "a table")
        for k in where_filter:
            if k not in X_COLUMNS:
                raise StudyError(f"{where} where {k}: not one of " + ", ".join(X_COLUMNS))
        file = _typed(entry.get("file", f"{fid}.png"), (str,), f"{where} file", "a file name")
        if Path(file).suffix.lower() not in (".png", ".pdf", ".svg") or Path(file).name != file:
            raise StudyError(f"{where} file: {file!r} must be a bare name ending in .png, "
                             f".pdf or .svg")
        pairs = []
        for pair in _typed(entry.get("pairs", []), (list,), f"{where} pairs", "a list"):
            if (not isinstance(pair, list) or len(pair) != 2
                    or any(p not in labels for p in pair)):
                raise StudyError(f"{where} pairs: {pair!r} must be [label, label] of series")
            pairs.append((pair[0], pair[1]))
        claims = []
        for j, c in enumerate(_typed(entry.get("claim", []), (list,), f"{where} claim",
                                     "an array of tables")):
            cw = f"{where} claim #{j + 1}"
            if not isinstance(c, dict) or set(c) - {"text", "check"} or "text" not in c:
                raise StudyError(f"{cw}: expected a table with text and optional check")
            check = c.get("check")
            if check is not None:
                check_claim_spec(check, labels, cw)
            claims.append(Claim(str(c["text"]), check))
        out.append(FigureSpec(id=fid, title=str(entry.get("title", fid)), x=x, y=y,
                              series=series, file=file, paper=str(entry.get("paper", "")),
                              where=where_filter, pairs=tuple(pairs), claims=tuple(claims)))
    _check_axes(out, study, source)
    return tuple(out)


def _check_axes(figures: list[FigureSpec], study: Study, source: str) -> None:
    """A figure's points must differ only in x: any other grid key needs ``where``."""
    to_column = {"density": "density_per_m2", "sensors": "sensors", "drones": "drones",
                 "sigma": "sigma_db", "altitude": "altitude_m", "min_beacons": "min_beacons"}
    for f in figures:
        for key in study.grid:
            column = to_column.get(key)
            if column != f.x and column not in f.where and len(study.grid[key]) > 1:
                raise StudyError(f"{source}: [[figure]] {f.id} where: grid key {key!r} varies "
                                 f"but is not the x axis; pick one value with where = "
                                 f"{{ {column or key} = ... }}")
