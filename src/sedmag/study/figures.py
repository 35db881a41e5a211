"""Publication-grade study figures: one metric against one grid axis, one line per series.

Each series has its own colour and marker, and a line style (readable in grey print; up
to 12 series before a colour repeats), the points carry their 95 % interval as error bars,
the paper's claimed values are drawn beside ours (dashed lines and shaded bands labelled
"paper"), the title says what the bars are over how many fields, one legend sits below
the axes, the axes say their units, and the size fits a paper column (3.5 in wide).
Plotting reads the points; it computes nothing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sedmag.study.aggregate import Point
from sedmag.study.claims import PaperBand

__all__ = ["AXIS_LABELS", "DISTINCT_STYLES", "PERCENT_METRICS", "bars_note", "figure_bytes",
           "figure_legend", "plot_points", "series_style"]

#: Axis labels, with units, by row column.
AXIS_LABELS: dict[str, str] = {
    "density_per_m2": "sensor density (sensors/m²)",
    "sensors": "sensors",
    "drones": "drones",
    "sigma_db": "shadowing σ (dB)",
    "altitude_m": "altitude (m)",
    "min_beacons": "beacons needed, k",
    "failure_ratio": "localization failure (%)",
    "localized_ratio": "localized sensors (%)",
    "rmse_m": "location error, RMSE (m)",
    "mean_error_m": "mean location error (m)",
    "max_error_m": "largest location error (m)",
    "crlb_rmse_m": "Cramér-Rao bound of the RMSE (m)",
    "beacons_per_sensor": "beacons received per sensor",
    "beacon_points": "beacon points",
    "path_length_m": "path length (m)",
    "energy_j": "total energy (J)",
    "latency_s": "localization latency (s)",
}
#: Metrics drawn in percent.
PERCENT_METRICS = ("failure_ratio", "localized_ratio")

#: Up to :data:`DISTINCT_STYLES` series get a colour and a marker of their own (and one of
#: four line styles): no two series look alike in colour or in grey print.
_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h", "p")
_LINES = ("-", "--", "-.", ":")
_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000",
            "#F0E442",  # Okabe-Ito: distinguishable with colour-blindness
            "#882255", "#44AA99", "#999933", "#661100")  # then Tol's wine, teal, olive, brown
DISTINCT_STYLES = len(_COLOURS)
_PAPER_GREY = "#555555"


def series_style(k: int) -> tuple[str, str, Any]:
    """The (colour, marker, line style) of the ``k``-th series; distinct for ``k`` below
    :data:`DISTINCT_STYLES`, and beyond it the line style shifts with each round."""
    n = DISTINCT_STYLES
    return (_COLOURS[k % n], _MARKERS[k % len(_MARKERS)],
            _LINES[(k + k // n) % len(_LINES)])


def bars_note(points: Mapping[str, Sequence[Point]], y: str) -> str:
    """What a point and its bars are, and over how many fields (missions) per point."""
    n = sorted({len(p.values) for pts in points.values() for p in pts})
    fields = "/".join(map(str, n)) or "0"
    if y in PERCENT_METRICS:
        what = "pooled ratio, 95 % Clopper-Pearson CI"
    else:
        first = next((p for pts in points.values() for p in pts), None)
        kind = ("bootstrap " if first is not None
                and first.interval.method == "percentile-bootstrap" else "")
        what = f"mean ± 95 % {kind}CI"
    return f"{what}, n = {fields} fields per point"


def _draw_paper(ax: Any, band: PaperBand, colour: str, scale: float) -> None:
    lo = np.array(band.low) * scale
    hi = np.array(band.high) * scale
    if np.allclose(lo, hi):
        ax.plot(band.x, lo, color=colour, linestyle=(0, (4, 2)), linewidth=1.0,
                label=band.label, zorder=1)
    else:
        ax.fill_between(band.x, lo, hi, color=colour, alpha=0.15, linewidth=0.8,
                        linestyle="--", edgecolor=colour, label=band.label, zorder=0)


def plot_points(points: Mapping[str, Sequence[Point]], x: str, y: str, ax: Any = None,
                *, title: str | None = None, paper: Sequence[PaperBand] = (),
                legend: bool = True) -> Any:
    """Draw each series' points with 95 % interval error bars, and the paper's values.

    Parameters
    ----------
    points : series label -> its points (:func:`sedmag.study.aggregate.figure_points`).
    x, y : row columns of the axes (labels with units from :data:`AXIS_LABELS`).
    ax : matplotlib axes (default: a new 3.5 x 3.4 inch figure, constrained layout).
    title : axes title (default: :func:`bars_note`, what the bars are over how many fields).
    paper : the paper's claimed values (:func:`sedmag.study.claims.paper_bands`): a dashed
        line per value, a shaded band per range, labelled "paper: ...", in the colour of the
        series it is about (grey for several).
    legend : put one legend for the figure below the axes, outside the data (the
        figure's layout must be constrained); False leaves it to the caller (several axes).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(3.5, 3.4), layout="constrained")
    scale = 100.0 if y in PERCENT_METRICS else 1.0
    all_x = [p.x for pts in points.values() for p in pts]
    span = (max(all_x) - min(all_x)) if all_x else 0.0
    dodge = 0.012 * span  # side by side, so that the error bars do not hide each other
    index = {label: k for k, label in enumerate(points)}
    for band in paper:
        k = index.get(band.series[0], -1) if len(band.series) == 1 else -1
        _draw_paper(ax, band, series_style(k)[0] if k >= 0 else _PAPER_GREY, scale)
    for k, (label, pts) in enumerate(points.items()):
        if not pts:
            continue
        xs = np.array([p.x for p in pts]) + (k - (len(points) - 1) / 2) * dodge
        est = np.array([p.interval.estimate for p in pts]) * scale
        low = np.array([p.interval.low for p in pts]) * scale
        high = np.array([p.interval.high for p in pts]) * scale
        err = np.vstack([np.nan_to_num(est - low), np.nan_to_num(high - est)])
        colour, marker, line = series_style(k)
        ax.errorbar(xs, est, yerr=err, label=label, marker=marker, linestyle=line,
                    color=colour, markersize=4, linewidth=1.1, capsize=2.5, elinewidth=0.8,
                    markerfacecolor="white" if k % 2 else None, zorder=2)
    ax.set_xlabel(AXIS_LABELS.get(x, x), fontsize=8)
    ax.set_ylabel(AXIS_LABELS.get(y, y), fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3, linewidth=0.5)
    ax.set_title(title if title is not None else bars_note(points, y), fontsize=6.5)
    if legend:
        figure_legend(ax.figure, ax)
    return ax


def figure_legend(fig: Any, ax: Any) -> Any:
    """One legend for ``fig`` with the entries of ``ax``, below the axes (outside the data)."""
    handles, labels = ax.get_legend_handles_labels()
    return fig.legend(handles, labels, loc="outside lower center", ncols=2, fontsize=6,
                      frameon=False)


def figure_bytes(points: Mapping[str, Sequence[Point]], x: str, y: str, file_name: str,
                 *, dpi: int = 200, paper: Sequence[PaperBand] = ()) -> bytes:
    """The figure rendered in the format its file name says (.png, .pdf or .svg)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fmt = Path(file_name).suffix.lower().lstrip(".")
    if fmt not in ("png", "pdf", "svg"):
        raise ValueError(f"{file_name}: a figure is .png, .pdf or .svg")
    fig, ax = plt.subplots(figsize=(3.5, 3.4), layout="constrained")
    plot_points(points, x, y, ax, paper=paper)
    buf = io.BytesIO()
    metadata = {"png": {"Software": None}, "pdf": {"CreationDate": None},
                "svg": {"Date": None}}[fmt]  # no timestamps: same data, same bytes
    fig.savefig(buf, format=fmt, dpi=dpi, metadata=metadata)
    plt.close(fig)
    return buf.getvalue()
