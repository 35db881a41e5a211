"""The command line's shared options and checks: every option of more than one command is
declared here, once, and its value checked here, once.

``run``, ``sweep`` and ``reproduce`` take their scenario and execution options from
:func:`scenario_options` and :func:`execution_options`; an option that is a grid axis of a
sweep (``--sensors``, ``--density``, ``--drones``, ``--sigma``, ``--min-beacons``) is
repeatable there and single in ``run``, under the same name. Output paths are checked
before any work (:func:`prepare_outputs`), and informational lines are
:class:`Note` warnings, printed by :func:`sedmag.cli.app.main` only on success.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import click
from click.core import ParameterSource

from sedmag.core.config import CHANNELS, LAYOUTS, MAX_COORDINATE_M, RADIO_PRESETS, Scenario
from sedmag.core.errors import OutputError
from sedmag.core.pathloss import A2G_ENVIRONMENTS
from sedmag.io.commit import Output, check_outputs, output_directories, recover_stale
from sedmag.planners import get_planner

__all__ = ["FIGURE_SUFFIXES", "Note", "note", "scenario_options", "execution_options",
           "check_writable", "check_input_file", "prepare_outputs", "parse_region",
           "parse_options", "given",
           "refuse_conflicts", "check_sweep_options"]

#: Name endings accepted for figures (matplotlib renders the format from the name).
FIGURE_SUFFIXES = (".png",)

F = TypeVar("F", bound=Callable[..., Any])


class Note(UserWarning):
    """An informational line, ``sedmag: note: ...``; like warnings it is printed when the
    command succeeds, so a failing command still prints its error line alone."""


def note(text: str) -> None:
    """Print ``sedmag: note: text`` when the command succeeds."""
    warnings.warn(text, Note, stacklevel=2)


@dataclass(frozen=True)
class _Option:
    """One option's declaration. ``axis``: repeatable in a sweep (a grid axis), where
    ``grid_help`` replaces ``help`` and the default is the empty tuple."""

    flags: tuple[str, ...]
    dest: str
    help: str
    type: Any = None
    default: Any = None
    show_default: Any = False
    metavar: str | None = None
    multiple: bool = False
    axis: bool = False
    grid_help: str | None = None
    flag: bool = False

    def decorator(self, *, grid: bool) -> Callable[[F], F]:
        if self.flag:
            return click.option(*self.flags, self.dest, is_flag=True, help=self.help)
        repeat = self.multiple or (grid and self.axis)
        return click.option(
            *self.flags, self.dest, type=self.type,
            default=() if repeat else self.default, multiple=repeat,
            show_default=False if repeat else self.show_default, metavar=self.metavar,
            help=(self.grid_help or self.help) if grid and self.axis else self.help)


_SCENARIO: dict[str, _Option] = {o.dest: o for o in (
    _Option(("--sensors",), "sensors", "Number of sensors to place (ignored with --deployment).",
            type=int, default=240, show_default=True, axis=True,
            grid_help="Sensor count (repeatable; default 80 160 240 320 400 480)."),
    _Option(("--density",), "density", "Sensors per m^2 instead of --sensors (e.g. 0.008 to "
            "0.048).", type=float, axis=True,
            grid_help="Sensors per m^2 instead of --sensors (repeatable)."),
    _Option(("--drones",), "drones", "Number of drones.", type=int, default=1,
            show_default=True, axis=True,
            grid_help="Drones per mission (repeatable; default 1)."),
    _Option(("--deployment",), "deployment", "Text/CSV file of 'id x y' rows (metres, '#' "
            "comments), or a shipped deployment by name: intel-lab.",
            type=click.Path(dir_okay=False)),
    _Option(("--layout",), "layout", "Generator for random fields.",
            type=click.Choice(list(LAYOUTS)), default="grown", show_default=True),
    _Option(("--region-size",), "region_size", "Side of the square region, m (default 100; "
            "for files: their bounding box).", type=float),
    _Option(("--region",), "region_text", "Region polygon vertices, m (instead of "
            "--region-size).", metavar="'X,Y X,Y ...'"),
    _Option(("--sigma",), "sigma_db", "Shadowing standard deviation, dB.", type=float,
            default=math.sqrt(3), show_default="sqrt(3)", axis=True,
            grid_help="Shadowing standard deviation, dB (repeatable; default sqrt(3))."),
    _Option(("--altitude",), "altitude_m", "Drone altitude above the sensors, m; must be "
            "below the sensor range (the paper's radio: 12.59 m; see --radio-preset).",
            type=float, default=1.0, show_default=True),
    _Option(("--radio-preset",), "radio_preset", "Radio settings by name: 'paper' (-25 dBm, "
            "12.59 m range) or 'cc2420-0dbm' (0 dBm, 72.1 m); the options below override it.",
            type=click.Choice(list(RADIO_PRESETS)), default="paper", show_default=True),
    _Option(("--tx-power",), "tx_power_dbm", "Transmit power of the sensors (and the "
            "drone's default), dBm (default: the preset's; paper -25).", type=float,
            metavar="DBM"),
    _Option(("--sensitivity",), "sensitivity_dbm", "Receiver sensitivity, dBm (default: the "
            "preset's; paper -90).", type=float, metavar="DBM"),
    _Option(("--path-loss-exponent",), "exponent", "Path-loss exponent beyond the reference "
            "distance (default: the preset's; paper 3.3).", type=float, metavar="N"),
    _Option(("--channel",), "channel", "Beacon channel: the paper's log-distance law, or "
            "'a2g', air-to-ground with elevation-dependent line of sight (Al-Hourani et al. "
            "2014; docs/real-world.md).", type=click.Choice(list(CHANNELS)),
            default="paper", show_default=True),
    _Option(("--a2g-environment",), "a2g_environment", "Environment of --channel a2g.",
            type=click.Choice(list(A2G_ENVIRONMENTS)), default="suburban",
            show_default=True),
    _Option(("--gnss-sigma",), "gnss_sigma_m", "The drone's own position error (GNSS), "
            "standard deviation per axis, m (about 1-3; RTK 0.02).", type=float, default=0.0,
            show_default=True, metavar="M"),
    _Option(("--speed",), "speed_mps", "Drone cruise speed, m/s.", type=float, default=2.0,
            show_default=True, metavar="M_S"),
    _Option(("--reception",), "reception", "Who hears a beacon: 'measured' RSS >= "
            "sensitivity, or the ideal 'disk'.", type=click.Choice(["measured", "disk"]),
            default="measured", show_default=True),
    _Option(("--min-beacons",), "min_beacons", "Beacons a sensor needs before it localizes "
            "(3 or more).", type=int, default=3, show_default=True, axis=True,
            grid_help="Beacons a sensor needs before it localizes (repeatable; default 3)."),
    _Option(("--fix-test",), "fix_test", "Which fixes count: 'consistency' (a fix must pass "
            "the sensor's own consistency test) or 'none' (the paper's rule: any fix from "
            "enough non-collinear beacons).", type=click.Choice(["consistency", "none"]),
            default="consistency", show_default=True),
    _Option(("--oracle",), "oracle", "Also compute path_oracle_m, the reference path from "
            "the true positions (docs/bounds.md; seconds per mission).", flag=True),
    _Option(("-o", "--option"), "planner_options", "Planner option, e.g. -o "
            "order_method=exact-dft (repeatable).", metavar="KEY=VALUE", multiple=True),
)}

_EXECUTION: dict[str, _Option] = {o.dest: o for o in (
    _Option(("--workers",), "workers", "Worker processes (capped at the machine's cores), or "
            "the size of a --scheduler local cluster.", type=int, default=2,
            show_default=True),
    _Option(("--scheduler",), "scheduler", "Run on Dask: a scheduler address "
            "(tcp://host:8786) or 'local' for a LocalCluster.", metavar="ADDRESS|local"),
    _Option(("--quiet",), "quiet", "No progress bar (run: nor the metrics table).", flag=True),
)}


def _apply(options: list[_Option], grid: bool) -> Callable[[F], F]:
    def decorate(command: F) -> F:
        for option in reversed(options):
            command = option.decorator(grid=grid)(command)
        return command
    return decorate


def scenario_options(*names: str, grid: bool = False) -> Callable[[F], F]:
    """Add the scenario options ``names`` (their destinations, e.g. ``"sigma_db"``) to a
    command, in that order; with ``grid`` the sweep's axes are repeatable."""
    return _apply([_SCENARIO[n] for n in names], grid)


def execution_options(*names: str) -> Callable[[F], F]:
    """Add ``--workers``, ``--scheduler`` and ``--quiet`` (by destination) to a command."""
    return _apply([_EXECUTION[n] for n in names], False)


def check_writable(path: str | None, option: str) -> None:
    """Refuse one output path that cannot be written (a usage error, exit status 2)."""
    if path is not None:
        prepare_outputs([Output(option, path, lambda: b"")], {})


def check_input_file(path: str, option: str, hint: str = "") -> None:
    """Refuse an input file given on the command line that is missing, not a regular file
    (a FIFO, a directory, a device: found without opening it, so nothing blocks) or over
    the input cap (:func:`sedmag.core.inputs.check_input`); a usage error, exit status 2.
    ``hint`` is added to a "no such file" message."""
    from sedmag.core.inputs import InputError, check_input

    try:
        check_input(path, option)
    except InputError as exc:
        extra = hint if hint and str(exc).endswith("no such file") else ""
        raise click.UsageError(f"{exc}{extra}") from None


def prepare_outputs(outputs: list[Output], inputs: dict[str, str | None]) -> None:
    """Check a command's outputs before any work; finish or undo interrupted writes."""
    try:
        check_outputs(outputs, inputs=inputs)
    except OutputError as exc:  # a command-line mistake: exit status 2
        raise click.UsageError(str(exc)) from None
    for text in recover_stale(output_directories(o.path for o in outputs)):
        note(text)


def parse_region(text: str) -> tuple[tuple[float, float], ...]:
    """``--region 'X,Y X,Y ...'`` as polygon vertices, m."""
    try:
        points = tuple((float(x), float(y)) for x, y in
                       (pair.split(",") for pair in text.split()))
    except ValueError:
        raise click.UsageError(f"--region {text!r}: expected vertices 'X,Y X,Y X,Y ...' "
                               f"in metres") from None
    if len(points) < 3:
        raise click.UsageError(f"--region {text!r}: a polygon needs at least 3 vertices")
    if not all(abs(c) <= MAX_COORDINATE_M for p in points for c in p):
        raise click.UsageError(f"--region {text!r}: coordinates must be finite and within "
                               f"+-{MAX_COORDINATE_M:g} m")
    return points


def parse_options(pairs: tuple[str, ...]) -> dict[str, Any]:
    """``-o KEY=VALUE`` pairs: VALUE is read as JSON (numbers, true/false, null), else
    kept as a string; dashes in KEY become underscores; a key given twice is refused."""
    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, raw = pair.partition("=")
        if not sep or not key:
            raise click.UsageError(f"--option {pair!r}: expected KEY=VALUE")
        key = key.replace("-", "_")
        if key in out:
            raise click.UsageError(f"--option {key}: given twice")
        try:
            out[key] = json.loads(raw)
        except (json.JSONDecodeError, RecursionError):
            out[key] = raw
        except ValueError:  # an integer of more than 4300 digits
            raise click.UsageError(f"--option {key}: a number of {len(raw)} digits is out of "
                                   f"range") from None
    return out


def given(name: str) -> bool:
    """Whether option ``name`` was given on the command line (not defaulted)."""
    source = click.get_current_context().get_parameter_source(name)
    return source not in (None, ParameterSource.DEFAULT)


def refuse_conflicts(deployment: str | None, density: float | None) -> None:
    """Options that contradict each other are refused, not silently overridden."""
    if density is not None and given("sensors"):
        raise click.UsageError("give --sensors or --density, not both")
    if deployment is not None:
        for name in ("sensors", "density", "layout"):
            if given(name):
                raise click.UsageError(f"--{name} has no effect with --deployment (the file "
                                       f"fixes the sensors); give one or the other")


def check_sweep_options(planners_: tuple[str, ...], sensor_counts: tuple[int, ...],
                        seeds: int, first_seed: int, workers: int, *,
                        points: int | None = None) -> int:
    """Validate a sweep's grid before any mission runs; the worker count to use.

    Planner names, sensor counts (through :class:`~sedmag.core.config.Scenario`'s
    limits), seeds, and the total size (:func:`~sedmag.study.executors.check_sweep_size`,
    over ``points`` grid points per planner and seed, default the sensor counts); the
    worker count is capped at the available cores, with a :class:`Note` (printed on
    success) when it is.
    """
    from sedmag.study.executors import check_sweep_size, worker_count
    from sedmag.study.tasks import MAX_MISSIONS, MAX_SEED

    if seeds < 1:
        raise click.UsageError(f"--seeds {seeds}: must be >= 1")
    if seeds > MAX_MISSIONS:
        raise click.UsageError(f"--seeds {seeds}: too many; a sweep has at most "
                               f"{MAX_MISSIONS} missions (sedmag.study.MAX_MISSIONS)")
    if first_seed > MAX_SEED - seeds + 1:
        raise click.UsageError(f"--first-seed {first_seed}: too large: the last seed, "
                               f"first-seed + seeds - 1, must be at most {MAX_SEED} (2**63 - "
                               f"1; rows store seeds as 64-bit integers)")
    if workers < 1:
        raise click.UsageError(f"--workers {workers}: must be >= 1")
    for name in planners_:
        get_planner(name)
    for n in sensor_counts:
        if n < 1:
            raise click.UsageError(f"--sensors {n}: must be >= 1")
        Scenario(sensors=n)
    total = len(planners_) * (len(sensor_counts) if points is None else points) * seeds
    check_sweep_size(total)
    count, text = worker_count(workers, total)
    if text:
        note(text)
    return count
