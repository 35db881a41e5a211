"""``sedmag reproduce --docs``: run the docs studies into their resumable stores, commit
their rows to ``docs/results-data/`` and rewrite the marked results tables of the docs
(:mod:`sedmag.study.docs_results`)."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import click

__all__ = ["reproduce_docs"]


def reproduce_docs(out: Path, docs_dir: Path, *, workers: int, scheduler: str | None,
                   restart: bool, render_only: bool, check: bool, quiet: bool) -> None:
    """Run (unless ``render_only``), export, render; with ``check`` write nothing and exit
    1 when a table differs from its rows."""
    from sedmag.io.commit import commit_files
    from sedmag.study.docs_results import (
        DATA_DIR,
        DOCS_STUDIES,
        DocsError,
        data_csv,
        read_data,
        rendered_pages,
        stale_tables,
    )

    if workers < 1:
        raise click.UsageError(f"--workers {workers}: must be >= 1")
    if not docs_dir.is_dir():
        raise click.UsageError(f"--docs-dir {docs_dir}: not a directory (run from the "
                               f"repository's root)")
    data_dir = docs_dir / DATA_DIR
    if not render_only:
        from sedmag.study.executors import Interrupted
        from sedmag.study.files import load_study
        from sedmag.study.runner import run_study
        from sedmag.study.store import provenance

        now = str(provenance()["git_commit"])
        exports = []
        start = time.perf_counter()
        for i, name in enumerate(DOCS_STUDIES):
            study = load_study(name)
            store = out / name / "store"
            if not quiet:
                click.echo(f"[{i + 1}/{len(DOCS_STUDIES)}] {name}: {study.mission_count()} "
                           f"missions, store {store}", err=True)
            try:
                summary = run_study(study, store, workers=workers, scheduler=scheduler,
                                    restart=restart, progress=not quiet)
            except Interrupted as exc:  # as `sedmag reproduce`: the stores keep every row
                click.echo(f"sedmag: {exc}", err=True)
                sys.exit(130)
            if len(summary.rows) != summary.total:
                raise DocsError(f"{name}: {len(summary.rows)} of {summary.total} missions in "
                                f"{store}; rerun to finish")
            if not quiet:
                click.echo(f"[{i + 1}/{len(DOCS_STUDIES)}] {name}: ran {summary.ran} "
                           f"missions in {summary.seconds:.1f} s", err=True)
            commits = sorted({str(r.get("git_commit")) for r in summary.rows} - {now})
            if commits and not restart:
                click.echo(f"sedmag: note: {name}: rows in {store} were computed at "
                           f"{', '.join(c[:12] for c in commits)}, not at {now[:12]}; if the "
                           f"code changed results since, rerun with --restart", err=True)
            exports.append((data_dir / f"{name}.csv", data_csv(summary.rows)))
        data_dir.mkdir(parents=True, exist_ok=True)
        commit_files(exports)
        click.echo(f"rows of {len(exports)} studies in {data_dir} "
                   f"({time.perf_counter() - start:.1f} s)")
    pages = rendered_pages(docs_dir, read_data(data_dir))
    stale = [(path, name) for path, (old, new) in pages.items()
             for name in stale_tables(old, new)]
    if check:
        for path, name in stale:
            click.echo(f"sedmag: {path}: table {name!r} differs from what its rows give; "
                       f"run `sedmag reproduce --docs --report-only`", err=True)
        if stale:
            sys.exit(1)
        click.echo(f"every results table of {len(pages)} docs pages matches its rows")
        return
    commit_files([(path, new) for path, (old, new) in pages.items() if old != new])
    for path, name in stale:
        click.echo(f"rewrote {path}: {name}")
    if not stale:
        click.echo(f"every results table of {len(pages)} docs pages was up to date")
