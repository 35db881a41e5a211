"""Command line: ``sedmag run`` (one mission), ``sedmag planners`` (SPEC section 7), and
``sedmag sweep`` / ``sedmag reproduce`` (from :mod:`sedmag.study.commands`).

Built on click. The error contract: a user mistake (bad option, unreadable or malformed
file, impossible scenario, unwritable output) ends with exactly one line on stderr,
``sedmag: error: ...`` naming the input at fault, and exit status 1 (2 for a malformed
command line); no traceback, and no output file (outputs are all-or-nothing, even across
a crash: :mod:`sedmag.outputs`). Ctrl-C prints ``sedmag: aborted`` and exits 130; a
second Ctrl-C exits at once (SIGTERM likewise, status 143). A bug (an exception that is
not a user mistake) also ends in one line, ``sedmag: error: internal error: ...``, exit
70; set ``SEDMAG_TRACEBACK=1`` to see its traceback.
"""

from __future__ import annotations

import json
import math
import os
import signal
import sys
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType
from typing import Any

import click
from click.core import ParameterSource

from sedmag.cli_faults import fault_fields, fault_options
from sedmag.core.config import (
    ENERGY_MODELS,
    LAYOUTS,
    MAX_COORDINATE_M,
    DroneConfig,
    LocalizationConfig,
    RadioConfig,
    RotaryWing,
    Scenario,
)
from sedmag.core.errors import OutputError, SedmagError, stop_signal_cause
from sedmag.field.shipped import SHIPPED_DEPLOYMENTS, resolve_deployment
from sedmag.outputs import Output, check_outputs, recover_stale, write_outputs
from sedmag.planners import get_planner, planner_names
from sedmag.world.results import MissionResult

__all__ = ["cli", "main"]

#: Name endings accepted for figures (matplotlib renders the format from the name).
FIGURE_SUFFIXES = (".png",)


def _check_writable(path: str | None, option: str) -> None:
    """Refuse one output path that cannot be written (a usage error, exit status 2)."""
    if path is not None:
        _prepare_outputs([Output(option, path, lambda: b"")], {})


def _prepare_outputs(outputs: list[Output], inputs: dict[str, str | None]) -> None:
    """Check a command's outputs before any work; finish or undo interrupted writes."""
    try:
        check_outputs(outputs, inputs=inputs)
    except OutputError as exc:  # a command-line mistake: exit status 2
        raise click.UsageError(str(exc)) from None
    for note in recover_stale({os.path.dirname(os.path.abspath(o.path)) for o in outputs}):
        _note(note)


class Note(UserWarning):
    """An informational line, ``sedmag: note: ...``; like warnings it is printed when the
    command succeeds, so a failing command still prints its error line alone."""


def _note(text: str) -> None:
    warnings.warn(text, Note, stacklevel=2)


def _parse_region(text: str) -> tuple[tuple[float, float], ...]:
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


def _parse_options(pairs: tuple[str, ...]) -> dict[str, Any]:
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
    return out


def _given(name: str) -> bool:
    """Whether option ``name`` was given on the command line (not defaulted)."""
    source = click.get_current_context().get_parameter_source(name)
    return source not in (None, ParameterSource.DEFAULT)


def _refuse_conflicts(deployment: str | None, density: float | None) -> None:
    """Options that contradict each other are refused, not silently overridden."""
    if density is not None and _given("sensors"):
        raise click.UsageError("give --sensors or --density, not both")
    if deployment is not None:
        for name in ("sensors", "density", "layout"):
            if _given(name):
                raise click.UsageError(f"--{name} has no effect with --deployment (the file "
                                       f"fixes the sensors); give one or the other")


def _metrics_table(result: MissionResult) -> str:
    m = result.metrics()
    rows = [(k, v) for k, v in m.items()
            if k not in ("per_drone", "scenario", "planner_info", "faults")]
    rows += [(f"planner_info.{k}", v) for k, v in m["planner_info"].items()]
    rows += [(f"faults.{k}", m["faults"][k]) for k in (
        "dead_sensors", "sensors_remaining", "receptions_lost", "drones_failed",
        "drones_out_of_battery") if "faults" in m]
    width = max(len(k) for k, _ in rows)

    def fmt(v: Any) -> str:
        if isinstance(v, float):
            return f"{v:.6g}" if math.isfinite(v) else "n/a"
        return "n/a" if v is None else str(v)

    lines = [f"{k:<{width}}  {fmt(v)}" for k, v in rows]
    if len(result.per_drone) > 1:
        for i, d in enumerate(result.per_drone):
            lines.append(f"{'drone ' + str(i):<{width}}  path {d.path_length_m:.1f} m, "
                         f"{d.beacon_points} beacons, {d.energy_j:.2f} J, {d.latency_s:.1f} s")
    return "\n".join(lines)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="sedmag")
def cli() -> None:
    """Plan and simulate drone missions that localize ground IoT sensors."""


@cli.command()
def planners() -> None:
    """List the planner names, one a line."""
    for name in planner_names():
        click.echo(name)


#: Output options added for real-world use (issue 12): option name -> keyword of
#: :func:`sedmag.io.outputs.mission_outputs`.
_REAL_WORLD_OUTPUTS = {"--estimates-geojson": "estimates_geojson",
                       "--path-geojson": "path_geojson", "--wpl": "wpl",
                       "--qgc-plan": "qgc_plan", "--kml": "kml", "--html": "html"}


def _real_world_outputs(rw: dict[str, Any], origin: tuple[float, float] | None, drones: int,
                        result: Callable[[], MissionResult]) -> list[Output]:
    """The real-world files asked for (:mod:`sedmag.io.outputs`), one :class:`Output`
    per file (WPL and ``.plan`` are per drone), rendered after the mission."""
    from sedmag.field.frame import LocalFrame
    from sedmag.io.flight import per_drone_paths
    from sedmag.io.outputs import mission_outputs

    frame = None if origin is None else LocalFrame(*origin)

    def render(key: str, path: str, k: int) -> Callable[[], str | bytes]:
        return lambda: mission_outputs(result(), frame=frame, **{key: path})[k][1]

    out = []
    for option, key in _REAL_WORLD_OUTPUTS.items():
        if rw[key] is None:
            continue
        names = per_drone_paths(rw[key], drones) if key in ("wpl", "qgc_plan") else [rw[key]]
        out += [Output(option, name, render(key, rw[key], k)) for k, name in enumerate(names)]
    return out


def _real_world_options(command: Any) -> Any:
    """Geographic input, energy model and the extra outputs of ``sedmag run``."""
    options = [
        click.option("--region-geojson", type=click.Path(dir_okay=False), default=None,
                     help="Region as a GeoJSON polygon in WGS84; the local frame is "
                          "centred on its centroid."),
        click.option("--origin", "origin_text", default=None, metavar="LAT,LON",
                     help="WGS84 degrees of the local frame's (0, 0) (azimuthal "
                          "equidistant, x east, y north)."),
        click.option("--energy-model", type=click.Choice(ENERGY_MODELS), default="paper",
                     show_default=True, help="Energy model of energy_j (both are reported)."),
        click.option("--beacon-hover", "beacon_hover_s", type=float, default=None,
                     help="Hover time at each beacon, s (default: beacon airtime t_b)."),
        click.option("--acceleration", "accel_mps2", type=float, default=None,
                     help="Rotary-wing model: stop at every waypoint and accelerate at "
                          "this rate, m/s^2 (default: constant speed)."),
        click.option("--estimates-geojson", type=click.Path(), default=None,
                     help="Write the sensors' estimates as GeoJSON (WGS84)."),
        click.option("--path-geojson", type=click.Path(), default=None,
                     help="Write the flown path as GeoJSON LineStrings (WGS84)."),
        click.option("--wpl", type=click.Path(), default=None,
                     help="Write a MAVLink 'QGC WPL 110' waypoint file (one per drone)."),
        click.option("--qgc-plan", type=click.Path(), default=None,
                     help="Write a QGroundControl .plan file (one per drone)."),
        click.option("--kml", type=click.Path(), default=None,
                     help="Write KML for Google Earth."),
        click.option("--html", type=click.Path(), default=None,
                     help="Write the interactive mission viewer (one offline HTML page)."),
    ]
    for option in reversed(options):
        command = option(command)
    return command


_Vertices = tuple[tuple[float, float], ...]


def _real_world_setup(rw: dict[str, Any], deployment: str | None, region: _Vertices | None,
                      drones: int, region_given: bool
                      ) -> tuple[tuple[float, float] | None, _Vertices | None]:
    """Check the real-world options before the mission; returns (origin, region)."""
    from sedmag.field.frame import parse_origin, points_centroid
    from sedmag.field.geojson import read_points_geojson, read_region_geojson
    from sedmag.io.flight import per_drone_paths

    for option, key in _REAL_WORLD_OUTPUTS.items():
        if rw[key] is not None:
            names = per_drone_paths(rw[key], drones) if key in ("wpl", "qgc_plan") \
                else [rw[key]]
            for name in names:
                _check_writable(str(name), option)
    origin = None if rw["origin_text"] is None else parse_origin(rw["origin_text"])
    if rw["region_geojson"] is not None:
        if region_given:
            raise click.UsageError("give --region-geojson or --region / --region-size, "
                                   "not both")
        if not Path(rw["region_geojson"]).is_file():
            raise click.UsageError(f"--region-geojson {rw['region_geojson']}: no such file")
        georegion = read_region_geojson(rw["region_geojson"], origin=origin)
        origin, region = georegion.frame.origin, georegion.vertices
    if deployment is not None and deployment.lower().endswith((".geojson", ".json")) \
            and origin is None:
        origin = points_centroid(read_points_geojson(deployment)[1])
    needs_geo = [o for o, k in _REAL_WORLD_OUTPUTS.items() if rw[k] is not None and k != "html"]
    if needs_geo and origin is None:
        raise click.UsageError(f"{', '.join(needs_geo)} need geographic coordinates: give "
                               f"--origin LAT,LON or --region-geojson FILE")
    return origin, region


@cli.command()
@click.option("--planner", "planner_name", default="sedmag", show_default=True,
              help="Planner name (see `sedmag planners`).")
@click.option("--sensors", type=int, default=240, show_default=True,
              help="Number of sensors to place (ignored with --deployment).")
@click.option("--density", type=float, default=None,
              help="Sensors per m^2 instead of --sensors (e.g. 0.008 to 0.048).")
@click.option("--drones", type=int, default=1, show_default=True, help="Number of drones.")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="The one seed of every random draw (an integer >= 0).")
@click.option("--deployment", type=click.Path(dir_okay=False), default=None,
              help="Text/CSV file of 'id x y' rows (metres, '#' comments), or a shipped "
                   "deployment by name: intel-lab.")
@click.option("--layout", type=click.Choice(list(LAYOUTS)), default="grown",
              show_default=True, help="Generator for random fields.")
@click.option("--region-size", type=float, default=None,
              help="Side of the square region, m (default 100; for files: their bounding box).")
@click.option("--region", "region_text", default=None, metavar="'X,Y X,Y ...'",
              help="Region polygon vertices, m (instead of --region-size).")
@click.option("--sigma", "sigma_db", type=float, default=math.sqrt(3), show_default="sqrt(3)",
              help="Shadowing standard deviation, dB.")
@click.option("--altitude", "altitude_m", type=float, default=1.0, show_default=True,
              help="Drone altitude, m.")
@click.option("--reception", type=click.Choice(["measured", "disk"]), default="measured",
              show_default=True,
              help="Who hears a beacon: 'measured' RSS >= sensitivity, or the ideal 'disk'.")
@click.option("--min-beacons", type=int, default=3, show_default=True,
              help="Beacons a sensor needs before it localizes (3 or more).")
@click.option("-o", "--option", "planner_options", multiple=True, metavar="KEY=VALUE",
              help="Planner option, e.g. -o order_method=exact-dft (repeatable).")
@fault_options
@click.option("--json", "json_path", type=click.Path(), default=None,
              help="Write the metrics JSON here.")
@click.option("--trace", "trace_path", type=click.Path(), default=None,
              help="Write the waypoint trace CSV here.")
@click.option("--plot", "plot_path", type=click.Path(), default=None,
              help="Write a PNG plot of the mission here.")
@click.option("--quiet", is_flag=True,
              help="Do not print the metrics table or the progress bar.")
@_real_world_options
def run(planner_name: str, sensors: int, density: float | None, drones: int, seed: int,
        deployment: str | None, layout: str, region_size: float | None,
        region_text: str | None, sigma_db: float,
        altitude_m: float, reception: str, min_beacons: int,
        planner_options: tuple[str, ...],
        json_path: str | None, trace_path: str | None, plot_path: str | None,
        quiet: bool, beacon_loss: float, dead_sensors: float, drone_failure: str | None,
        battery_j: float | None, **real_world: Any) -> None:
    """Run one mission and report its metrics."""
    from sedmag.world.mission import run_mission

    if deployment is not None:
        found = Path(resolve_deployment(deployment))
        if not found.is_file():
            raise click.UsageError(f"--deployment {deployment}: " + (
                "not a regular file" if found.exists() else
                f"no such file or shipped deployment (shipped: "
                f"{', '.join(SHIPPED_DEPLOYMENTS)})"))
    _refuse_conflicts(deployment, density)
    faults = fault_fields(beacon_loss, dead_sensors, drone_failure, battery_j, drones)
    region = None if region_text is None else _parse_region(region_text)
    if region_size is not None:
        if region is not None:
            raise click.UsageError("give --region or --region-size, not both")
        if not 0 < region_size <= MAX_COORDINATE_M:
            raise click.UsageError(f"--region-size {region_size}: must be > 0 m and at most "
                                   f"{MAX_COORDINATE_M:g} m")
        region = ((0.0, 0.0), (region_size, 0.0), (region_size, region_size),
                  (0.0, region_size))
    origin, region = _real_world_setup(real_world, deployment, region, drones,
                                       region_text is not None or region_size is not None)
    result_box: list[MissionResult] = []

    def result() -> MissionResult:
        return result_box[0]

    outputs = [Output(option, path, render, suffixes) for option, path, render, suffixes in (
        ("--json", json_path, lambda: result().metrics_json(), ()),
        ("--trace", trace_path, lambda: result().trace_csv(), ()),
        ("--plot", plot_path, lambda: _render_plot(result()), FIGURE_SUFFIXES),
    ) if path is not None]
    outputs += _real_world_outputs(real_world, origin, drones, result)
    _prepare_outputs(outputs, {"--deployment": deployment})
    planner = get_planner(planner_name, **_parse_options(planner_options))
    scenario = Scenario(
        sensors=sensors, density_per_m2=density, region=region, layout=layout,
        deployment_file=deployment,
        drones=drones, radio=RadioConfig(sigma_db=sigma_db, reception=reception),
        drone=DroneConfig(altitude_m=altitude_m, energy_model=real_world["energy_model"],
                          beacon_hover_s=real_world["beacon_hover_s"],
                          rotary_wing=RotaryWing(accel_mps2=real_world["accel_mps2"])),
        localization=LocalizationConfig(min_beacons=min_beacons), origin=origin,
        **faults)
    with _mission_progress(enabled=not quiet and _stderr_is_terminal()) as progress:
        result_box.append(run_mission(scenario, planner, seed=seed, progress=progress))
    write_outputs(outputs)  # everything is rendered before any file is written
    if not quiet:
        click.echo(_metrics_table(result()))


#: Seconds before a mission's progress bar appears (short missions never show one).
PROGRESS_DELAY_S = 2.0


def _stderr_is_terminal() -> bool:
    return sys.stderr.isatty()


@contextmanager
def _mission_progress(*, enabled: bool) -> Iterator[Callable[[int, int], None] | None]:
    """A tqdm bar on stderr, sensors localized / total and elapsed time, fed by
    :func:`~sedmag.world.mission.run_mission`'s ``progress``; None when disabled."""
    if not enabled:
        yield None
        return
    from tqdm import tqdm

    with tqdm(total=0, unit="sensor", desc="localized", file=sys.stderr, leave=False,
              delay=PROGRESS_DELAY_S, dynamic_ncols=True) as bar:
        def update(localized: int, total: int) -> None:
            bar.update(localized - bar.n)
            if bar.total != total:  # known once the field is built
                bar.total = total
                if bar.format_dict["elapsed"] >= PROGRESS_DELAY_S:
                    bar.refresh()

        yield update


def check_sweep_options(planners_: tuple[str, ...], sensor_counts: tuple[int, ...],
                        seeds: int, first_seed: int, workers: int, *,
                        points: int | None = None) -> int:
    """Validate a sweep's grid before any mission runs; the worker count to use.

    Planner names, sensor counts (through :class:`~sedmag.core.config.Scenario`'s limits),
    seeds, and the total size (:func:`~sedmag.study.executors.check_sweep_size`, over
    ``points`` grid points per planner and seed, default the sensor counts); the worker
    count is capped at the available cores, with a :class:`Note` (printed on success)
    when it is.
    """
    from sedmag.study.executors import check_sweep_size, worker_count

    if seeds < 1:
        raise click.UsageError(f"--seeds {seeds}: must be >= 1")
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
    count, note = worker_count(workers, total)
    if note:
        _note(note)
    return count


def _png(draw: Any, figsize: tuple[float, float]) -> bytes:
    """Render ``draw(fig)`` off screen and return the PNG bytes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sedmag.plotting import figure_png

    fig = plt.figure(figsize=figsize, layout="constrained")
    draw(fig)
    png = figure_png(fig)
    plt.close(fig)
    return png


def _render_plot(result: MissionResult) -> bytes:
    from sedmag.plotting import plot_mission

    return _png(lambda fig: plot_mission(result, fig.add_subplot()), (8, 8))


def _add_study_commands() -> None:
    """``sedmag reproduce`` and ``sedmag sweep`` live in :mod:`sedmag.study.commands`."""
    from sedmag.study.commands import reproduce, sweep

    cli.add_command(reproduce)
    cli.add_command(sweep)


_add_study_commands()


class Interrupted(BaseException):
    """Raised by the first Ctrl-C (SIGINT) or SIGTERM. Not a ``KeyboardInterrupt``, so
    that click does not print its own blank line; cleanup code (``finally``, staging
    removal, the sweep's worker shutdown) runs as for any exception."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


#: Signals that stop a command cleanly (the exit status is 128 + the signal's number).
_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextmanager
def _sigint_policy() -> Iterator[None]:
    """First SIGINT or SIGTERM: raise :class:`Interrupted` (clean stop). A second one:
    exit at once (128 + its number), whatever the first one's cleanup is doing. The
    previous handlers are restored."""

    def exit_now(signum: int, frame: FrameType | None) -> None:
        os._exit(128 + signum)

    def stop(signum: int, frame: FrameType | None) -> None:
        for sig in _STOP_SIGNALS:
            signal.signal(sig, exit_now)
        raise Interrupted(signum)

    try:
        previous: list[Any] = [signal.signal(sig, stop) for sig in _STOP_SIGNALS]
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        for sig, handler in zip(_STOP_SIGNALS, previous, strict=True):
            signal.signal(sig, handler)


def _abort(stop: BaseException) -> None:
    """A stop signal ended the command: one line, exit 128 + the signal's number (130 for
    a Ctrl-C that arrived as a ``KeyboardInterrupt`` or click's ``Abort``)."""
    click.echo("sedmag: aborted", err=True)
    sys.exit(128 + stop.signum if isinstance(stop, Interrupted) else 130)


def _fail(message: str, code: int) -> None:
    click.echo(f"sedmag: error: {' '.join(message.split())}", err=True)
    sys.exit(code)


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the CLI under the error contract (see the module notes)."""
    caught: list[warnings.WarningMessage] = []
    try:
        with _sigint_policy(), warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("default")
            cli.main(args=argv, prog_name="sedmag", standalone_mode=False)
    except (Interrupted, KeyboardInterrupt, click.exceptions.Abort) as stop:
        _abort(stop)
    except click.ClickException as exc:
        _fail(exc.format_message(), exc.exit_code)
    except SedmagError as exc:
        _fail(str(exc), 1)
    except MemoryError:
        _fail("out of memory; use a smaller field, region or sweep", 1)
    except OSError as exc:
        where = f"cannot write {exc.filename}: " if exc.filename else ""
        _fail(f"{where}{exc.strerror or exc}", 1)
    except Exception as exc:
        cause = stop_signal_cause(exc)  # Ctrl-C inside compiled code (numba)
        if cause is not None:
            _abort(cause)
        if os.environ.get("SEDMAG_TRACEBACK"):
            raise
        _fail(f"internal error: {type(exc).__name__}: {exc} (please report it; "
              f"SEDMAG_TRACEBACK=1 shows the traceback)", 70)
    for w in _unique(caught):
        kind = "note" if issubclass(w.category, Note) else "warning"
        click.echo(f"sedmag: {kind}: {' '.join(str(w.message).split())}", err=True)


def _unique(caught: list[warnings.WarningMessage]) -> list[warnings.WarningMessage]:
    seen: set[str] = set()
    out = []
    for w in caught:
        if str(w.message) not in seen:
            seen.add(str(w.message))
            out.append(w)
    return out


if __name__ == "__main__":
    main()
