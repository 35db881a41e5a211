"""Command line: ``sedmag run`` (one mission) and ``sedmag planners`` (SPEC section 7).

Built on click. A user mistake (bad option, unreadable or malformed file, impossible
scenario, unwritable output) ends with one line on stderr, ``sedmag: error: ...``, and
exit status 1 (2 for a malformed command line); no traceback, and no output file is
written unless the whole mission succeeded (files are written to a temporary name, then
renamed).
"""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path
from typing import Any

import click

from sedmag.config import DroneConfig, LocalizationConfig, RadioConfig, Scenario
from sedmag.energy import ENERGY_MODELS, RotaryWing
from sedmag.errors import SedmagError
from sedmag.io.shipped import SHIPPED_DEPLOYMENTS, resolve_deployment
from sedmag.planners import get_planner, planner_names
from sedmag.results import MissionResult, write_files

__all__ = ["cli", "main"]


def _check_writable(path: str | None, option: str) -> None:
    if path is None:
        return
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise click.UsageError(f"{option} {path}: is a directory, expected a file name")
    if not parent.is_dir():
        raise click.UsageError(f"{option} {path}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise click.UsageError(f"{option} {path}: not writable")


def _parse_region(text: str) -> tuple[tuple[float, float], ...]:
    try:
        points = tuple((float(x), float(y)) for x, y in
                       (pair.split(",") for pair in text.split()))
    except ValueError:
        raise click.UsageError(f"--region {text!r}: expected vertices 'X,Y X,Y X,Y ...' "
                               f"in metres") from None
    if len(points) < 3:
        raise click.UsageError(f"--region {text!r}: a polygon needs at least 3 vertices")
    return points


def _parse_options(pairs: tuple[str, ...]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, raw = pair.partition("=")
        if not sep or not key:
            raise click.UsageError(f"--option {pair!r}: expected KEY=VALUE")
        try:
            out[key.replace("-", "_")] = json.loads(raw)
        except json.JSONDecodeError:
            out[key.replace("-", "_")] = raw
    return out


def _metrics_table(result: MissionResult) -> str:
    m = result.metrics()
    rows = [(k, v) for k, v in m.items() if k not in ("per_drone", "scenario", "planner_info")]
    rows += [(f"planner_info.{k}", v) for k, v in m["planner_info"].items()]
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
    from sedmag.io import geo
    from sedmag.io.flight import per_drone_paths

    for option, key in _REAL_WORLD_OUTPUTS.items():
        if rw[key] is not None:
            names = per_drone_paths(rw[key], drones) if key in ("wpl", "qgc_plan") \
                else [rw[key]]
            for name in names:
                _check_writable(str(name), option)
    origin = None if rw["origin_text"] is None else geo.parse_origin(rw["origin_text"])
    if rw["region_geojson"] is not None:
        if region_given:
            raise click.UsageError("give --region-geojson or --region / --region-size, "
                                   "not both")
        if not Path(rw["region_geojson"]).is_file():
            raise click.UsageError(f"--region-geojson {rw['region_geojson']}: no such file")
        georegion = geo.read_region_geojson(rw["region_geojson"], origin=origin)
        origin, region = georegion.frame.origin, georegion.vertices
    if deployment is not None and deployment.lower().endswith((".geojson", ".json")) \
            and origin is None:
        origin = geo.points_centroid(geo.read_points_geojson(deployment)[1])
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
@click.option("--seed", type=int, default=0, show_default=True,
              help="The one seed of every random draw.")
@click.option("--deployment", type=click.Path(dir_okay=False), default=None,
              help="Text/CSV file of 'id x y' rows (metres, '#' comments), or a shipped "
                   "deployment by name: intel-lab.")
@click.option("--layout", type=click.Choice(["grown", "uniform", "clustered"]), default="grown",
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
@click.option("--json", "json_path", type=click.Path(), default=None,
              help="Write the metrics JSON here.")
@click.option("--trace", "trace_path", type=click.Path(), default=None,
              help="Write the waypoint trace CSV here.")
@click.option("--plot", "plot_path", type=click.Path(), default=None,
              help="Write a PNG plot of the mission here.")
@click.option("--quiet", is_flag=True, help="Do not print the metrics table.")
@_real_world_options
def run(planner_name: str, sensors: int, density: float | None, drones: int, seed: int,
        deployment: str | None, layout: str, region_size: float | None,
        region_text: str | None, sigma_db: float,
        altitude_m: float, reception: str, min_beacons: int,
        planner_options: tuple[str, ...],
        json_path: str | None, trace_path: str | None, plot_path: str | None,
        quiet: bool, **real_world: Any) -> None:
    """Run one mission and report its metrics."""
    from sedmag.simulator import run_mission

    for path, option in ((json_path, "--json"), (trace_path, "--trace"), (plot_path, "--plot")):
        _check_writable(path, option)
    if deployment is not None and not Path(resolve_deployment(deployment)).is_file():
        raise click.UsageError(f"--deployment {deployment}: no such file or shipped "
                               f"deployment (shipped: {', '.join(SHIPPED_DEPLOYMENTS)})")
    region = None if region_text is None else _parse_region(region_text)
    if region_size is not None:
        if region is not None:
            raise click.UsageError("give --region or --region-size, not both")
        if not region_size > 0:
            raise click.UsageError(f"--region-size {region_size}: must be > 0 m")
        region = ((0.0, 0.0), (region_size, 0.0), (region_size, region_size),
                  (0.0, region_size))
    origin, region = _real_world_setup(real_world, deployment, region, drones,
                                       region_text is not None or region_size is not None)
    planner = get_planner(planner_name, **_parse_options(planner_options))
    scenario = Scenario(
        sensors=sensors, density_per_m2=density, region=region, layout=layout,
        deployment_file=deployment,
        drones=drones, radio=RadioConfig(sigma_db=sigma_db, reception=reception),
        drone=DroneConfig(altitude_m=altitude_m, energy_model=real_world["energy_model"],
                          beacon_hover_s=real_world["beacon_hover_s"],
                          rotary_wing=RotaryWing(accel_mps2=real_world["accel_mps2"])),
        localization=LocalizationConfig(min_beacons=min_beacons), origin=origin)
    result = run_mission(scenario, planner, seed=seed)
    outputs: list[tuple[str | Path, str | bytes]] = []  # everything is rendered before any write
    if json_path is not None:
        outputs.append((json_path, result.metrics_json()))
    if trace_path is not None:
        outputs.append((trace_path, result.trace_csv()))
    if plot_path is not None:
        outputs.append((plot_path, _render_plot(result)))
    from sedmag.io.geo import LocalFrame
    from sedmag.io.outputs import mission_outputs

    outputs += mission_outputs(result, frame=None if origin is None else LocalFrame(*origin),
                               **{k: real_world[k] for k in _REAL_WORLD_OUTPUTS.values()})
    write_files(outputs)
    if not quiet:
        click.echo(_metrics_table(result))


@cli.command()
@click.option("--planner", "planners_", multiple=True, default=("sedmag",), show_default=True,
              help="Planner name (repeatable).")
@click.option("--sensors", "sensor_counts", multiple=True, type=int,
              default=(80, 160, 240, 320, 400, 480), show_default=True,
              help="Sensor count (repeatable).")
@click.option("--seeds", type=int, default=20, show_default=True,
              help="Missions per point: seeds first-seed .. first-seed + seeds - 1.")
@click.option("--first-seed", type=int, default=0, show_default=True)
@click.option("--drones", type=int, default=1, show_default=True, help="Drones per mission.")
@click.option("--workers", type=int, default=2, show_default=True, help="Worker processes.")
@click.option("--sigma", "sigma_db", type=float, default=math.sqrt(3), show_default="sqrt(3)")
@click.option("--altitude", "altitude_m", type=float, default=1.0, show_default=True)
@click.option("--reception", type=click.Choice(["measured", "disk"]), default="measured",
              show_default=True,
              help="Who hears a beacon: 'measured' RSS >= sensitivity, or the ideal 'disk'.")
@click.option("--layout", type=click.Choice(["grown", "uniform", "clustered"]), default="grown",
              show_default=True)
@click.option("--rows", "rows_path", type=click.Path(), default=None,
              help="Write every mission's metrics here as JSON lines.")
@click.option("--figure", "figure_path", type=click.Path(), default=None,
              help="Write the paper-style figures (metrics against density) as PNG here.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def sweep(planners_: tuple[str, ...], sensor_counts: tuple[int, ...], seeds: int,
          first_seed: int, drones: int, workers: int, sigma_db: float, altitude_m: float,
          reception: str, layout: str, rows_path: str | None, figure_path: str | None,
          quiet: bool) -> None:
    """Monte Carlo sweep over planners x sensor counts x seeds; prints a markdown table
    of means with 95 % confidence half-widths."""
    from sedmag.experiments import markdown_table, run_sweep, summarize, sweep_tasks

    _check_writable(rows_path, "--rows")
    _check_writable(figure_path, "--figure")
    if seeds < 1 or workers < 1:
        raise click.UsageError("--seeds and --workers must be >= 1")
    for name in planners_:
        get_planner(name)
    for n in sensor_counts:
        if n < 1:
            raise click.UsageError(f"--sensors {n}: must be >= 1")
    base = Scenario(layout=layout, drones=drones,
                    radio=RadioConfig(sigma_db=sigma_db, reception=reception),
                    drone=DroneConfig(altitude_m=altitude_m))
    tasks = sweep_tasks(planners_, sensor_counts, range(first_seed, first_seed + seeds),
                        scenario=base)
    rows = run_sweep(tasks, workers=workers, progress=not quiet)
    summary = summarize(rows)
    outputs: list[tuple[str | Path, str | bytes]] = []
    if rows_path is not None:
        outputs.append((rows_path, "".join(json.dumps(r) + "\n" for r in rows)))
    if figure_path is not None:
        outputs.append((figure_path, _render_sweep(summary, list(planners_))))
    write_files(outputs)
    click.echo(markdown_table(summary))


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


def _render_sweep(summary: list[dict[str, Any]], planners: list[str]) -> bytes:
    from sedmag.plotting import plot_sweep

    return _png(lambda fig: plot_sweep(summary, axes=fig.subplots(2, 2).ravel(),
                                       planners=planners), (12, 8.4))


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the CLI, turning user mistakes into one line on stderr."""
    try:
        cli.main(args=argv, prog_name="sedmag", standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("sedmag: aborted", err=True)
        sys.exit(130)
    except click.ClickException as exc:
        click.echo(f"sedmag: error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code)
    except SedmagError as exc:
        click.echo(f"sedmag: error: {exc}", err=True)
        sys.exit(1)
    except OSError as exc:
        where = f"cannot write {exc.filename}: " if exc.filename else ""
        click.echo(f"sedmag: error: {where}{exc.strerror or exc}", err=True)
        sys.exit(1)


if __name__ == "__main__":
    main()
