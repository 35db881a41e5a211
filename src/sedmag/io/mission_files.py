"""Every mission output file, rendered in memory and written together.

:func:`mission_outputs` renders the requested files to ``(path, content)`` pairs;
:func:`save_mission` writes them with :func:`sedmag.io.commit.commit_files` (all complete,
or none changed). The CLI's ``sedmag run`` uses the same two functions, so each option
has its Python equivalent::

    from sedmag.field.frame import LocalFrame
    from sedmag.io.mission_files import save_mission
    save_mission(result, frame=LocalFrame(52.2053, 0.1218), wpl="m.waypoints",
                 kml="m.kml", html="m.html")
"""

from __future__ import annotations

from pathlib import Path

from sedmag.core.errors import ConfigError
from sedmag.field.frame import LocalFrame
from sedmag.io.commit import commit_files
from sedmag.io.flight import DEFAULT_MAX_ITEMS
from sedmag.world.results import MissionResult

__all__ = ["GEO_OUTPUTS", "mission_outputs", "save_mission"]

#: Outputs that need a geographic frame (an origin), by keyword.
GEO_OUTPUTS = ("estimates_geojson", "path_geojson", "wpl", "qgc_plan", "kml")

Output = tuple[str | Path, str | bytes]


def mission_outputs(result: MissionResult, *, frame: LocalFrame | None = None,
                    json: str | Path | None = None, trace: str | Path | None = None,
                    estimates_geojson: str | Path | None = None,
                    path_geojson: str | Path | None = None, wpl: str | Path | None = None,
                    qgc_plan: str | Path | None = None, kml: str | Path | None = None,
                    html: str | Path | None = None, max_items: int | None = DEFAULT_MAX_ITEMS,
                    beacon_as_loiter: bool = False) -> list[Output]:
    """Render the requested files of ``result`` (nothing is written).

    Parameters
    ----------
    frame : the local frame's origin on the Earth; required by the geographic outputs
        (GeoJSON, WPL, ``.plan``, KML), optional for ``html`` (adds lat/lon to hover text).
    json, trace : the metrics JSON and trace CSV.
    estimates_geojson, path_geojson : :mod:`sedmag.io.geo`.
    wpl, qgc_plan, kml : :mod:`sedmag.io.flight` (WPL and ``.plan``: one file per drone
        and leg, :func:`~sedmag.io.flight.flight_files`).
    max_items, beacon_as_loiter : the WPL and ``.plan`` items per file (``None``: no
        limit) and the beacon items (:mod:`sedmag.io.flight`).
    html : the interactive viewer, :mod:`sedmag.io.viewer`.

    Raises
    ------
    ConfigError
        If a geographic output is asked for without a frame.
    """
    asked = {"estimates_geojson": estimates_geojson, "path_geojson": path_geojson,
             "wpl": wpl, "qgc_plan": qgc_plan, "kml": kml}
    if frame is None and any(v is not None for v in asked.values()):
        names = ", ".join("--" + k.replace("_", "-") for k, v in asked.items() if v is not None)
        raise ConfigError(f"{names} need geographic coordinates: give --origin LAT,LON "
                          f"or --region-geojson FILE")
    out: list[Output] = []
    if json is not None:
        out.append((json, result.metrics_json()))
    if trace is not None:
        out.append((trace, result.trace_csv()))
    if frame is not None:
        from sedmag.io import flight, geo

        if estimates_geojson is not None:
            out.append((estimates_geojson, geo.estimates_geojson(result, frame)))
        if path_geojson is not None:
            out.append((path_geojson, geo.path_geojson(result, frame)))
        for target, kind in ((wpl, "wpl"), (qgc_plan, "qgc_plan")):
            if target is not None:
                out += flight.flight_files(result, frame, target, kind, max_items=max_items,
                                           beacon_as_loiter=beacon_as_loiter)
        if kml is not None:
            out.append((kml, flight.kml_text(result, frame)))
    if html is not None:
        from sedmag.io.viewer import viewer_html

        out.append((html, viewer_html(result, frame=frame)))
    return out


def save_mission(result: MissionResult, **paths_and_frame: object) -> None:
    """Render (:func:`mission_outputs`, same keywords) and write all files together."""
    commit_files(mission_outputs(result, **paths_and_frame))  # type: ignore[arg-type]
