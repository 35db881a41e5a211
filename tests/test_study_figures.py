"""The study figures (sedmag.study.figures), read from the matplotlib Figure object:
distinct series styles, the paper's values drawn and labelled, one legend outside the
data, and what the bars are over how many fields."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from sedmag.study.aggregate import Point  # noqa: E402
from sedmag.study.claims import paper_bands  # noqa: E402
from sedmag.study.figures import DISTINCT_STYLES, plot_points, series_style  # noqa: E402
from sedmag.study.spec import Claim  # noqa: E402
from sedmag.study.stats import mean_interval, proportion_interval  # noqa: E402


def _points(n_series, xs=(0.01, 0.02, 0.03), seeds=3):
    out = {}
    for k in range(n_series):
        label = f"S{k}"
        out[label] = [Point(label, x, mean_interval([10.0 + k + 100 * x + d
                                                     for d in range(seeds)]),
                            {s: 1.0 for s in range(seeds)}) for x in xs]
    return out


def _figure(points, y="latency_s", claims=()):
    fig, ax = plt.subplots(figsize=(3.5, 3.4), layout="constrained")
    plot_points(points, "density_per_m2", y, ax, paper=paper_bands(claims, points))
    return fig, ax


def _styles(ax):
    return [(c.lines[0].get_color(), c.lines[0].get_marker(), c.lines[0].get_linestyle())
            for c in ax.containers]


def test_twelve_series_get_twelve_distinct_colour_marker_linestyle_triples():
    assert DISTINCT_STYLES == 12
    fig, ax = _figure(_points(12))
    styles = _styles(ax)
    assert len(styles) == 12 and len(set(styles)) == 12
    # and no colour or marker repeats either (grey print tells series apart by marker)
    assert len({s[0] for s in styles}) == 12 and len({s[1] for s in styles}) == 12
    assert len({series_style(k) for k in range(12)}) == 12
    plt.close(fig)


def test_a_figure_with_a_numbered_claim_draws_the_paper_labelled_paper():
    claims = [Claim("S0 under 12 s", {"kind": "at_most", "series": ["S0"], "value": 12.0}),
              Claim("S1 12 to 14 s", {"kind": "between", "series": ["S1"], "low": 12.0,
                                      "high": 14.0}),
              Claim("S1 above S0", {"kind": "above", "series": ["S1"], "than": "S0"})]
    fig, ax = _figure(_points(2), claims=claims)
    labels = ax.get_legend_handles_labels()[1]
    assert [t for t in labels if t.startswith("paper")] == ["paper: S0 under 12 s",
                                                           "paper: S1 12 to 14 s"]
    line = next(x for x in ax.lines if x.get_label() == "paper: S0 under 12 s")
    assert np.allclose(line.get_ydata(), 12.0) and line.get_color() == series_style(0)[0]
    band = next(c for c in ax.collections if c.get_label() == "paper: S1 12 to 14 s")
    assert isinstance(band, PolyCollection)
    ys = band.get_paths()[0].vertices[:, 1]
    assert ys.min() == pytest.approx(12.0) and ys.max() == pytest.approx(14.0)
    legend = fig.legends[0]
    assert "paper: S1 12 to 14 s" in [t.get_text() for t in legend.get_texts()]
    plt.close(fig)


def test_a_percent_claim_is_drawn_in_percent_and_a_relative_claim_around_its_baseline():
    pts = {"Z": [Point("Z", x, proportion_interval(1, 135), {s: 0.0 for s in range(10)})
                 for x in (0.01, 0.02)]}
    claim = Claim("Zcurve 2.5 % to 2.7 %", {"kind": "between", "series": ["Z"],
                                            "low": 0.025, "high": 0.027})
    fig, ax = _figure(pts, "failure_ratio", [claim])
    ys = ax.collections[0].get_paths()[0].vertices[:, 1]
    assert ys.min() == pytest.approx(2.5) and ys.max() == pytest.approx(2.7)
    plt.close(fig)
    pts = _points(2)
    claim = Claim("S1 7 % to 21 % below S0", {"kind": "relative_below", "series": ["S1"],
                                              "than": "S0", "low": 0.07, "high": 0.21})
    (band,) = paper_bands([claim], pts)
    base = [p.interval.estimate for p in pts["S0"]]
    assert band.low == pytest.approx([0.79 * b for b in base])
    assert band.high == pytest.approx([0.93 * b for b in base])
    fig, ax = _figure(pts, claims=[claim])
    assert "paper: S1 7 % to 21 % below S0" in ax.get_legend_handles_labels()[1]
    plt.close(fig)


def test_claims_without_numbers_draw_nothing():
    claims = [Claim("flat"), Claim("grows", {"kind": "increasing", "series": ["S0"]}),
              Claim("below", {"kind": "below", "series": ["S0"], "than": "S1"})]
    assert paper_bands(claims, _points(2)) == []


def test_one_legend_per_figure_outside_the_data_area():
    fig, ax = _figure(_points(12), claims=[Claim("S0 under 12 s", {
        "kind": "at_most", "series": ["S0"], "value": 12.0})])
    assert ax.get_legend() is None and len(fig.legends) == 1
    fig.canvas.draw()
    legend = fig.legends[0].get_window_extent()
    data = ax.get_window_extent()
    assert legend.y1 <= data.y0  # below the axes: it hides no point
    assert len(fig.legends[0].get_texts()) == 13
    plt.close(fig)


def test_the_title_says_what_the_bars_are_and_over_how_many_fields():
    fig, ax = _figure(_points(2, seeds=7))
    assert ax.get_title() == "mean ± 95 % CI, n = 7 fields per point"
    plt.close(fig)
    pts = {"Z": [Point("Z", 0.01, proportion_interval(0, 240), {0: 0.0, 1: 0.0})]}
    fig, ax = _figure(pts, "failure_ratio")
    assert ax.get_title() == "pooled ratio, 95 % Clopper-Pearson CI, n = 2 fields per point"
    plt.close(fig)
