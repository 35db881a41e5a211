"""The study commands of the CLI: ``sedmag reproduce`` and ``sedmag sweep``.

Both build a :class:`~sedmag.study.files.Study` (from a file, or from ``sweep``'s
options) and run it with :func:`~sedmag.study.runner.run_study`: one code path.
"""

from __future__ import annotations

import math
import shlex
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

import click

from sedmag.cli_faults import fault_options, fault_scenario_keys
from sedmag.core.config import LAYOUTS
from sedmag.core.errors import ConfigError
from sedmag.study.executors import Interrupted

__all__ = ["reproduce", "sweep"]

#: The paper's sensor counts, the sweep's default grid.
DEFAULT_SENSORS = (80, 160, 240, 320, 400, 480)

_SWEEP_METRICS = ("failure_ratio", "rmse_m", "crlb_rmse_m", "beacons_per_sensor",
                  "beacon_points", "path_length_m", "energy_j", "latency_s")
_HEADERS = {"failure_ratio": "failure (%)", "rmse_m": "RMSE (m)", "crlb_rmse_m": "CRLB (m)",
            "beacons_per_sensor": "beacons/sensor", "beacon_points": "beacon points",
            "path_length_m": "path (m)", "energy_j": "energy (J)", "latency_s": "latency (s)"}


def _interrupted(exc: Interrupted, *, resumable: bool = True) -> NoReturn:
    message = str(exc) if resumable else "aborted"  # a temporary store: nothing to resume
    click.echo(f"sedmag: {message}", err=True)
    sys.exit(130)


@click.command()
@click.argument("study_name", metavar="STUDY", required=False)
@click.option("--list", "list_", is_flag=True, help="List the shipped studies and exit.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Directory of the report and the results store (default: ./STUDY).")
@click.option("--workers", type=int, default=2, show_default=True,
              help="Local worker processes (capped at the machine's cores), or the size "
                   "of a --scheduler local cluster.")
@click.option("--scheduler", default=None, metavar="ADDRESS|local",
              help="Run on Dask: a scheduler address (tcp://host:8786) or 'local' for a "
                   "LocalCluster.")
@click.option("--restart", is_flag=True,
              help="Discard a store made from another definition of the study.")
@click.option("--format", "formats", multiple=True, type=click.Choice(["pdf", "svg"]),
              help="Also write every figure in this format (repeatable).")
@click.option("--report-only", is_flag=True, help="Redraw the report from the store, "
              "running no missions (also while a run is appending to it).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def reproduce(study_name: str | None, list_: bool, out_dir: str | None, workers: int,
              scheduler: str | None, restart: bool, formats: tuple[str, ...],
              report_only: bool, quiet: bool) -> None:
    """Run a study (a shipped name or a .toml file) into a resumable store under
    --out and write --out/report.md; rerun the same command to resume."""
    from sedmag.study.files import load_study, study_names
    from sedmag.study.report import build_report
    from sedmag.study.runner import run_study
    from sedmag.study.store import provenance, read_rows

    if list_:
        for name in study_names():
            click.echo(f"{name}\t{load_study(name).title}")
        return
    if study_name is None:
        raise click.UsageError("give a STUDY (see sedmag reproduce --list)")
    if workers < 1:
        raise click.UsageError(f"--workers {workers}: must be >= 1")
    study = load_study(study_name)
    out = Path(out_dir or study.name)
    command = "sedmag reproduce " + shlex.join([study_name, "--out", str(out)]
                                               + (["--scheduler", scheduler] if scheduler
                                                  else []))
    rate = ""
    if report_only:
        rows = read_rows(out / "store", study.definition())  # works while a run appends
        total = len(study.tasks())
    else:
        try:
            summary = run_study(study, out / "store", workers=workers, scheduler=scheduler,
                                restart=restart, progress=not quiet)
        except Interrupted as exc:
            _interrupted(exc)
        rows, total = summary.rows, summary.total
        if summary.ran:
            rate = (f"this run: {summary.ran} missions in {summary.seconds:.1f} s on "
                    f"{summary.executor} ({summary.missions_per_second:.2f} missions/s)")
    report = build_report(study, rows, out, total=total, provenance=provenance(),
                          command=command, formats=formats, rate=rate)
    click.echo(f"{report} ({len(rows)} of {total} missions; store {out / 'store'})")
    if rate:
        click.echo(rate)


def _planner_spec(spec: str, common: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """``NAME`` or ``NAME:KEY=VALUE,KEY=VALUE`` -> (name, options)."""
    from sedmag.cli import _parse_options

    name, _, rest = spec.partition(":")
    pairs = tuple(p for p in rest.split(",") if p) if rest else ()
    return name, {**common, **_parse_options(pairs)}


def _sweep_study(planners: tuple[str, ...], options: dict[str, Any],
                 scenario: dict[str, Any], grid: dict[str, list[Any]], seeds: int,
                 first_seed: int) -> Any:
    from sedmag.study.files import parse_study

    series = []
    for spec in planners:
        name, opts = _planner_spec(spec, options)
        series.append({"label": spec, "planner": name, "options": opts})
    data = {"study": {"name": "sweep", "title": "sedmag sweep", "seeds": seeds,
                      "first_seed": first_seed},
            "scenario": scenario, "grid": grid, "series": series}
    return parse_study(data, source="sweep", base_dir=str(Path.cwd()))


def _sweep_table(rows: list[dict[str, Any]], keys: list[str]) -> str:
    from sedmag.study.aggregate import group_rows, point_interval
    from sedmag.study.report import _cell

    head = ["series", *keys, "runs", *(_HEADERS[m] for m in _SWEEP_METRICS)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (series, *values), group in group_rows(rows, ["series", *keys]).items():
        cells = [series, *(f"{v:.4g}" if isinstance(v, float) else str(v) for v in values),
                 str(len(group))]
        cells += [_cell(point_interval(group, m), m) for m in _SWEEP_METRICS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _sweep_figure(rows: list[dict[str, Any]], labels: list[str], x: str, path: str) -> bytes:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sedmag.study.aggregate import Point, point_interval
    from sedmag.study.figures import plot_points

    fig, axes = plt.subplots(2, 2, figsize=(7.2, 5.4), layout="constrained")
    for ax, metric in zip(axes.ravel(), ("failure_ratio", "rmse_m", "beacons_per_sensor",
                                         "energy_j"), strict=True):
        points: dict[str, list[Point]] = {}
        for label in labels:
            groups: dict[float, list[dict[str, Any]]] = {}
            for r in rows:
                if r["series"] == label:
                    groups.setdefault(float(r[x]), []).append(r)
            points[label] = [Point(label, v, point_interval(g, metric),
                                   {r["seed"]: r[metric] for r in g})
                             for v, g in sorted(groups.items())]
        plot_points(points, x, metric, ax)
    buf = io.BytesIO()
    fig.savefig(buf, format=Path(path).suffix.lstrip(".").lower() or "png", dpi=200)
    plt.close(fig)
    return buf.getvalue()


@click.command()
@click.option("--planner", "planners_", multiple=True, default=("sedmag",), show_default=True,
              metavar="NAME[:KEY=VALUE,...]",
              help="Planner, optionally with its own options, e.g. sedmag:order_method="
                   "exact-dft (repeatable; the same planner twice compares two option "
                   "sets).")
@click.option("-o", "--option", "planner_options", multiple=True, metavar="KEY=VALUE",
              help="Planner option for every --planner (repeatable).")
@click.option("--sensors", "sensor_counts", multiple=True, type=int,
              help="Sensor count (repeatable; default 80 160 240 320 400 480).")
@click.option("--density", "densities", multiple=True, type=float,
              help="Sensors per m^2 instead of --sensors (repeatable).")
@click.option("--seeds", type=int, default=20, show_default=True,
              help="Missions per point: seeds first-seed .. first-seed + seeds - 1.")
@click.option("--first-seed", type=click.IntRange(min=0), default=0, show_default=True)
@click.option("--drones", "drone_counts", multiple=True, type=int,
              help="Drones per mission (repeatable; default 1).")
@click.option("--workers", type=int, default=2, show_default=True,
              help="Worker processes (capped at the machine's cores).")
@click.option("--scheduler", default=None, metavar="ADDRESS|local",
              help="Run on Dask (a scheduler address, or 'local').")
@click.option("--sigma", "sigmas", multiple=True, type=float,
              help="Shadowing standard deviation, dB (repeatable; default sqrt(3)).")
@click.option("--altitude", "altitude_m", type=float, default=1.0, show_default=True)
@click.option("--reception", type=click.Choice(["measured", "disk"]), default="measured",
              show_default=True,
              help="Who hears a beacon: 'measured' RSS >= sensitivity, or the ideal 'disk'.")
@click.option("--min-beacons", "min_beacons", multiple=True, type=int,
              help="Beacons a sensor needs before it localizes (repeatable; default 3).")
@click.option("--layout", type=click.Choice(list(LAYOUTS)), default="grown",
              show_default=True)
@click.option("--deployment", type=click.Path(dir_okay=False), default=None,
              help="Fly this deployment file ('id x y' rows) instead of random fields.")
@click.option("--region-size", type=float, default=None, help="Side of the square region, m.")
@click.option("--region", "region_text", default=None, metavar="'X,Y X,Y ...'",
              help="Region polygon vertices, m.")
@click.option("--store", "store_dir", type=click.Path(file_okay=False), default=None,
              help="Keep the results store here (resumable; default: a temporary one).")
@click.option("--restart", is_flag=True, help="Discard a --store of another sweep.")
@click.option("--rows", "rows_path", type=click.Path(), default=None,
              help="Write every mission's row here as JSON lines.")
@click.option("--figure", "figure_path", type=click.Path(), default=None,
              help="Write failure, RMSE, beacons per sensor and energy panels here (.png, "
                   ".pdf or .svg).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@fault_options
def sweep(planners_: tuple[str, ...], planner_options: tuple[str, ...],
          sensor_counts: tuple[int, ...], densities: tuple[float, ...], seeds: int,
          first_seed: int, drone_counts: tuple[int, ...], workers: int,
          scheduler: str | None, sigmas: tuple[float, ...], altitude_m: float,
          reception: str, min_beacons: tuple[int, ...], layout: str, deployment: str | None,
          region_size: float | None, region_text: str | None, store_dir: str | None,
          restart: bool, rows_path: str | None, figure_path: str | None,
          quiet: bool, beacon_loss: float, dead_sensors: float, drone_failure: str | None,
          battery_j: float | None) -> None:
    """Monte Carlo sweep over planners x sensor counts (or densities) x seeds, and any
    repeated --drones / --sigma / --min-beacons; prints a markdown table of means with
    Student-t 95 % intervals (Clopper-Pearson for the failure ratio)."""
    from sedmag.cli import (
        FIGURE_SUFFIXES,
        _parse_options,
        _parse_region,
        _prepare_outputs,
        check_sweep_options,
    )
    from sedmag.outputs import Output, write_outputs
    from sedmag.study.runner import run_study

    rendered: dict[str, str | bytes] = {}

    def content(option: str) -> Callable[[], str | bytes]:
        return lambda: rendered[option]

    outputs = [Output(option, path, content(option), suffixes)
               for option, path, suffixes in (("--rows", rows_path, ()),
                                              ("--figure", figure_path,
                                               FIGURE_SUFFIXES + (".pdf", ".svg")))
               if path is not None]
    _prepare_outputs(outputs, {"--deployment": deployment})
    counts = () if densities or deployment else tuple(sensor_counts or DEFAULT_SENSORS)
    points = max(1, len(densities) or len(counts)) * math.prod(
        max(1, len(v)) for v in (drone_counts, sigmas, min_beacons))
    workers = check_sweep_options(tuple(p.partition(":")[0] for p in planners_), counts,
                                  seeds, first_seed, workers, points=points)
    if sensor_counts and densities:
        raise click.UsageError("give --sensors or --density, not both")
    if deployment is not None and not Path(deployment).is_file():
        raise click.UsageError(f"--deployment {deployment}: no such file")
    scenario: dict[str, Any] = {"layout": layout, "altitude": altitude_m,
                                "reception": reception}
    scenario.update(fault_scenario_keys(beacon_loss, dead_sensors, drone_failure, battery_j,
                                        min(drone_counts or (1,))))
    if region_text is not None:
        if region_size is not None:
            raise click.UsageError("give --region or --region-size, not both")
        scenario["region"] = [list(p) for p in _parse_region(region_text)]
    elif region_size is not None:
        scenario["region_size"] = region_size
    grid: dict[str, list[Any]] = {}
    if deployment is not None:
        scenario["deployment"] = str(Path(deployment).resolve())
    elif densities:
        grid["density"] = list(densities)
    else:
        grid["sensors"] = list(sensor_counts or DEFAULT_SENSORS)
    for key, values, default in (("drones", drone_counts, 1), ("sigma", sigmas, math.sqrt(3)),
                                 ("min_beacons", min_beacons, 3)):
        if len(values) > 1:
            grid[key] = list(values)
        else:
            scenario[key] = values[0] if values else default
    try:
        study = _sweep_study(planners_, _parse_options(planner_options), scenario, grid,
                             seeds, first_seed)
    except ConfigError as exc:
        raise click.UsageError(str(exc).removeprefix("sweep: ")) from None
    with tempfile.TemporaryDirectory(prefix="sedmag-sweep-") as tmp:
        try:
            summary = run_study(study, store_dir or tmp, workers=workers,
                                scheduler=scheduler, restart=restart, progress=not quiet)
        except Interrupted as exc:
            _interrupted(exc, resumable=store_dir is not None)
    rows = summary.rows
    keys = {"sensors": "sensors", "density": "density_per_m2", "drones": "drones",
            "sigma": "sigma_db", "min_beacons": "min_beacons"}
    varying = ["sensors" if "sensors" in grid or "density" in grid else None] + [
        keys[k] for k in grid if k not in ("sensors", "density")]
    columns = [k for k in varying if k] + (["density_per_m2"] if "sensors" in grid or
                                           "density" in grid else [])
    if rows_path is not None:
        import json

        rendered["--rows"] = "".join(json.dumps(r) + "\n" for r in rows)
    if figure_path is not None:
        x = "density_per_m2" if "sensors" in grid or "density" in grid else \
            (columns[0] if columns else "sensors")
        rendered["--figure"] = _sweep_figure(rows, list(planners_), x, figure_path)
    write_outputs(outputs)
    click.echo(_sweep_table(rows, columns))
