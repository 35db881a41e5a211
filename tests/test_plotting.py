"""The static mission plot: flight order, start and end markers, legend off the data."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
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
