"""``sedmag reproduce``: run a study (a shipped name or a ``.toml`` file) into a resumable
store and write its report (:mod:`sedmag.study`; the study runner is the one code path
of ``reproduce`` and ``sweep``).
"""

from __future__ import annotations

import os
import shlex
import stat
import sys
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

import click

from sedmag.cli.options import execution_options

if TYPE_CHECKING:
    from sedmag.study.executors import Interrupted
    from sedmag.study.spec import Study

__all__ = ["reproduce", "interrupted"]


def interrupted(exc: Interrupted, *, resumable: bool = True) -> NoReturn:
    message = str(exc) if resumable else "aborted"  # a temporary store: nothing to resume
    click.echo(f"sedmag: {message}", err=True)
    sys.exit(130)


def _refuse_overwritten_inputs(study: Study, study_name: str, out: Path) -> None:
    """An input of the study (its file, its deployments) may not be one of the files the
    command writes (``report.md``, the figures) nor lie in its store; and those files, if
    they exist, must be regular files (checked before any mission runs)."""
    from sedmag.core.inputs import file_kind, same_file
    from sedmag.study.files import study_path

    source = study_path(study_name)
    inputs = [("the study file", str(source))] + [
        ("a deployment of the study", p) for p in study.deployment_paths()]
    outputs = [out / "report.md"] + [out / "figures" / name for f in study.figures
                                     for name in (f.file, Path(f.file).with_suffix(".png"))]
    for target in outputs:
        try:
            mode = os.stat(target).st_mode
        except OSError:
            continue
        if not stat.S_ISREG(mode):
            raise click.UsageError(f"--out {out}: {target} is {file_kind(mode)}, not a "
                                   f"regular file; the report would replace it")
    store = os.path.realpath(out / "store")
    for what, path in inputs:
        real = os.path.realpath(path)
        if real == store or real.startswith(store + os.sep):
            raise click.UsageError(f"{path} is {what} and lies in the store {out / 'store'}, "
                                   f"which the command writes; move it or give another --out")
        for target in outputs:
            if same_file(path, target):
                raise click.UsageError(f"{path} is {what} and --out {out} would write "
                                       f"{target} over it; give another --out")


@click.command()
@click.argument("study_name", metavar="STUDY", required=False)
@click.option("--list", "list_", is_flag=True, help="List the shipped studies and exit.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Directory of the report and the results store (default: ./STUDY).")
@execution_options("workers", "scheduler")
@click.option("--restart", is_flag=True,
              help="Discard a store made from another definition of the study.")
@click.option("--format", "formats", multiple=True, type=click.Choice(["pdf", "svg"]),
              help="Also write every figure in this format (repeatable).")
@click.option("--report-only", is_flag=True, help="Redraw the report from the store, "
              "running no missions (also while a run is appending to it); with --docs, "
              "render the docs tables from the committed rows.")
@click.option("--docs", "docs", is_flag=True, help="Run the docs studies (their stores "
              "under --out, default ./.docs-results), export their rows to "
              "DOCS-DIR/results-data/ and rewrite every marked results table of the docs.")
@click.option("--docs-dir", type=click.Path(file_okay=False), default="docs",
              show_default=True, help="With --docs: the docs directory.")
@click.option("--check", is_flag=True, help="With --docs: render from the committed rows, "
              "list the tables whose text differs and exit 1 if any does; writes nothing.")
@execution_options("quiet")
def reproduce(study_name: str | None, list_: bool, out_dir: str | None, workers: int,
              scheduler: str | None, restart: bool, formats: tuple[str, ...],
              report_only: bool, docs: bool, docs_dir: str, check: bool,
              quiet: bool) -> None:
    """Run a study (a shipped name or a .toml file) into a resumable store under
    --out and write --out/report.md; rerun the same command to resume. With --docs,
    regenerate the results tables of the docs instead (docs/studies.md)."""
    from sedmag.study.executors import Interrupted
    from sedmag.study.files import load_study, study_names
    from sedmag.study.journal import row_identity
    from sedmag.study.report import build_report
    from sedmag.study.runner import run_study
    from sedmag.study.store import provenance, read_rows

    if list_:
        for name in study_names():
            click.echo(f"{name}\t{load_study(name).title}")
        return
    if docs or check:
        if study_name is not None or not docs:
            raise click.UsageError("--docs runs the docs studies; give no STUDY" if docs
                                   else "--check needs --docs")
        from sedmag.cli.docs_results import reproduce_docs

        reproduce_docs(Path(out_dir or ".docs-results"), Path(docs_dir), workers=workers,
                       scheduler=scheduler, restart=restart, render_only=report_only or check,
                       check=check, quiet=quiet)
        return
    if study_name is None:
        raise click.UsageError("give a STUDY (see sedmag reproduce --list)")
    if workers < 1:
        raise click.UsageError(f"--workers {workers}: must be >= 1")
    study = load_study(study_name)
    out = Path(out_dir or study.name)
    _refuse_overwritten_inputs(study, study_name, out)
    command = "sedmag reproduce " + shlex.join([study_name, "--out", str(out)]
                                               + (["--scheduler", scheduler] if scheduler
                                                  else []))
    rate = ""
    if report_only:
        tasks = study.tasks()
        rows = read_rows(out / "store", study.definition(),  # works while a run appends
                         {t.task_id: row_identity(t) for t in tasks})
        total = len(tasks)
    else:
        try:
            summary = run_study(study, out / "store", workers=workers, scheduler=scheduler,
                                restart=restart, progress=not quiet)
        except Interrupted as exc:
            interrupted(exc)
        rows, total = summary.rows, summary.total
        if summary.ran:
            rate = (f"this run: {summary.ran} missions in {summary.seconds:.1f} s on "
                    f"{summary.executor} ({summary.missions_per_second:.2f} missions/s)")
    report = build_report(study, rows, out, total=total, provenance=provenance(),
                          command=command, formats=formats, rate=rate)
    click.echo(f"{report} ({len(rows)} of {total} missions; store {out / 'store'})")
    if rate:
        click.echo(rate)
