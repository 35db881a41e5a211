"""The results tables of the docs, regenerated from shipped studies.

A docs page marks each generated table with a pair of HTML comments::

    <!-- results:NAME -->
    ... (rewritten, never edit by hand) ...
    <!-- /results:NAME -->

``sedmag reproduce --docs`` (``make docs-results``) runs the missions of
:data:`DOCS_STUDIES` that their resumable stores lack, exports each study's rows to
``docs/results-data/STUDY.csv`` (the columns :data:`DATA_COLUMNS`, no wall times, so the
file is the same on every run), and rewrites the text between every pair of markers from
those files (:mod:`sedmag.study.docs_tables`). ``--report-only`` renders from the
committed files alone; ``--check`` reports the tables whose text differs and changes
nothing. A test renders every table from the committed rows and compares (fast), and a
slow test re-runs a seeded sample of the missions and compares them with the rows.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from sedmag.core.errors import SedmagError

__all__ = ["DATA_COLUMNS", "DATA_DIR", "DOCS_PAGES", "DOCS_STUDIES", "DocsError", "MARKER",
           "data_csv", "data_row", "read_data", "render_page", "rendered_pages", "stale_tables"]

#: The studies the docs tables come from, in the order they are run.
DOCS_STUDIES = ("docs-one", "docs-six", "docs-balancing", "docs-multi")
#: The pages that hold generated tables (relative to the docs directory).
DOCS_PAGES = ("results.md", "multidrone.md", "baselines.md")
#: Where the rows are committed, relative to the docs directory.
DATA_DIR = "results-data"

#: Columns of the committed rows: the mission's identity and every metric a table reads.
DATA_COLUMNS: tuple[tuple[str, type], ...] = (
    ("task_id", str), ("series", str), ("planner", str), ("seed", int), ("sensors", int),
    ("density_per_m2", float), ("drones", int), ("layout", str), ("unlocalized", int),
    ("rmse_m", float), ("max_error_m", float), ("crlb_rmse_m", float),
    ("beacons_per_sensor", float), ("beacon_points", int), ("path_length_m", float),
    ("energy_j", float), ("latency_s", float), ("drone_busy_mean_s", float))

#: One generated block: the name, then everything up to the closing marker of that name.
MARKER = re.compile(r"(<!-- results:(?P<name>[\w-]+) -->\n)(?P<body>.*?)"
                    r"(<!-- /results:(?P=name) -->)", re.S)
_ANY_MARKER = re.compile(r"<!-- (/?)results:([\w-]+) -->")


class DocsError(SedmagError):
    """A docs page whose markers cannot be used, or rows that are missing."""


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def data_row(row: Mapping[str, Any]) -> dict[str, Any]:
    """A store row's values of :data:`DATA_COLUMNS`; ``drone_busy_mean_s`` is the mean
    over drones of each drone's busy time, its latency less its ground-station waits
    (``per_drone``), against which ``latency_s``, the slowest drone's, measures the
    imbalance between drones."""
    import json

    out = {name: row.get(name) for name, _ in DATA_COLUMNS}
    drones = json.loads(row["per_drone"]) if row.get("per_drone") else []
    try:
        busy = [float(d["latency_s"]) - float(d.get("wait_s") or 0.0) for d in drones]
    except (KeyError, TypeError, ValueError):
        busy = []
    out["drone_busy_mean_s"] = sum(busy) / len(busy) if busy else None
    return out


def data_csv(rows: Sequence[Mapping[str, Any]]) -> str:
    """The rows as CSV text (the columns :data:`DATA_COLUMNS`; floats in their shortest
    round-trip form, so reading them back gives the same numbers)."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow([name for name, _ in DATA_COLUMNS])
    for r in rows:
        d = data_row(r)
        w.writerow([_cell(d[name]) for name, _ in DATA_COLUMNS])
    return out.getvalue()


def _parse(text: str, source: str) -> list[dict[str, Any]]:
    reader = csv.DictReader(io.StringIO(text))
    names = [n for n, _ in DATA_COLUMNS]
    if reader.fieldnames != names:
        raise DocsError(f"{source}: expected the columns {', '.join(names)}")
    out = []
    for line in reader:
        row: dict[str, Any] = {}
        for name, kind in DATA_COLUMNS:
            v = line[name]
            row[name] = None if v == "" else kind(v)
        row["failure_ratio"] = row["unlocalized"] / row["sensors"]
        out.append(row)
    return out


def read_data(data_dir: str | Path) -> dict[str, list[dict[str, Any]]]:
    """The committed rows of every docs study, by study name."""
    data_dir = Path(data_dir)
    out = {}
    for name in DOCS_STUDIES:
        path = data_dir / f"{name}.csv"
        try:
            text = path.read_text(encoding="utf-8")
        except OSError:
            raise DocsError(f"{path}: missing; run `sedmag reproduce --docs` to make it") \
                from None
        out[name] = _parse(text, str(path))
    return out


def render_page(text: str, tables: Mapping[str, Callable[[], str]], source: str) -> str:
    """``text`` with the body of every marked block replaced by its table.

    Raises
    ------
    DocsError
        For a block with no table of that name, an opening marker without its closing
        one (or the reverse), or a block inside another.
    """
    opened = [m.group(2) for m in _ANY_MARKER.finditer(text) if not m.group(1)]
    closed = [m.group(2) for m in _ANY_MARKER.finditer(text) if m.group(1)]
    blocks = [m.group("name") for m in MARKER.finditer(text)]
    if sorted(opened) != sorted(blocks) or sorted(closed) != sorted(blocks):
        raise DocsError(f"{source}: a results marker has no partner (opened: "
                        f"{', '.join(opened) or 'none'}; closed: {', '.join(closed) or 'none'})")
    for name in blocks:
        if name not in tables:
            raise DocsError(f"{source}: no table named {name!r} (known: "
                            + ", ".join(sorted(tables)) + ")")

    def body(m: re.Match[str]) -> str:
        return m.group(1) + tables[m.group("name")]().rstrip("\n") + "\n" + m.group(4)

    return MARKER.sub(body, text)


def rendered_pages(docs_dir: str | Path, data: Mapping[str, Sequence[Mapping[str, Any]]]
                   ) -> dict[Path, tuple[str, str]]:
    """Per docs page: (its text now, its text with every table rendered from ``data``)."""
    from sedmag.study.docs_tables import docs_tables

    tables = docs_tables(data)
    out = {}
    for page in DOCS_PAGES:
        path = Path(docs_dir) / page
        try:
            old = path.read_text(encoding="utf-8")
        except OSError:
            raise DocsError(f"{path}: missing (run from the repository's root, or give "
                            f"--docs-dir)") from None
        out[path] = (old, render_page(old, tables, str(path)))
    return out


def stale_tables(old: str, new: str) -> list[str]:
    """Names of the blocks whose body differs between two renderings of one page."""
    a = {m.group("name"): m.group("body") for m in MARKER.finditer(old)}
    b = {m.group("name"): m.group("body") for m in MARKER.finditer(new)}
    return sorted(n for n in b if a.get(n) != b[n])
