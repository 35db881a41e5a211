"""Publication-grade study figures: one metric against one grid axis, one line per series.

Each series has its own marker, line style and colour (readable in grey print), the
points carry their 95 % interval as error bars, the axes say their units, and the size
fits a paper column (3.5 in wide). Plotting reads the points; it computes nothing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sedmag.study.aggregate import Point

__all__ = ["AXIS_LABELS", "PERCENT_METRICS", "figure_bytes", "plot_points"]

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

_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
_LINES = ("-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)), (0, (1, 2)),
          (0, (7, 2, 2, 2)))
_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000",
            "#F0E442")  # Okabe-Ito: distinguishable with colour-blindness


def plot_points(points: Mapping[str, Sequence[Point]], x: str, y: str, ax: Any = None,
                *, title: str | None = None) -> Any:
    """Draw each series' points with 95 % interval error bars.

    Parameters
    ----------
    points : series label -> its points (:func:`sedmag.study.aggregate.figure_points`).
    x, y : row columns of the axes (labels with units from :data:`AXIS_LABELS`).
    ax : matplotlib axes (default: a new 3.5 x 2.6 inch figure).
    title : axes title (default none: the caption carries it).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(3.5, 2.6), layout="constrained")
    scale = 100.0 if y in PERCENT_METRICS else 1.0
    all_x = [p.x for pts in points.values() for p in pts]
    span = (max(all_x) - min(all_x)) if all_x else 0.0
    dodge = 0.012 * span  # side by side, so that the error bars do not hide each other
    for k, (label, pts) in enumerate(points.items()):
        if not pts:
            continue
        xs = np.array([p.x for p in pts]) + (k - (len(points) - 1) / 2) * dodge
        est = np.array([p.interval.estimate for p in pts]) * scale
        low = np.array([p.interval.low for p in pts]) * scale
        high = np.array([p.interval.high for p in pts]) * scale
        err = np.vstack([np.nan_to_num(est - low), np.nan_to_num(high - est)])
        ax.errorbar(xs, est, yerr=err, label=label, marker=_MARKERS[k % len(_MARKERS)],
                    linestyle=_LINES[k % len(_LINES)], color=_COLOURS[k % len(_COLOURS)],
                    markersize=4, linewidth=1.1, capsize=2.5, elinewidth=0.8,
                    markerfacecolor="white" if k % 2 else None)
    ax.set_xlabel(AXIS_LABELS.get(x, x), fontsize=8)
    ax.set_ylabel(AXIS_LABELS.get(y, y), fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3, linewidth=0.5)
    if title:
        ax.set_title(title, fontsize=8)
    ax.legend(fontsize=6.5, frameon=False)
    return ax


def figure_bytes(points: Mapping[str, Sequence[Point]], x: str, y: str, file_name: str,
                 *, dpi: int = 200) -> bytes:
    """The figure rendered in the format its file name says (.png, .pdf or .svg)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fmt = Path(file_name).suffix.lower().lstrip(".")
    if fmt not in ("png", "pdf", "svg"):
        raise ValueError(f"{file_name}: a figure is .png, .pdf or .svg")
    fig, ax = plt.subplots(figsize=(3.5, 2.6), layout="constrained")
    plot_points(points, x, y, ax)
    buf = io.BytesIO()
    metadata = {"png": {"Software": None}, "pdf": {"CreationDate": None},
                "svg": {"Date": None}}[fmt]  # no timestamps: same data, same bytes
    fig.savefig(buf, format=fmt, dpi=dpi, metadata=metadata)
    plt.close(fig)
    return buf.getvalue()
