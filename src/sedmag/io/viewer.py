"""The interactive mission viewer: one self-contained HTML page (plotly).

The page embeds plotly.js (``include_plotlyjs=True``: 4.8 MB of a 4.9 MB page), so it opens
offline; a map with web tiles (folium / Leaflet from a CDN) was blank without network
access in a trial, hence a plain metric plot. It shows the region and the drones'
sectors, the sensor links, every sensor's true position and estimate joined by an error
line, each drone's path with its points (beacon points as diamonds) coloured by flight time, and
a play button with a time slider that moves a marker per drone along its path. Hovering
a sensor shows its id, error, Cramer-Rao bound and beacons heard (and latitude /
longitude when the mission has a geographic frame).

The page reads only the :class:`~sedmag.world.results.MissionResult` (its trace, region and
per-sensor arrays); time along a path is the paper's latency model (``L / v`` plus
``t_b`` per beacon).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.sparse import triu

from sedmag.field.frame import LocalFrame
from sedmag.io.geo import drone_paths
from sedmag.world.results import MissionResult

__all__ = ["viewer_html", "viewer_figure", "flight_times_s"]

_DRONE_COLOURS = ("#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#bcbd22",
                  "#17becf", "#7f7f7f")
#: Most frames of the animation (the slider's steps).
MAX_FRAMES = 120


def flight_times_s(rows: list[tuple[float, float, str, int | None]], speed_mps: float,
                   beacon_s: float) -> np.ndarray:
    """Clock (s) at each trace row of one drone: moves take ``L / v``, beacons ``t_b``."""
    xy = np.array([(r[0], r[1]) for r in rows])
    step = np.zeros(len(rows))
    if len(rows) > 1:
        step[1:] = np.linalg.norm(np.diff(xy, axis=0), axis=1) / speed_mps
    step += np.array([beacon_s if r[2] == "beacon" else 0.0 for r in rows])
    step[0] = 0.0
    return np.cumsum(step)


def _segments(a: np.ndarray, b: np.ndarray) -> tuple[list[float | None], list[float | None]]:
    """Segments a[i] -> b[i] as one polyline broken by None (one plotly trace)."""
    xs: list[float | None] = []
    ys: list[float | None] = []
    for (x0, y0), (x1, y1) in zip(a, b, strict=True):
        xs += [float(x0), float(x1), None]
        ys += [float(y0), float(y1), None]
    return xs, ys


def _sensor_text(result: MissionResult, frame: LocalFrame | None) -> list[str]:
    errors = result.errors_m
    crlb = result.crlb_m if result.crlb_m is not None else np.full(len(errors), np.nan)
    if frame is not None:
        lon, lat = frame.to_wgs84(result.true_positions[:, 0], result.true_positions[:, 1])
    out = []
    for k in range(len(result.ids)):
        ok = bool(result.localized[k])
        lines = [f"sensor {int(result.ids[k])}",
                 f"error {errors[k]:.3f} m" if ok else "not localized",
                 f"beacons heard {int(result.beacons_received[k])}"]
        if ok and np.isfinite(crlb[k]):
            lines.append(f"CRLB {crlb[k]:.3f} m")
        if frame is not None:
            lines.append(f"true lat {lat[k]:.7f}, lon {lon[k]:.7f}")
        out.append("<br>".join(lines))
    return out


def viewer_figure(result: MissionResult, *, frame: LocalFrame | None = None) -> Any:
    """The viewer as a plotly ``Figure`` (see module notes)."""
    import plotly.graph_objects as go

    fig = go.Figure()
    region = np.array(result.region + (result.region[0],))
    fig.add_trace(go.Scatter(x=region[:, 0], y=region[:, 1], mode="lines", name="region",
                             line={"color": "#555", "width": 1.5}, hoverinfo="skip"))
    if result.drones > 1:
        xs: list[float | None] = []
        ys: list[float | None] = []
        for sector in result.sectors:
            c = np.asarray(sector + (sector[0],))
            xs += [*c[:, 0].tolist(), None]
            ys += [*c[:, 1].tolist(), None]
        fig.add_trace(go.Scatter(x=xs, y=ys, mode="lines", name="sectors",
                                 line={"color": "#999", "width": 1, "dash": "dash"},
                                 hoverinfo="skip"))
    truth, est, ok = result.true_positions, result.estimates, result.localized
    if result.links.nnz:
        upper = triu(result.links, k=1).tocoo()
        lx, ly = _segments(truth[upper.row], truth[upper.col])
        fig.add_trace(go.Scatter(x=lx, y=ly, mode="lines", name="sensor links",
                                 line={"color": "#ddd", "width": 0.6}, hoverinfo="skip",
                                 visible="legendonly"))
    if ok.any():
        ex, ey = _segments(truth[ok], est[ok])
        fig.add_trace(go.Scatter(x=ex, y=ey, mode="lines", name="error",
                                 line={"color": "#d62728", "width": 1}, hoverinfo="skip"))
    text = np.array(_sensor_text(result, frame), dtype=object)
    sensors = []  # drawn after the drones' paths and beacon points: on top of them
    sensors.append(go.Scatter(x=truth[ok, 0], y=truth[ok, 1], mode="markers",
                              name="sensor (true)", text=text[ok], hoverinfo="text",
                              marker={"symbol": "circle-open", "size": 8,
                                      "color": "#2ca02c"}))
    if (~ok).any():
        sensors.append(go.Scatter(x=truth[~ok, 0], y=truth[~ok, 1], mode="markers",
                                  name="unlocalized", text=text[~ok], hoverinfo="text",
                                  marker={"symbol": "square-open", "size": 10,
                                          "color": "black"}))
    sensors.append(go.Scatter(x=est[ok, 0], y=est[ok, 1], mode="markers", name="estimate",
                              text=text[ok], hoverinfo="text",
                              marker={"symbol": "x", "size": 6, "color": "#d62728"}))
    speed = float(result.scenario.get("speed_mps", 2.0))
    beacon_s = float(result.scenario.get("beacon_airtime_s", 20 * 8 / 250_000))
    paths = sorted(drone_paths(result).items())
    times = {d: flight_times_s(rows, speed, beacon_s) for d, rows in paths}
    t_end = max(float(t[-1]) for t in times.values())
    beacon_traces: list[int] = []
    for d, rows in paths:
        xy = np.array([(r[0], r[1]) for r in rows])
        t = times[d]
        colour = _DRONE_COLOURS[d % len(_DRONE_COLOURS)]
        fig.add_trace(go.Scatter(x=xy[:, 0], y=xy[:, 1], mode="lines", name=f"drone {d} path",
                                 line={"color": colour, "width": 1}, opacity=0.5,
                                 hoverinfo="skip", legendgroup=f"d{d}"))
        fig.add_trace(go.Scatter(
            x=xy[:, 0], y=xy[:, 1], mode="markers", name=f"drone {d} time",
            legendgroup=f"d{d}", showlegend=False,
            text=[f"drone {d}, step {k}, t = {t[k]:.1f} s, {r[2]}"
                  + ("" if r[3] is None else f", seeking {r[3]}") for k, r in enumerate(rows)],
            hoverinfo="text",
            marker={"size": 4, "color": t, "colorscale": "Viridis", "cmin": 0, "cmax": t_end,
                    "showscale": d == 0,
                    # above the plot, so that it never overlaps the legend on the right
                    "colorbar": {"title": {"text": "flight time (s)", "side": "top"},
                                 "orientation": "h", "x": 0.5, "xanchor": "center",
                                 "y": 1.01, "yanchor": "bottom", "len": 0.5,
                                 "thickness": 10}}))
        b = np.array([r[2] == "beacon" for r in rows])
        order = np.cumsum(b)
        fig.add_trace(go.Scatter(
            x=xy[b, 0], y=xy[b, 1], mode="markers", name=f"drone {d} beacon points",
            legendgroup=f"d{d}",
            text=[f"beacon {order[k]} of drone {d}, t = {t[k]:.1f} s"
                  + ("" if rows[k][3] is None else f", seeking {rows[k][3]}")
                  for k in np.flatnonzero(b)],
            hoverinfo="text",
            # small and translucent, under the sensors: at 700 sensors they buried them
            opacity=BEACON_OPACITY,
            marker={"symbol": "diamond", "size": 5, "color": t[b], "colorscale": "Viridis",
                    "cmin": 0, "cmax": t_end, "line": {"color": colour, "width": 0.5}}))
        beacon_traces.append(len(fig.data) - 1)
        fig.add_trace(go.Scatter(x=[xy[0, 0]], y=[xy[0, 1]], mode="markers",
                                 name=f"drone {d} start", legendgroup=f"d{d}",
                                 hoverinfo="name",
                                 marker={"symbol": "triangle-up", "size": 12, "color": colour}))
        fig.add_trace(go.Scatter(x=[xy[-1, 0]], y=[xy[-1, 1]], mode="markers",
                                 name=f"drone {d} end", legendgroup=f"d{d}", hoverinfo="name",
                                 marker={"symbol": "square", "size": 11, "color": colour,
                                         "line": {"color": "black", "width": 1}}))
    for trace in sensors:
        fig.add_trace(trace)
    _animate(fig, paths, times, t_end)
    _beacon_toggle(fig, beacon_traces)
    title = (f"{result.planner}: {result.sensors} sensors, {result.drones} drone(s), seed "
             f"{result.seed}; localized {100 * result.localized_ratio:.1f} %, RMSE "
             + ("n/a" if not np.isfinite(result.rmse_m) else f"{result.rmse_m:.3f} m")
             + f", path {result.path_length_m:.0f} m, {result.beacon_points} beacons")
    fig.update_layout(title={"text": title, "font": {"size": 13}}, template="plotly_white",
                      xaxis={"title": "x (m, east)"},
                      yaxis={"title": "y (m, north)", "scaleanchor": "x", "scaleratio": 1},
                      legend={"x": 1.02, "y": 1, "xanchor": "left"},
                      margin={"l": 60, "r": 20, "t": 110, "b": 120}, height=850)
    return fig


#: Opacity of the beacon points, so that the sensors stay visible through them.
BEACON_OPACITY = 0.35


def _beacon_toggle(fig: Any, traces: list[int]) -> None:
    """Buttons above the plot that show or hide every beacon point at once."""
    fig.update_layout(updatemenus=[*fig.layout.updatemenus, {
        "type": "buttons", "direction": "right", "x": 0.0, "xanchor": "left", "y": 1.12,
        "yanchor": "bottom", "showactive": True, "buttons": [
            {"label": "beacon points: show", "method": "restyle",
             "args": [{"visible": True}, traces]},
            {"label": "hide", "method": "restyle", "args": [{"visible": False}, traces]}]}])


def _animate(fig: Any, paths: list[tuple[int, list[Any]]], times: dict[int, np.ndarray],
             t_end: float) -> None:
    """A marker per drone that moves along its path: frames, a slider, play / pause."""
    import plotly.graph_objects as go

    first = len(fig.data)
    for d, rows in paths:
        fig.add_trace(go.Scatter(x=[rows[0][0]], y=[rows[0][1]], mode="markers",
                                 name="drone now (play)", hoverinfo="name", showlegend=d == 0,
                                 marker={"symbol": "star", "size": 16, "color": "gold",
                                         "line": {"color": "black", "width": 1}}))
    count = max(2, min(MAX_FRAMES, max(len(r) for _, r in paths)))
    ticks = np.linspace(0.0, t_end, count)
    frames, steps = [], []
    for k, now in enumerate(ticks):
        data = []
        for d, rows in paths:
            i = int(np.searchsorted(times[d], now, side="right") - 1)
            data.append(go.Scatter(x=[rows[i][0]], y=[rows[i][1]]))
        name = f"f{k}"
        frames.append(go.Frame(data=data, traces=list(range(first, first + len(paths))),
                               name=name))
        steps.append({"method": "animate", "label": f"{now:.0f} s",
                      "args": [[name], {"mode": "immediate", "frame": {"duration": 0,
                                                                       "redraw": False},
                                        "transition": {"duration": 0}}]})
    fig.frames = frames
    play = {"frame": {"duration": 80, "redraw": False}, "fromcurrent": True,
            "transition": {"duration": 0}}
    fig.update_layout(
        updatemenus=[{"type": "buttons", "direction": "left", "x": 0, "y": -0.08,
                      "xanchor": "left", "yanchor": "top", "showactive": False,
                      "buttons": [{"label": "play", "method": "animate",
                                   "args": [None, play]},
                                  {"label": "pause", "method": "animate",
                                   "args": [[None], {"mode": "immediate",
                                                     "frame": {"duration": 0}}]}]}],
        sliders=[{"active": 0, "x": 0.12, "y": -0.06, "len": 0.85, "steps": steps,
                  "currentvalue": {"prefix": "flight time: "}, "pad": {"t": 10}}])


def viewer_html(result: MissionResult, *, frame: LocalFrame | None = None) -> str:
    """The viewer as one self-contained HTML page (plotly.js embedded, no network)."""
    fig = viewer_figure(result, frame=frame)
    return str(fig.to_html(include_plotlyjs=True, full_html=True, div_id="sedmag-mission",
                           config={"responsive": True, "displaylogo": False}))
