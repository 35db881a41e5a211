"""`sedmag reproduce quick` end to end (CI runs it), and the report's parts."""

import json
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from contract import HANG_GUARD_S
from sedmag.study import load_study
from sedmag.study.aggregate import Point
from sedmag.study.claims import evaluate_claim
from sedmag.study.figures import figure_bytes
from sedmag.study.files import study_path
from sedmag.study.report import REPORT_SECTIONS, figure_markdown
from sedmag.study.stats import BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, mean_interval
from sedmag.study.tasks import ROW_SCHEMA


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("quick")
    proc = subprocess.run([sys.executable, "-m", "sedmag", "reproduce", "quick", "--out",
                           str(out), "--format", "pdf"], capture_output=True, text=True,
                          timeout=HANG_GUARD_S)
    assert proc.returncode == 0, proc.stderr
    return out, proc


def test_quick_reproduction_writes_every_section(quick_report):
    out, proc = quick_report
    study = load_study("quick")
    text = (out / "report.md").read_text()
    stored = pd.read_parquet(out / "store" / "missions.parquet")
    assert text.startswith(f"# {study.title}")
    for heading in REPORT_SECTIONS:
        assert heading in text
    assert "t(0.975, n-1)" in text and "Clopper-Pearson" in text
    for fig in study.figures:
        assert f"## {fig.paper}: {fig.title}" in text
        section = text.split(f"## {fig.paper}: {fig.title}")[1].split("\n## ")[0]
        assert "### Our table" in section and "### The paper's claim and ours" in section
        assert f"(figures/{fig.id}.png)" in section
        assert "n = 3 fields (seeds) per point" in section
        numbered = any(c.check and c.check["kind"] in ("at_most", "between", "relative_below")
                       for c in fig.claims)
        assert ('shaded bands labelled "paper"' in section) == numbered, fig.id
        for claim in fig.claims:
            line = next(x for x in section.splitlines() if x.startswith(f"| {claim.text} |"))
            verdict = line.rstrip(" |").rsplit("| ", 1)[1]
            assert verdict.split(":")[0] == _rule(claim.check, stored, fig), claim.text
            assert "n = 3 < 10" in verdict  # 3 seeds: below MIN_N, whatever the interval
        _assert_table_is_the_stored_rows(section, fig, stored)
        for label in fig.series:
            assert label in section.split("### Our table")[1].split("###")[0]
        assert (out / "figures" / f"{fig.id}.png").read_bytes()[:4] == b"\x89PNG"
        assert (out / "figures" / f"{fig.id}.pdf").read_bytes()[:5] == b"%PDF-"
    assert "### Paired comparisons" in text
    assert b"<svg" in (out / "figures" / "energy.svg").read_bytes()[:400]  # file = .svg
    assert "24 of 24 missions" in proc.stdout and "missions/s" in proc.stdout


def _stored_points(df, fig):
    """(series, x) -> the values of fig.y per seed, and the pooled counts, from the store."""
    df = df[df["series"].isin(fig.series)]
    return {(s, float(x)): g.sort_values("seed") for (s, x), g in df.groupby(["series", fig.x])}


def _stored_interval(g, y):
    """The interval of one point, computed here from the stored rows (not by sedmag)."""
    if y == "failure_ratio":
        k, n = int(g["unlocalized"].sum()), int(g["sensors"].sum())
        ci = stats.binomtest(k, n).proportion_ci(method="exact")
        return k / n, ci.low, ci.high
    v = np.sort(g[y].to_numpy(dtype=float))  # the documented resampling: sorted values
    means = v[np.random.default_rng(BOOTSTRAP_SEED).integers(
        0, v.size, size=(BOOTSTRAP_RESAMPLES, v.size))].mean(axis=1)
    return v.mean(), *np.quantile(means, [0.025, 0.975])


def _rule(check, df, fig):
    """The verdict word of the documented rule (docs/studies.md, "Verdicts") applied to the
    intervals of the stored rows: within -> holds, no overlap -> differs, else (or n < 10)
    inconclusive; sign claims on the paired-difference Student-t interval."""
    pts, words = _stored_points(df, fig), []
    for s in check["series"]:
        for (label, x), g in pts.items():
            if label != s:
                continue
            if len(g) < 10:
                words.append("inconclusive")
                continue
            if check["kind"] in ("at_most", "between"):
                tol = check.get("tolerance", 0)
                low = check.get("low", -np.inf) - tol
                high = check.get("value", check.get("high", np.inf)) + tol
                _, lo, hi = _stored_interval(g, fig.y)
                words.append("holds" if low <= lo and hi <= high else
                             "differs" if hi < low or lo > high else "inconclusive")
            else:
                b = pts[(check["than"], x)].set_index("seed")[fig.y]
                d = (g.set_index("seed")[fig.y] - b).dropna().to_numpy()
                half = stats.t.ppf(0.975, d.size - 1) * d.std(ddof=1) / np.sqrt(d.size)
                lo, hi = sorted(-(d.mean() + e) for e in (-half, half)) \
                    if check["kind"] == "below" else (d.mean() - half, d.mean() + half)
                words.append("holds" if lo > 0 else "differs" if hi <= 0 else "inconclusive")
    for word in ("differs", "inconclusive"):
        if word in words:
            return word
    return "holds"


def _assert_table_is_the_stored_rows(section, fig, df):
    """Every cell of "Our table" is the mean (pooled ratio) and interval of the stored rows
    at the precision printed."""
    lines = [x for x in section.split("### Our table")[1].split("###")[0].splitlines()
             if x.startswith("| ") and not x.startswith("|---")]
    labels = [c.strip() for c in lines[0].strip("|").split("|")][1:]
    scale = 100.0 if fig.y in ("failure_ratio", "localized_ratio") else 1.0
    pts, checked = _stored_points(df, fig), 0
    for line in lines[1:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        for label, cell in zip(labels, cells[1:], strict=True):
            printed = [float(t) for t in re.findall(r"-?\d+\.\d+", cell)]
            expected = [scale * v for v in _stored_interval(pts[(label, float(cells[0]))],
                                                          fig.y)]
            digits = len(re.search(r"\.(\d+)", cell).group(1))
            assert printed == pytest.approx(expected, abs=0.51 * 10 ** -digits), (label, cell)
            checked += 1
    assert checked == len(pts) > 0


def test_verdicts_follow_the_rule_on_the_stored_intervals_at_n_of_12(quick_report):
    """The stored rows under four seed offsets each (n = 12 >= MIN_N): the verdicts are the
    documented rule's, and they are not all inconclusive."""
    out, _ = quick_report
    study = load_study("quick")
    df = pd.read_parquet(out / "store" / "missions.parquet")
    big = pd.concat([df.assign(seed=df["seed"] + 100 * k) for k in range(4)],
                    ignore_index=True)
    rows = big.to_dict("records")
    seen = set()
    for fig in study.figures:
        section = figure_markdown(study, fig, rows, "f.png")
        for claim in fig.claims:
            line = next(x for x in section.splitlines() if x.startswith(f"| {claim.text} |"))
            verdict = line.rstrip(" |").rsplit("| ", 1)[1].split(":")[0]
            assert verdict == _rule(claim.check, big, fig), claim.text
            seen.add(verdict)
        _assert_table_is_the_stored_rows(section, fig, big)
    assert len(seen) >= 2, seen


def test_quick_store_opens_in_pandas_with_the_schema(quick_report):
    out, _ = quick_report
    df = pd.read_parquet(out / "store" / "missions.parquet")
    assert list(df.columns) == [n for n, _, _ in ROW_SCHEMA]
    assert len(df) == 24 and df["task_id"].is_unique
    assert set(df["series"]) == {"SEDMAG", "SSEDMAG-reduced", "DREAMS", "Zcurve"}
    manifest = json.loads((out / "store" / "manifest.json").read_text())
    assert manifest["study"] == "quick" and manifest["sessions"]


def test_rerun_of_a_complete_store_runs_nothing_and_redraws(quick_report):
    out, _ = quick_report
    proc = subprocess.run([sys.executable, "-m", "sedmag", "reproduce", "quick", "--out",
                           str(out), "--quiet"], capture_output=True, text=True,
                           timeout=HANG_GUARD_S)
    assert proc.returncode == 0 and "missions/s" not in proc.stdout
    proc = subprocess.run([sys.executable, "-m", "sedmag", "reproduce", "quick", "--out",
                           str(out), "--report-only"], capture_output=True, text=True,
                          timeout=HANG_GUARD_S)
    assert proc.returncode == 0 and "24 of 24 missions" in proc.stdout


def test_a_changed_study_is_refused_for_an_existing_store(quick_report, tmp_path):
    out, _ = quick_report
    f = tmp_path / "quick.toml"
    f.write_text(study_path("quick").read_text().replace("seeds = 3", "seeds = 4"))
    proc = subprocess.run([sys.executable, "-m", "sedmag", "reproduce", str(f), "--out",
                           str(out), "--quiet"], capture_output=True, text=True,
                           timeout=HANG_GUARD_S)
    assert proc.returncode == 1 and proc.stderr.count("\n") == 1
    assert "another definition" in proc.stderr and "--restart" in proc.stderr


@pytest.mark.parametrize("name, magic", [("f.png", b"\x89PNG"), ("f.pdf", b"%PDF-"),
                                         ("f.svg", b"<?xml")])
def test_a_figure_name_gives_its_format(name, magic):
    pts = {"A": [Point("A", 1.0, mean_interval([1.0, 2.0]), {0: 1.0, 1: 2.0})]}
    assert figure_bytes(pts, "density_per_m2", "energy_j", name).startswith(magic)


def _points(values_a, values_b):
    """Each list of values repeated to 12 seeds (MIN_N is 10)."""
    out = {}
    for label, values in (("A", values_a), ("B", values_b)):
        out[label] = [Point(label, float(x), mean_interval(list(v) * 4),
                            dict(enumerate(list(v) * 4))) for x, v in values.items()]
    return out


def test_claim_verdicts_are_computed_from_the_data():
    lower = _points({1: [1.0, 1.1, 0.9]}, {1: [2.0, 2.2, 1.9]})
    below = {"kind": "below", "series": ["A"], "than": "B"}
    assert evaluate_claim("A below B", below, lower, "x").verdict == "holds"
    assert evaluate_claim("B below A", {**below, "series": ["B"], "than": "A"}, lower,
                          "x").verdict.startswith("differs")
    noisy = _points({1: [1.0, 3.0, 0.5]}, {1: [2.0, 1.0, 2.0]})
    assert evaluate_claim("A below B", below, noisy, "x").verdict.startswith("inconclusive")
    at_most = {"kind": "at_most", "series": ["A"], "value": 1.1}
    assert evaluate_claim("A <= 1.1", at_most, lower, "x").verdict == "holds"
    assert evaluate_claim("A <= 0.5", {**at_most, "value": 0.5}, lower,
                          "x").verdict.startswith("differs")
    rel = {"kind": "relative_below", "series": ["A"], "than": "B", "low": 0.4, "high": 0.6}
    assert evaluate_claim("A 40-60 % below", rel, lower, "x").verdict == "holds"
    assert evaluate_claim("A 0-10 % below", {**rel, "high": 0.1, "low": 0.0}, lower,
                          "x").verdict.startswith("differs")
    grows = _points({1: [1.0, 1.1, 0.9], 2: [3.0, 3.1, 2.9]}, {1: [1.0], 2: [1.0]})
    assert evaluate_claim("A grows", {"kind": "increasing", "series": ["A"]}, grows,
                          "x").verdict == "holds"
    assert evaluate_claim("flat", None, grows, "x").verdict == "not checked automatically"
