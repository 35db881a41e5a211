"""``sedmag run``: one mission, its metrics table and its output files.

The options shared with ``sweep`` come from :mod:`sedmag.cli.options`, the fault options
from :mod:`sedmag.cli.faults`; the real-world options (geographic input, energy model,
flight files, the viewer) are ``run``'s own. Every output is rendered after the mission
and written together, or none (:mod:`sedmag.io.commit`).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from sedmag.cli.config_file import config_options
from sedmag.cli.config_file import print_config as render_config
from sedmag.cli.faults import fault_fields, fault_options
from sedmag.cli.options import (
    FIGURE_SUFFIXES,
    check_input_file,
    check_writable,
    execution_options,
    note,
    parse_options,
    parse_region,
    prepare_outputs,
    refuse_conflicts,
    scenario_options,
)
from sedmag.cli.warmup import compiling_note
from sedmag.core.config import (
    ENERGY_MODELS,
    MAX_COORDINATE_M,
    DroneConfig,
    LocalizationConfig,
    RotaryWing,
    Scenario,
)
from sedmag.core.config import radio_preset as radio_preset_config
from sedmag.field.shipped import SHIPPED_DEPLOYMENTS, resolve_deployment
from sedmag.io.commit import Output, write_outputs
from sedmag.io.flight import DEFAULT_MAX_ITEMS
from sedmag.planners import get_planner

if TYPE_CHECKING:
    from sedmag.world.results import MissionResult

__all__ = ["run"]


#: Output options added for real-world use (issue 12): option name -> keyword of
#: :func:`sedmag.io.mission_files.mission_outputs`.
_REAL_WORLD_OUTPUTS = {"--estimates-geojson": "estimates_geojson",
                       "--path-geojson": "path_geojson", "--wpl": "wpl",
                       "--qgc-plan": "qgc_plan", "--kml": "kml", "--html": "html"}


def _real_world_outputs(rw: dict[str, Any], origin: tuple[float, float] | None,
                        result: MissionResult) -> list[Output]:
    """The real-world files asked for (:mod:`sedmag.io.mission_files`), one :class:`Output`
    per file (WPL and ``.plan``: per drone and leg), rendered once, after the mission."""
    from sedmag.field.frame import LocalFrame
    from sedmag.io.mission_files import mission_outputs

    frame = None if origin is None else LocalFrame(*origin)
    out = []
    for option, key in _REAL_WORLD_OUTPUTS.items():
        if rw[key] is not None:
            files = mission_outputs(result, frame=frame, max_items=rw["max_items"],
                                    beacon_as_loiter=rw["beacon_as_loiter"],
                                    **{key: rw[key]})
            out += [Output(option, str(name), _constant(content)) for name, content in files]
            if key in ("wpl", "qgc_plan") and len(files) > result.drones:
                note(f"{option}: {len(files)} files for {result.drones} drone(s): a "
                     f"mission over {rw['max_items']} items (--max-items) is split into "
                     f"legs, NAME.leg2{Path(rw[key]).suffix}, ... (docs/real-world.md)")
    if len(out) > len({o.path for o in out}):
        raise click.UsageError("two flight files of this mission would have one name; "
                               "give the outputs names that differ")
    return out


def _check_basemap(origin: tuple[float, float] | None, plot_path: str | None) -> None:
    """``--basemap`` needs a plot, a geographic frame and contextily: refused before any
    work otherwise."""
    import importlib.util

    if plot_path is None:
        raise click.UsageError("--basemap draws under --plot: give --plot FILE.png")
    if origin is None:
        raise click.UsageError("--basemap needs geographic coordinates: give --origin "
                               "LAT,LON or --region-geojson FILE")
    if importlib.util.find_spec("contextily") is None:
        raise click.UsageError("--basemap needs contextily: pip install contextily (and a "
                               "network to fetch the tiles)")


#: The geofence margin of a geographic mission unless told otherwise, m: a few metres of
#: room beyond the region, as a pilot would draw the fence around a field.
GEO_FENCE_MARGIN_M = 5.0


def _fence_margin(rw: dict[str, Any], origin: tuple[float, float] | None) -> float | None:
    """``--fence-margin``, ``--no-fence``, or the default (5 m with a geographic frame)."""
    if rw["no_fence"]:
        if rw["fence_margin_m"] is not None:
            raise click.UsageError("give --fence-margin or --no-fence, not both")
        return None
    if rw["fence_margin_m"] is not None:
        return float(rw["fence_margin_m"])
    return GEO_FENCE_MARGIN_M if origin is not None else None


def _constant(content: str | bytes) -> Callable[[], str | bytes]:
    return lambda: content


def _planned_outputs(rw: dict[str, Any], drones: int) -> list[Output]:
    """The real-world files' names known before the mission (the first leg of each
    drone's flight files), for the checks before any work; never written as they are."""
    from sedmag.io.flight import per_drone_paths

    out = []
    for option, key in _REAL_WORLD_OUTPUTS.items():
        if rw[key] is not None:
            names = per_drone_paths(rw[key], drones) if key in ("wpl", "qgc_plan") \
                else [rw[key]]
            out += [Output(option, str(name), lambda: b"") for name in names]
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
        click.option("--fence-margin", "fence_margin_m", type=float, default=None,
                     metavar="M", help="Keep every move inside the region grown by M m "
                     "(the flight files' geofence). Default: 5 m for a mission with a "
                     "geographic frame, none (the paper's open sky) otherwise."),
        click.option("--basemap", "basemap", is_flag=True,
                     help="Draw web map tiles under a geographic --plot (needs contextily "
                          "and a network)."),
        click.option("--no-fence", "no_fence", is_flag=True,
                     help="No geofence, even for a geographic mission."),
        click.option("--max-items", "max_items", type=click.IntRange(min=2),
                     default=DEFAULT_MAX_ITEMS, show_default=True,
                     help="Most mission items per WPL / .plan file; a longer mission is "
                          "split into legs NAME.leg2.EXT, ... (docs/real-world.md)."),
        click.option("--beacon-as-loiter", "beacon_as_loiter", is_flag=True,
                     help="Write each beacon as its own loiter item, not as the hold time "
                          "of its waypoint (twice the items)."),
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

    for planned in _planned_outputs(rw, drones):
        check_writable(str(planned.path), planned.option)
    origin = None if rw["origin_text"] is None else parse_origin(rw["origin_text"])
    if rw["region_geojson"] is not None:
        if region_given:
            raise click.UsageError("give --region-geojson or --region / --region-size, "
                                   "not both")
        check_input_file(rw["region_geojson"], "--region-geojson")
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


@click.command()
@click.option("--planner", "planner_name", default="sedmag", show_default=True,
              help="Planner name (see `sedmag planners`) or import reference MODULE:CLASS.")
@scenario_options("sensors", "density", "drones")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="The one seed of every random draw (an integer >= 0).")
@scenario_options("deployment", "layout", "region_size", "region_text", "sigma_db",
                  "altitude_m", "radio_preset", "tx_power_dbm", "sensitivity_dbm",
                  "exponent", "speed_mps", "gnss_sigma_m", "channel", "a2g_environment",
                  "reception", "min_beacons", "fix_test", "planner_options", "oracle")
@fault_options
@click.option("--json", "json_path", type=click.Path(), default=None,
              help="Write the metrics JSON here.")
@click.option("--trace", "trace_path", type=click.Path(), default=None,
              help="Write the waypoint trace CSV here.")
@click.option("--plot", "plot_path", type=click.Path(), default=None,
              help="Write a PNG plot of the mission here.")
@execution_options("quiet")
@_real_world_options
@config_options
def run(planner_name: str, sensors: int, density: float | None, drones: int, seed: int,
        deployment: str | None, layout: str, region_size: float | None,
        region_text: str | None, sigma_db: float,
        altitude_m: float, radio_preset: str, tx_power_dbm: float | None,
        sensitivity_dbm: float | None, exponent: float | None, speed_mps: float,
        gnss_sigma_m: float, channel: str, a2g_environment: str,
        reception: str, min_beacons: int, fix_test: str,
        planner_options: tuple[str, ...], oracle: bool,
        json_path: str | None, trace_path: str | None, plot_path: str | None,
        quiet: bool, beacon_loss: float, dead_sensors: float, drone_failure: tuple[str, ...],
        battery_j: float | None, config_path: str | None, print_config: bool,
        **real_world: Any) -> None:
    """Run one mission and report its metrics."""
    if print_config:
        ctx = click.get_current_context()
        unused = ("sensors", "density", "layout") if deployment is not None else ()
        click.echo(render_config(ctx, ctx.params, without=unused), nl=False)
        return
    from sedmag.world.mission import run_mission  # loads the compiled kernels: on first use

    if deployment is not None:
        check_input_file(resolve_deployment(deployment), "--deployment",
                         f" or shipped deployment (shipped: {', '.join(SHIPPED_DEPLOYMENTS)})")
    refuse_conflicts(deployment, density)
    faults = fault_fields(beacon_loss, dead_sensors, drone_failure, battery_j, drones)
    region = None if region_text is None else parse_region(region_text)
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
    if real_world["basemap"]:
        _check_basemap(origin, plot_path)
    result_box: list[MissionResult] = []

    def result() -> MissionResult:
        return result_box[0]

    outputs = [Output(option, path, render, suffixes) for option, path, render, suffixes in (
        ("--json", json_path, lambda: result().metrics_json(), ()),
        ("--trace", trace_path, lambda: result().trace_csv(), ()),
        ("--plot", plot_path, lambda: _render_plot(result(), real_world["basemap"]),
         FIGURE_SUFFIXES),
    ) if path is not None]
    inputs = {"--deployment": None if deployment is None else resolve_deployment(deployment),
              "--region-geojson": real_world["region_geojson"], "--config": config_path}
    planned = _planned_outputs(real_world, drones)
    prepare_outputs(outputs + planned, inputs)
    planner = get_planner(planner_name, **parse_options(planner_options))
    scenario = Scenario(
        sensors=sensors, density_per_m2=density, region=region, layout=layout,
        deployment_file=deployment,
        drones=drones,
        radio=radio_preset_config(radio_preset, tx_power_dbm=tx_power_dbm,
                                  sensitivity_dbm=sensitivity_dbm, exponent=exponent,
                                  sigma_db=sigma_db, reception=reception,
                                  channel=channel, a2g_environment=a2g_environment),
        drone=DroneConfig(altitude_m=altitude_m, speed_mps=speed_mps,
                          gnss_sigma_m=gnss_sigma_m,
                          energy_model=real_world["energy_model"],
                          beacon_hover_s=real_world["beacon_hover_s"],
                          rotary_wing=RotaryWing(accel_mps2=real_world["accel_mps2"])),
        localization=LocalizationConfig(min_beacons=min_beacons, fix_test=fix_test),
        origin=origin,
        fence_margin_m=_fence_margin(real_world, origin), oracle=oracle, **faults)
    if not quiet and _stderr_is_terminal():  # as the progress bar: stderr's one-line
        compiling_note()                      # contract for scripts stays whole
    with _mission_progress(enabled=not quiet and _stderr_is_terminal()) as progress:
        result_box.append(run_mission(scenario, planner, seed=seed, progress=progress))
    late = _real_world_outputs(real_world, origin, result())
    known = {o.path for o in outputs + planned}
    prepare_outputs([o for o in late if o.path not in known], inputs)  # the extra legs
    write_outputs(outputs + late)  # everything is rendered before any file is written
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


MAX_CELL_CHARS = 100  # a table cell longer than this is summarized


def _metrics_table(result: MissionResult) -> str:
    from sedmag.io.plots import format_energy
    m = result.metrics()
    rows = [(k, v) for k, v in m.items()
            if k not in ("per_drone", "scenario", "planner_info", "faults")]
    rows += [(f"scenario.{k}", m["scenario"][k]) for k in ("sensor_range_m", "altitude_m")]
    rows += [(f"planner_info.{k}", v) for k, v in m["planner_info"].items()]
    rows += [(f"faults.{k}", m["faults"][k]) for k in (
        "dead_sensors", "sensors_remaining", "receptions_lost", "drones_failed",
        "drones_out_of_battery") if "faults" in m]
    width = max(len(k) for k, _ in rows)

    def fmt(v: Any) -> str:
        if isinstance(v, float):
            return f"{v:.6g}" if math.isfinite(v) else "n/a"
        text = "n/a" if v is None else str(v)
        if isinstance(v, (list, dict)) and len(text) > MAX_CELL_CHARS:
            # A per-drone list would fill the screen; the JSON keeps all of it.
            kind = "entries" if isinstance(v, list) else "keys"
            return f"{len(v)} {kind} (in full in --json)"
        return text

    lines = [f"{k:<{width}}  {fmt(v)}" for k, v in rows]
    if len(result.per_drone) > 1:
        for i, d in enumerate(result.per_drone):
            lines.append(f"{'drone ' + str(i):<{width}}  path {d.path_length_m:.1f} m, "
                         f"{d.beacon_points} beacons, {format_energy(d.energy_j)}, "
                         f"{d.latency_s:.1f} s")
    return "\n".join(lines)


def _png(draw: Any, figsize: tuple[float, float]) -> bytes:
    """Render ``draw(fig)`` off screen and return the PNG bytes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sedmag.io.plots import figure_png

    fig = plt.figure(figsize=figsize, layout="constrained")
    draw(fig)
    png = figure_png(fig)
    plt.close(fig)
    return png


def _render_plot(result: MissionResult, basemap: bool = False) -> bytes:
    from sedmag.io.plots import plot_mission

    return _png(lambda fig: plot_mission(result, fig.add_subplot(), basemap=basemap), (8, 8))
