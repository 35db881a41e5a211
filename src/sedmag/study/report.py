"""The study report: ``DIR/report.md`` with, per figure, our figure, our table, the
paper's claims beside our numbers and a verdict, and the paired comparisons.

Everything is rendered first and written together (temporary files, then renames), so a
report is either complete or unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sedmag.io.commit import commit_files
from sedmag.study.aggregate import NONNEGATIVE_METRICS, RATIO_METRICS, Point, figure_points
from sedmag.study.claims import evaluate_claim, paper_bands
from sedmag.study.figures import AXIS_LABELS, PERCENT_METRICS, figure_bytes
from sedmag.study.spec import FigureSpec, Study
from sedmag.study.stats import METHODS_TEXT, Interval, paired_comparison

__all__ = ["REPORT_SECTIONS", "build_report", "figure_markdown"]

#: Headings every report has (the CI checks them).
REPORT_SECTIONS = ("## Provenance", "## Statistical methods")


def interval_cell(iv: Interval, metric: str) -> str:
    scale, unit = (100.0, " %") if metric in PERCENT_METRICS else (1.0, "")
    if not math.isfinite(iv.estimate):
        return "n/a"
    digits = 3 if abs(iv.estimate * scale) < 10 else 1
    if not math.isfinite(iv.low):
        return f"{iv.estimate * scale:.{digits}f}{unit} (n = {iv.n})"
    return (f"{iv.estimate * scale:.{digits}f} [{iv.low * scale:.{digits}f}, "
            f"{iv.high * scale:.{digits}f}]{unit}")


def _table(points: Mapping[str, Sequence[Point]], fig: FigureSpec) -> str:
    xs = sorted({p.x for pts in points.values() for p in pts})
    head = [AXIS_LABELS.get(fig.x, fig.x)] + list(points)
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for x in xs:
        cells = [f"{x:g}"]
        for label in points:
            p = next((p for p in points[label] if p.x == x), None)
            cells.append("—" if p is None else interval_cell(p.interval, fig.y))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _pairs(fig: FigureSpec) -> list[tuple[str, str]]:
    out = list(fig.pairs)
    for claim in fig.claims:
        if claim.check and "than" in claim.check:
            out += [(s, claim.check["than"]) for s in claim.check["series"]
                    if (s, claim.check["than"]) not in out]
    return out


def _paired_table(points: Mapping[str, Sequence[Point]], fig: FigureSpec) -> str:
    pairs = _pairs(fig)
    if not pairs:
        return ""
    scale = 100.0 if fig.y in PERCENT_METRICS else 1.0
    unit = " (percentage points)" if fig.y in PERCENT_METRICS else ""
    lines = [f"Paired differences a − b of {AXIS_LABELS.get(fig.y, fig.y)}{unit} on the "
             f"same fields (same grid point and seed), Student-t 95 % interval, and how "
             f"many seeds a is lower / higher / equal:", "",
             f"| {AXIS_LABELS.get(fig.x, fig.x)} | a | b | a − b [95 % CI] | relative | "
             f"a lower / higher / tie |", "|---|---|---|---|---|---|"]
    for a, b in pairs:
        base = {p.x: p for p in points.get(b, [])}
        for p in points.get(a, []):
            if p.x not in base:
                continue
            c = paired_comparison(p.values, base[p.x].values)
            d = c.difference
            diff = ("n/a" if not math.isfinite(d.estimate) else
                    f"{d.estimate * scale:.4g}" + ("" if not math.isfinite(d.low) else
                                                   f" [{d.low * scale:.4g}, "
                                                   f"{d.high * scale:.4g}]"))
            rel = "n/a" if not math.isfinite(c.relative) else f"{100 * c.relative:+.1f} %"
            lines.append(f"| {p.x:g} | {a} | {b} | {diff} | {rel} | "
                         f"{c.a_lower} / {c.a_higher} / {c.ties} |")
    return "\n".join(lines)


def figure_markdown(study: Study, fig: FigureSpec, rows: Sequence[Mapping[str, Any]],
                    image: str) -> str:
    """The report section of one figure (``image``: the PNG's path from the report)."""
    points = figure_points(rows, fig)
    n = sorted({len(p.values) for pts in points.values() for p in pts})
    method = ("Clopper-Pearson 95 % intervals of the pooled sensor count"
              if fig.y in RATIO_METRICS else "95 % percentile bootstrap intervals"
              if fig.y in NONNEGATIVE_METRICS else "Student-t 95 % intervals")
    where = "".join(f", {AXIS_LABELS.get(k, k)} = {v:g}" for k, v in fig.where.items())
    heading = f"## {fig.paper + ': ' if fig.paper else ''}{fig.title}"
    what = ("the pooled ratio over the point's fields" if fig.y in RATIO_METRICS
            else "the mean over the point's fields")
    bands = paper_bands(fig.claims, points)
    drawn = (" Dashed lines and shaded bands labelled \"paper\": the paper's claimed "
             "value or range." if bands else "")
    caption = (f"*{fig.title}{where}. Points: {what} (one mission per field), bars: "
               f"{method}; n = {', '.join(map(str, n)) or 0} fields (seeds) per point."
               f"{drawn}*")
    parts = [heading, "", f"![{fig.title}]({image})", "", caption, "", "### Our table", "",
             _table(points, fig), ""]
    parts += ["### The paper's claim and ours", ""]
    if fig.claims:
        parts += ["| paper's claim | ours | verdict |", "|---|---|---|"]
        verdicts = [evaluate_claim(c.text, c.check, points, fig.x, fig.y in PERCENT_METRICS)
                    for c in fig.claims]
        for r in verdicts:
            parts.append(f"| {r.text} | {r.ours} | {r.verdict} |")
        if study.docs and any(r.verdict != "holds" for r in verdicts):
            parts += ["", f"Where ours differs or is not checked automatically, the "
                          f"reasons and our reading are in `{study.docs}` of the sedmag "
                          f"repository."]
    else:
        parts.append("The paper states no claim for this figure.")
    paired = _paired_table(points, fig)
    if paired:
        parts += ["", "### Paired comparisons", "", paired]
    return "\n".join(parts) + "\n"


def build_report(study: Study, rows: Sequence[Mapping[str, Any]], out_dir: str | Path, *,
                 total: int, provenance: Mapping[str, Any], command: str,
                 formats: Sequence[str] = (), rate: str = "") -> Path:
    """Write ``out_dir/report.md`` and its figures (``out_dir/figures/``).

    Parameters
    ----------
    study : the study.
    rows : the store's rows.
    out_dir : the report's directory.
    total : the study's number of missions (a partial store is flagged).
    provenance : sedmag version and git commit.
    command : the command that reproduces the report.
    formats : extra figure formats (``"pdf"``, ``"svg"``) besides PNG.
    rate : a line on the run's speed, if any.

    Returns the report's path.
    """
    out = Path(out_dir)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    files: list[tuple[str | Path, str | bytes]] = []
    seeds = sorted({r["seed"] for r in rows})
    text = [f"# {study.title}", ""]
    if study.description:
        text += [study.description, ""]
    text += [f"Study `{study.name}` ({study.source}): {len(rows)} of {total} missions, "
             f"{len(study.series)} series, {len(study.grid_points())} grid points, "
             f"{len(study.seeds)} seeds per point. Reproduce with `{command}`.", ""]
    if len(rows) < total:
        text += [f"**Partial results**: {total - len(rows)} missions are missing; rerun "
                 f"the command to complete the store.", ""]
    text += ["## Provenance", "",
             f"- sedmag {provenance.get('sedmag_version')}, git commit "
             f"{provenance.get('git_commit') or 'unknown (not a git checkout)'}",
             "- results store: `store/missions.jsonl` (journal, one JSON object per "
             "mission) and `store/missions.parquet` (fixed schema, "
             "`pandas.read_parquet`); the study's definition and every run session are in "
             "`store/manifest.json`; each row carries its planner's full options, its "
             "scenario, seed and deployment-file hash",
             f"- seeds {seeds[0]}..{seeds[-1]}" if seeds else "- no missions yet"]
    if rate:
        text.append(f"- {rate}")
    text += ["", "## Statistical methods", "", METHODS_TEXT, ""]
    for fig in study.figures:
        png = Path(fig.file).with_suffix(".png").name
        points = figure_points(rows, fig)
        bands = paper_bands(fig.claims, points)
        files.append((out / "figures" / png, figure_bytes(points, fig.x, fig.y, png,
                                                          paper=bands)))
        names = {fig.file} | {str(Path(png).with_suffix("." + f)) for f in formats}
        for name in sorted(names - {png}):
            files.append((out / "figures" / name, figure_bytes(points, fig.x, fig.y, name,
                                                               paper=bands)))
        text.append(figure_markdown(study, fig, rows, f"figures/{png}"))
    files.append((out / "report.md", "\n".join(text)))
    commit_files(files)
    return out / "report.md"
