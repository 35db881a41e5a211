"""Command line: ``sedmag run`` (one mission), ``sedmag planners`` (SPEC section 7), and
``sedmag sweep`` / ``sedmag reproduce`` (from :mod:`sedmag.study.commands`).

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
from sedmag.errors import SedmagError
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
              help="Text/CSV file of 'id x y' rows (metres, '#' comments).")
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
def run(planner_name: str, sensors: int, density: float | None, drones: int, seed: int,
        deployment: str | None, layout: str, region_size: float | None,
        region_text: str | None, sigma_db: float,
        altitude_m: float, min_beacons: int, planner_options: tuple[str, ...],
        json_path: str | None, trace_path: str | None, plot_path: str | None,
        quiet: bool) -> None:
    """Run one mission and report its metrics."""
    from sedmag.simulator import run_mission

    for path, option in ((json_path, "--json"), (trace_path, "--trace"), (plot_path, "--plot")):
        _check_writable(path, option)
    if deployment is not None and not Path(deployment).is_file():
        raise click.UsageError(f"--deployment {deployment}: no such file")
    region = None if region_text is None else _parse_region(region_text)
    if region_size is not None:
        if region is not None:
            raise click.UsageError("give --region or --region-size, not both")
        if not region_size > 0:
            raise click.UsageError(f"--region-size {region_size}: must be > 0 m")
        region = ((0.0, 0.0), (region_size, 0.0), (region_size, region_size),
                  (0.0, region_size))
    planner = get_planner(planner_name, **_parse_options(planner_options))
    scenario = Scenario(
        sensors=sensors, density_per_m2=density, region=region, layout=layout,
        deployment_file=deployment,
        drones=drones, radio=RadioConfig(sigma_db=sigma_db),
        drone=DroneConfig(altitude_m=altitude_m),
        localization=LocalizationConfig(min_beacons=min_beacons))
    result = run_mission(scenario, planner, seed=seed)
    outputs: list[tuple[str | Path, str | bytes]] = []  # everything is rendered before any write
    if json_path is not None:
        outputs.append((json_path, result.metrics_json()))
    if trace_path is not None:
        outputs.append((trace_path, result.trace_csv()))
    if plot_path is not None:
        outputs.append((plot_path, _render_plot(result)))
    write_files(outputs)
    if not quiet:
        click.echo(_metrics_table(result))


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
