"""``sedmag sweep``: a Monte Carlo sweep over planners x sensor counts (or densities) x
seeds, and any repeated grid axis, run as a study (:func:`sedmag.study.runner.run_study`)
in a temporary or kept store; prints a markdown table of means with 95 % intervals.
"""

from __future__ import annotations

import math
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from sedmag.cli.faults import fault_options, fault_scenario_keys
from sedmag.cli.options import (
    FIGURE_SUFFIXES,
    check_input_file,
    check_sweep_options,
    execution_options,
    parse_options,
    parse_region,
    prepare_outputs,
    scenario_options,
)
from sedmag.cli.reproduce import interrupted
from sedmag.cli.warmup import compiling_note
from sedmag.core.errors import ConfigError
from sedmag.io.commit import Output, write_outputs

__all__ = ["sweep"]

#: The paper's sensor counts, the sweep's default grid.
DEFAULT_SENSORS = (80, 160, 240, 320, 400, 480)

_SWEEP_METRICS = ("failure_ratio", "rmse_m", "crlb_rmse_m", "beacons_per_sensor",
                  "beacon_points", "path_length_m", "energy_j", "latency_s")
_HEADERS = {"failure_ratio": "failure (%)", "rmse_m": "RMSE (m)", "crlb_rmse_m": "CRLB (m)",
            "beacons_per_sensor": "beacons/sensor", "beacon_points": "beacon points",
            "path_length_m": "path (m)", "energy_j": "energy (J)", "latency_s": "latency (s)"}


def _split_spec(spec: str) -> tuple[str, str]:
    """``NAME[:OPTIONS]`` or ``MODULE:CLASS[:OPTIONS]`` -> (planner, options text): the
    part after the first ``:`` is options when it holds a ``=``, else a class name."""
    parts = spec.split(":")
    if len(parts) > 1 and "=" not in parts[1]:
        return ":".join(parts[:2]), ":".join(parts[2:])
    return parts[0], ":".join(parts[1:])


def _planner_spec(spec: str, common: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """``NAME``, ``MODULE:CLASS``, either followed by ``:KEY=VALUE,KEY=VALUE`` ->
    (planner, options)."""
    name, rest = _split_spec(spec)
    pairs = tuple(p for p in rest.split(",") if p) if rest else ()
    return name, {**common, **parse_options(pairs)}


def _sweep_study(planners: tuple[str, ...], options: dict[str, Any],
                 scenario: dict[str, Any], grid: dict[str, list[Any]], seeds: int,
                 first_seed: int) -> Any:
    from sedmag.study.files import parse_study  # the study layer (scipy.stats): on first use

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
    from sedmag.study.report import interval_cell

    head = ["series", *keys, "runs", *(_HEADERS[m] for m in _SWEEP_METRICS)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (series, *values), group in group_rows(rows, ["series", *keys]).items():
        cells = [series, *(f"{v:.4g}" if isinstance(v, float) else str(v) for v in values),
                 str(len(group))]
        cells += [interval_cell(point_interval(group, m), m) for m in _SWEEP_METRICS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _sweep_figure(rows: list[dict[str, Any]], labels: list[str], x: str, path: str) -> bytes:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sedmag.study.aggregate import Point, point_interval
    from sedmag.study.figures import figure_legend, plot_points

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
        plot_points(points, x, metric, ax, legend=False)
    figure_legend(fig, axes.ravel()[0])  # one legend for the four panels, below them
    buf = io.BytesIO()
    fig.savefig(buf, format=Path(path).suffix.lstrip(".").lower() or "png", dpi=200)
    plt.close(fig)
    return buf.getvalue()


@click.command()
@click.option("--planner", "planners_", multiple=True, default=("sedmag",), show_default=True,
              metavar="NAME[:KEY=VALUE,...]",
              help="Planner (a name, or an import reference MODULE:CLASS), optionally with "
                   "its own options, e.g. sedmag:order_method=exact-dft (repeatable; the "
                   "same planner twice compares two option sets).")
@scenario_options("planner_options", "sensors", "density", grid=True)
@click.option("--seeds", type=int, default=20, show_default=True,
              help="Missions per point: seeds first-seed .. first-seed + seeds - 1.")
@click.option("--first-seed", type=click.IntRange(min=0), default=0, show_default=True)
@scenario_options("drones", grid=True)
@execution_options("workers", "scheduler")
@scenario_options("sigma_db", "altitude_m", "reception", "min_beacons", "layout", "deployment",
                  "region_size", "region_text", "oracle", grid=True)
@click.option("--store", "store_dir", type=click.Path(file_okay=False), default=None,
              help="Keep the results store here (resumable; default: a temporary one).")
@click.option("--restart", is_flag=True, help="Discard a --store of another sweep.")
@click.option("--rows", "rows_path", type=click.Path(), default=None,
              help="Write every mission's row here as JSON lines.")
@click.option("--figure", "figure_path", type=click.Path(), default=None,
              help="Write failure, RMSE, beacons per sensor and energy panels here (.png, "
                   ".pdf or .svg).")
@execution_options("quiet")
@fault_options
def sweep(planners_: tuple[str, ...], planner_options: tuple[str, ...],
          sensors: tuple[int, ...], density: tuple[float, ...], seeds: int,
          first_seed: int, drones: tuple[int, ...], workers: int,
          scheduler: str | None, sigma_db: tuple[float, ...], altitude_m: float,
          reception: str, min_beacons: tuple[int, ...], layout: str, deployment: str | None,
          region_size: float | None, region_text: str | None, oracle: bool,
          store_dir: str | None,
          restart: bool, rows_path: str | None, figure_path: str | None,
          quiet: bool, beacon_loss: float, dead_sensors: float, drone_failure: tuple[str, ...],
          battery_j: float | None) -> None:
    """Monte Carlo sweep over planners x sensor counts (or density) x seeds, and any
    repeated --drones / --sigma / --min-beacons; prints a markdown table of means with
    95 % intervals (percentile bootstrap for non-negative metrics, Clopper-Pearson for the
    failure ratio; sedmag.study.stats)."""
    rendered: dict[str, str | bytes] = {}

    def content(option: str) -> Callable[[], str | bytes]:
        return lambda: rendered[option]

    outputs = [Output(option, path, content(option), suffixes)
               for option, path, suffixes in (("--rows", rows_path, ()),
                                              ("--figure", figure_path,
                                               FIGURE_SUFFIXES + (".pdf", ".svg")))
               if path is not None]
    prepare_outputs(outputs, {"--deployment": deployment})
    counts = () if density or deployment else tuple(sensors or DEFAULT_SENSORS)
    points = max(1, len(density) or len(counts)) * math.prod(
        max(1, len(v)) for v in (drones, sigma_db, min_beacons))
    workers = check_sweep_options(tuple(_split_spec(p)[0] for p in planners_), counts,
                                  seeds, first_seed, workers, points=points)
    if sensors and density:
        raise click.UsageError("give --sensors or --density, not both")
    if deployment is not None:
        check_input_file(deployment, "--deployment")
    scenario: dict[str, Any] = {"layout": layout, "altitude": altitude_m,
                                "reception": reception}
    if oracle:  # only when asked: the task ids of sweeps without it stay the same
        scenario["oracle"] = True
    scenario.update(fault_scenario_keys(beacon_loss, dead_sensors, drone_failure, battery_j,
                                        min(drones or (1,))))
    if region_text is not None:
        if region_size is not None:
            raise click.UsageError("give --region or --region-size, not both")
        scenario["region"] = [list(p) for p in parse_region(region_text)]
    elif region_size is not None:
        scenario["region_size"] = region_size
    grid: dict[str, list[Any]] = {}
    if deployment is not None:
        scenario["deployment"] = str(Path(deployment).resolve())
    elif density:
        grid["density"] = list(density)
    else:
        grid["sensors"] = list(sensors or DEFAULT_SENSORS)
    for key, values, default in (("drones", drones, 1), ("sigma", sigma_db, math.sqrt(3)),
                                 ("min_beacons", min_beacons, 3)):
        if len(values) > 1:
            grid[key] = list(values)
        else:
            scenario[key] = values[0] if values else default
    try:
        study = _sweep_study(planners_, parse_options(planner_options), scenario, grid,
                             seeds, first_seed)
    except ConfigError as exc:
        raise click.UsageError(str(exc).removeprefix("sweep: ")) from None
    from sedmag.study.executors import Interrupted
    from sedmag.study.runner import run_study

    if not quiet and sys.stderr.isatty():  # a terminal only, as the progress bar
        compiling_note()
    with tempfile.TemporaryDirectory(prefix="sedmag-sweep-") as tmp:
        try:
            summary = run_study(study, store_dir or tmp, workers=workers,
                                scheduler=scheduler, restart=restart, progress=not quiet)
        except Interrupted as exc:
            interrupted(exc, resumable=store_dir is not None)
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
