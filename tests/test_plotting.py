"""The static mission plot: flight order, start and end markers, legend off the data."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from sedmag import Scenario, get_planner, run_mission  # noqa: E402
from sedmag.io.plots import plot_mission  # noqa: E402


def test_plot_shows_flight_order_and_end_and_keeps_the_legend_outside():
    result = run_mission(Scenario(sensors=80, drones=2), get_planner("zcurve"), seed=0)
    fig = plt.figure(figsize=(8, 8), layout="constrained")
    ax = plot_mission(result, fig.add_subplot())
    fig.canvas.draw()
    labels = ax.get_legend_handles_labels()[1]
    assert "start" in labels and "end" in labels
    paths = [c for c in ax.collections if isinstance(c, LineCollection)
             and c.get_array() is not None]
    assert len(paths) == 2  # one per drone, coloured by flight time
    for c in paths:
        t = np.asarray(c.get_array())
        assert len(t) == len([r for r in result.trace if r.drone == paths.index(c)]) - 1
        assert np.all(np.diff(t) >= 0) and t[-1] > t[0]
    legend = ax.get_legend().get_window_extent()
    assert not legend.overlaps(ax.get_window_extent())  # off the data
    plt.close(fig)


def test_a_multi_drone_plot_names_each_drone_and_draws_its_sector():
    result = run_mission(Scenario(sensors=80, drones=3), get_planner("ssedmag"), seed=0)
    fig = plt.figure(figsize=(8, 8))
    ax = plot_mission(result, fig.add_subplot())
    labels = ax.get_legend_handles_labels()[1]
    for d, stats in enumerate(result.per_drone):
        assert f"drone {d}: {stats.path_length_m:.0f} m, {stats.beacon_points} beacons, " \
               f"{stats.latency_s:.0f} s" in labels
    dotted = [line for line in ax.get_lines() if line.get_linestyle() == ":"]
    assert len(dotted) == 3  # one outline per sector
    plt.close(fig)


def test_energies_read_in_kj_and_wh_above_10_kj():
    from sedmag.io.plots import format_energy

    assert format_energy(752700.7) == "752.7 kJ (209.1 Wh)"
    assert format_energy(9999.94) == "9999.9 J"
    assert format_energy(10_000.0) == "10.0 kJ (2.8 Wh)"
    assert format_energy(float("nan")) == "n/a"


def test_a_geographic_mission_is_drawn_in_degrees_with_a_scale_bar_and_north():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    from sedmag import Scenario, get_planner, run_mission
    from sedmag.field.frame import LocalFrame
    from sedmag.io.plots import plot_mission

    origin = (52.2053, 0.1218)
    result = run_mission(Scenario(sensors=40, region=((0.0, 0.0), (200.0, 0.0), (200.0, 150.0),
                                                      (0.0, 150.0)), origin=origin),
                         get_planner("zcurve"), seed=1)
    fig, ax = plt.subplots()
    plot_mission(result, ax)
    fig.canvas.draw()
    assert ax.get_xlabel().startswith("longitude") and ax.get_ylabel().startswith("latitude")
    frame = LocalFrame(*origin)
    y0, y1 = ax.get_ylim()
    fmt = ax.xaxis.get_major_formatter()
    lon = float(fmt(100.0, 0))
    assert lon == pytest.approx(float(frame.to_wgs84(100.0, (y0 + y1) / 2)[0]), abs=1e-5)
    lat = float(ax.yaxis.get_major_formatter()(0.0, 0))
    assert lat == pytest.approx(origin[0], abs=1e-5)
    bars = [a for a in ax.artists if isinstance(a, AnchoredSizeBar)]
    assert len(bars) == 1 and bars[0].txt_label.get_text() in ("50 m", "20 m", "100 m")
    assert any(t.get_text() == "N" for t in ax.texts)
    plt.close(fig)
    fig, ax = plt.subplots()  # a planar mission stays in metres
    plot_mission(run_mission(Scenario(sensors=40), get_planner("zcurve"), seed=1), ax)
    assert ax.get_xlabel() == "x (m)" and not ax.artists
    plt.close(fig)


def test_a_basemap_is_refused_clearly_without_contextily_or_a_frame(tmp_path, capsys):
    import importlib.util

    from sedmag.cli import main

    if importlib.util.find_spec("contextily") is not None:
        pytest.skip("contextily is installed: the refusal cannot be seen")
    png = tmp_path / "m.png"
    for args, needle in ((["--origin", "52.2,0.12", "--plot", str(png)], "contextily"),
                         (["--plot", str(png)], "geographic"),
                         (["--origin", "52.2,0.12"], "--plot")):
        with pytest.raises(SystemExit) as exc:
            main(["run", "--sensors", "30", "--region-size", "40", "--basemap", *args])
        err = capsys.readouterr().err.strip()
        assert exc.value.code == 2 and err.count("\n") == 0 and needle in err
        assert not png.exists()
