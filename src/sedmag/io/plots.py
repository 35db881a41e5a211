"""Figures. Plotting only reads results; it computes nothing that a metric depends on.

Every function takes ``ax=None`` (a new figure is made when omitted) and returns the axes.
matplotlib is used with the non-interactive Agg backend by the CLI.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.sparse import triu

from sedmag.core.errors import ConfigError
from sedmag.world.results import MissionResult

__all__ = ["format_energy", "add_basemap", "figure_png", "plot_mission", "plot_split",
           "plot_sweep", "save_figure"]

#: Panel titles of :func:`plot_sweep`, by metric.
SWEEP_LABELS = {
    "failure_ratio": "localization failure (fraction)",
    "rmse_m": "location error, RMSE (m)",
    "beacons_per_sensor": "beacons received per sensor",
    "energy_j": "energy (J)",
    "latency_s": "latency (s)",
    "path_length_m": "path length (m)",
}

_DRONE_COLOURS = ("tab:blue", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive",
                  "tab:cyan", "tab:gray")


def plot_mission(result: MissionResult, ax: Any = None, *, number_waypoints: bool = False,
                 show_links: bool = True, title: str | None = None,
                 basemap: bool = False) -> Any:
    """Draw one mission: region, sensor links, true and estimated positions, the drones'
    paths coloured by flight time (the flight order), beacon points, start and end
    markers; the legend sits outside the axes.

    Parameters
    ----------
    result : a finished mission.
    ax : matplotlib axes to draw on (default: a new 8 x 8 inch figure).
    number_waypoints : write each beacon point's broadcast order beside it (paper Fig. 3).
    show_links : draw the sensor graph's links.
    title : axes title (default: planner name and headline metrics).
    basemap : under a geographic mission, web map tiles through contextily (an optional
        package, and the network): :func:`add_basemap`.
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 8))
    region = np.array(result.region + (result.region[0],))
    ax.plot(region[:, 0], region[:, 1], color="0.4", lw=1.0, zorder=1)
    truth = result.true_positions
    if show_links and result.links.nnz:
        upper = triu(result.links, k=1).tocoo()
        segs = np.stack([truth[upper.row], truth[upper.col]], axis=1)
        ax.add_collection(LineCollection(list(segs), colors="0.85", linewidths=0.5, zorder=0))
    ok = result.localized
    est = result.estimates
    if ok.any():
        segs = np.stack([truth[ok], est[ok]], axis=1)
        ax.add_collection(LineCollection(list(segs), colors="tab:red", linewidths=0.8,
                                         zorder=3))
    ax.scatter(truth[ok, 0], truth[ok, 1], s=28, facecolors="none", edgecolors="tab:green",
               label="sensor (true)", zorder=4)
    if (~ok).any():
        ax.scatter(truth[~ok, 0], truth[~ok, 1], s=40, marker="s", facecolors="none",
                   edgecolors="black", label="unlocalized", zorder=4)
    ax.scatter(est[ok, 0], est[ok, 1], s=14, marker="x", color="tab:red",
               label="estimate", zorder=5)
    from sedmag.io.geo import drone_paths
    from sedmag.io.viewer import flight_times_s

    speed = float(result.scenario.get("speed_mps", 2.0))
    airtime = float(result.scenario.get("beacon_airtime_s", 20 * 8 / 250_000))
    paths = sorted(drone_paths(result).items())
    times = {d: flight_times_s(rows, speed, airtime) for d, rows in paths}
    t_end = max(max(float(t[-1]) for t in times.values()), 1e-9)
    norm = plt.Normalize(0.0, t_end)
    lines = None
    for drone, rows in paths:
        colour = _DRONE_COLOURS[drone % len(_DRONE_COLOURS)]
        xy = np.array([(r[0], r[1]) for r in rows])
        t = times[drone]
        # flight order: each leg coloured by the time the drone starts it
        lines = LineCollection(list(np.stack([xy[:-1], xy[1:]], axis=1)), cmap="viridis",
                               norm=norm, linewidths=1.1, zorder=2,
                               label="drone path (colour: flight time)" if drone == 0
                               else None)
        lines.set_array(t[:-1])
        ax.add_collection(lines)
        beacons = np.array([(r[0], r[1]) for r in rows if r[2] == "beacon"]).reshape(-1, 2)
        if len(paths) > 1 and drone < len(result.per_drone):
            stats = result.per_drone[drone]
            label: str | None = (f"drone {drone}: {stats.path_length_m:.0f} m, "
                                 f"{stats.beacon_points} beacons, {stats.latency_s:.0f} s")
            if len(result.sectors) > drone:
                sx, sy = zip(*(*result.sectors[drone], result.sectors[drone][0]), strict=True)
                ax.plot(sx, sy, color=colour, linewidth=0.8, linestyle=":", zorder=1)
        else:
            label = "beacon point" if drone == 0 else None
        ax.scatter(beacons[:, 0], beacons[:, 1], s=8, color=colour, edgecolors="none",
                   zorder=3, label=label)
        if number_waypoints:
            for k, (x, y) in enumerate(beacons, start=1):
                ax.annotate(str(k), (x, y), textcoords="offset points", xytext=(3, 3),
                            fontsize=7, color=colour)
        ax.scatter([xy[0, 0]], [xy[0, 1]], marker="^", s=70, color=colour, zorder=6,
                   edgecolors="black", linewidths=0.6, label="start" if drone == 0 else None)
        ax.scatter([xy[-1, 0]], [xy[-1, 1]], marker="s", s=55, color=colour, zorder=6,
                   edgecolors="black", linewidths=0.6, label="end" if drone == 0 else None)
    if lines is not None:
        ax.figure.colorbar(lines, ax=ax, shrink=0.5, pad=0.02, label="flight time (s)",
                           location="bottom")
    if title is None:
        rmse = "n/a" if not np.isfinite(result.rmse_m) else f"{result.rmse_m:.3f} m"
        title = (f"{result.planner}: {result.sensors} sensors, localized "
                 f"{100 * result.localized_ratio:.1f}%, RMSE {rmse}, path "
                 f"{result.path_length_m:.0f} m, {result.beacon_points} beacons, "
                 f"{format_energy(result.energy_j)} "
                 f"({result.scenario.get('energy_model', 'paper')} model)")
    ax.set_title(title, fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    origin = result.scenario.get("origin")
    if origin is not None:
        _geographic_axes(ax, tuple(origin))
        if basemap:
            add_basemap(ax, tuple(origin))
    elif basemap:
        raise ConfigError("a basemap needs a geographic mission (--origin or "
                          "--region-geojson)")
    # outside the axes, so that it never covers sensors or the path
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.9,
              borderaxespad=0.0)
    return ax


def format_energy(joules: float) -> str:
    """An energy for people: J below 10 kJ, else kJ with the watt-hours beside it
    (752700.7 J reads "752.7 kJ (209.1 Wh)")."""
    if not np.isfinite(joules):
        return "n/a"
    if abs(joules) < 10_000:
        return f"{joules:.1f} J"
    return f"{joules / 1000:.1f} kJ ({joules / 3600:.1f} Wh)"


def add_basemap(ax: Any, origin: tuple[float, float]) -> None:
    """Web map tiles (OpenStreetMap through contextily) under a local-metre plot whose
    frame has ``origin`` (lat, lon). contextily is optional: without it, a
    :class:`~sedmag.core.errors.ConfigError` says how to install it; without a network the
    tiles are skipped with a warning, and the plot is drawn without them."""
    import warnings

    try:
        import contextily
    except ImportError:
        raise ConfigError("a basemap needs contextily: pip install contextily (and a "
                          "network to fetch the tiles)") from None
    from sedmag.field.frame import LocalFrame

    crs = LocalFrame(*origin).local_crs
    try:
        contextily.add_basemap(ax, crs=crs, attribution_size=6, zorder=-1)
    except Exception as exc:  # no network, a tile server down: the plot is still right
        warnings.warn(f"basemap not drawn: {type(exc).__name__}: {exc}", stacklevel=2)


def _geographic_axes(ax: Any, origin: tuple[float, float]) -> None:
    """Label a local-metre plot in degrees (the frame's longitude along x at the plot's
    middle, latitude along y), and add a scale bar and a north arrow. The plot stays in
    metres, so shapes and distances are true; over a field of a few kilometres the
    degrees read off the axes are within 1e-6 degrees (a few centimetres) of the exact
    projection."""
    from matplotlib.ticker import FuncFormatter
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    from sedmag.field.frame import LocalFrame

    frame = LocalFrame(*origin)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    xm, ym = (x0 + x1) / 2, (y0 + y1) / 2
    ax.xaxis.set_major_formatter(FuncFormatter(
        lambda x, _: f"{float(frame.to_wgs84(x, ym)[0]):.5f}"))
    ax.yaxis.set_major_formatter(FuncFormatter(
        lambda y, _: f"{float(frame.to_wgs84(xm, y)[1]):.5f}"))
    ax.tick_params(axis="x", labelrotation=30, labelsize=7)
    ax.tick_params(axis="y", labelsize=7)
    ax.set_xlabel("longitude (degrees east)")
    ax.set_ylabel("latitude (degrees north)")
    width = x1 - x0
    nice = float(10 ** np.floor(np.log10(max(width / 4, 1e-9))))
    length = next(m * nice for m in (5, 2, 1) if m * nice <= width / 4)
    ax.add_artist(AnchoredSizeBar(ax.transData, length, f"{length:g} m", "lower right",
                                  pad=0.4, borderpad=0.6, sep=3, frameon=True,
                                  size_vertical=width / 250, fontproperties={"size": 7}))
    ax.annotate("N", xy=(0.95, 0.95), xytext=(0.95, 0.85), xycoords="axes fraction",
                ha="center", va="center", fontsize=9, fontweight="bold",
                arrowprops={"arrowstyle": "-|>", "color": "black", "lw": 1.2})


def plot_sweep(summary: list[dict[str, Any]],
               metrics: tuple[str, ...] = ("failure_ratio", "rmse_m", "beacons_per_sensor",
                                           "energy_j"),
               axes: Any = None, *, planners: list[str] | None = None) -> Any:
    """The paper's figures from a sweep: each metric against density, one line per
    planner with its 95 % confidence band.

    Parameters
    ----------
    summary : rows of :func:`sedmag.study.sweep.summarize`.
    metrics : one panel per metric.
    axes : a sequence of matplotlib axes, one per metric (default: a new figure).
    planners : which planners to draw, in this order (default: all, sorted).

    Returns the axes.
    """
    import matplotlib.pyplot as plt

    if axes is None:
        cols = min(2, len(metrics))
        rows = -(-len(metrics) // cols)
        _, grid = plt.subplots(rows, cols, figsize=(6 * cols, 4.2 * rows), squeeze=False,
                               layout="constrained")
        axes = grid.ravel()[:len(metrics)]
    names = planners or sorted({e["planner"] for e in summary})
    for ax, metric in zip(axes, metrics, strict=True):
        for k, name in enumerate(names):
            pts = sorted((e["density_per_m2"], e[metric], e[f"{metric}_ci95"])
                         for e in summary if e["planner"] == name)
            if not pts:
                continue
            x, y, half = (np.array(v, dtype=float) for v in zip(*pts, strict=True))
            colour = f"C{k % 10}"
            ax.plot(x, y, marker="o", ms=3, color=colour, label=name)
            ax.fill_between(x, y - half, y + half, color=colour, alpha=0.15, lw=0)
        ax.set_xlabel("density (sensors / m$^2$)")
        ax.set_title(SWEEP_LABELS.get(metric, metric), fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    return axes


def figure_png(fig: Any, *, dpi: int = 130) -> bytes:
    """``fig`` rendered as PNG bytes."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return buf.getvalue()


def save_figure(fig: Any, path: str, *, dpi: int = 130) -> None:
    """Save ``fig`` as PNG atomically (temporary file, then rename)."""
    from sedmag.io.commit import commit_files

    commit_files([(path, figure_png(fig, dpi=dpi))])


def plot_split(result: MissionResult, ax: Any = None, *, stage: str = "final",
               title: str | None = None) -> Any:
    """Draw a multi-drone mission's split of the sensors (paper Fig. 11): the sectors,
    each sensor coloured by its drone, each cell's root, and per sector the predicted
    localization time (balancing planners) and, for the final split, the simulated one
    (the drone's latency less its waits at the ground station).

    Parameters
    ----------
    result : a finished multi-drone mission of a dynamic planner (its drone 0 reports
        the split in ``planner_info["drones"][0]["split"]``).
    ax : matplotlib axes (default: a new figure).
    stage : ``"initial"`` (before balancing) or ``"final"``.
    title : axes title (default: the stage and the bottleneck times).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 7))
    drones = result.planner_info.get("drones") if isinstance(result.planner_info, dict) else None
    if not drones or "split" not in drones[0]:
        raise ValueError("plot_split needs a multi-drone mission of a dynamic planner")
    split = drones[0]["split"]
    owner = np.asarray(split["owner_initial" if stage == "initial" else "owner"])
    predicted = split.get("predicted_s_initial" if stage == "initial" else "predicted_s")
    truth = result.true_positions
    for d, sector in enumerate(result.sectors):
        colour = _DRONE_COLOURS[d % len(_DRONE_COLOURS)]
        poly = np.array(sector + (sector[0],))
        ax.plot(poly[:, 0], poly[:, 1], color="0.6", lw=0.8, ls="--", zorder=1)
        mine = owner == d
        ax.scatter(truth[mine, 0], truth[mine, 1], s=16, color=colour, zorder=3,
                   label=f"drone {d}: {int(mine.sum())} sensors")
        cx, cy = poly[:-1].mean(axis=0)
        lines = [f"sector {d}"]
        if predicted is not None:
            lines.append(f"predicted {predicted[d]:.0f} s")
        if stage != "initial":
            busy = result.per_drone[d].latency_s - result.per_drone[d].wait_s
            lines.append(f"simulated {busy:.0f} s")
        ax.annotate("\n".join(lines), (cx, cy), ha="center", va="center", fontsize=7,
                    bbox={"boxstyle": "round", "fc": "white", "alpha": 0.7}, zorder=5)
    if title is None:
        worst = f", bottleneck predicted {max(predicted):.0f} s" if predicted else ""
        title = f"{result.planner}: {stage} split{worst}"
    ax.set_title(title, fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    return ax
