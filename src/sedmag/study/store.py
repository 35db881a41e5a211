"""The results store: a directory that survives kill, crash and Ctrl-C.

Layout of ``DIR/store/``::

    manifest.json     the study's mission definition, its hash, provenance, sessions
    missions.jsonl    the journal: one JSON object per finished mission, appended at once
    missions.parquet  the same rows in task order with the fixed schema (export)
    .lock             held (flock) while a process writes the store

Why JSON lines as the journal and Parquet as the export: a Parquet file cannot be
appended to, so one row per finished mission would mean one file per mission or a
rewrite per mission; a JSON line is one ``write`` + ``flush`` + ``fsync``, and a torn last
line (the process killed mid-write) is detected and dropped when the store is opened.
Every row read back is checked against the row schema and the study's identity
(:mod:`sedmag.study.journal`). JSON keeps floats exactly (shortest round-trip repr), so
rows are byte-identical for any executor. The Parquet export, written atomically after
every run, is what ``pandas.read_parquet`` opens with the schema of
:data:`~sedmag.study.tasks.ROW_SCHEMA` (``pandas.read_json(path, lines=True)`` reads the
journal too, with inferred types).
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import platform
import subprocess
import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from sedmag.study.journal import StoreError, read_journal, read_manifest
from sedmag.study.tasks import ROW_SCHEMA, WALL_TIME_FIELDS

__all__ = ["Store", "StoreError", "canonical_rows", "definition_sha256", "provenance",
           "read_rows"]

_ARROW_TYPES = {"str": "string", "int": "int64", "float": "float64", "bool": "bool"}


def provenance() -> dict[str, str | None]:
    """The sedmag version and, when the package runs from a git checkout, its commit."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        v = version("sedmag")
    except PackageNotFoundError:
        from sedmag.core.version import __version__ as v
    return {"sedmag_version": v, "git_commit": _git_commit()}


def _git_commit() -> str | None:
    """HEAD of the checkout this package runs from (``-dirty`` if it has uncommitted
    changes); ``None`` for an installed copy outside its repository."""
    package = Path(__file__).resolve().parents[1]  # .../src/sedmag
    try:
        top = subprocess.run(["git", "-C", str(package), "rev-parse", "--show-toplevel",
                              "HEAD"], capture_output=True, text=True, timeout=5)
        if top.returncode != 0:
            return None
        root, commit = top.stdout.split()
        if Path(root).resolve() / "src" / "sedmag" != package:
            return None  # some other repository that happens to contain site-packages
        dirty = subprocess.run(["git", "-C", root, "diff", "--quiet", "HEAD", "--", "src"],
                               capture_output=True, timeout=10).returncode != 0
    except (OSError, ValueError, subprocess.SubprocessError):
        return None
    return commit + ("-dirty" if dirty else "")



class Store:
    """An open store (use :meth:`open`; close with :meth:`close` or ``with``).

    Attributes
    ----------
    path : the store directory.
    rows : the finished missions' rows, by task id.
    """

    def __init__(self, path: Path, lock_fd: int, manifest: dict[str, Any],
                 rows: dict[str, dict[str, Any]]) -> None:
        self.path = path
        self._lock_fd = lock_fd
        self.manifest = manifest
        self.rows = rows
        self._journal = open(path / "missions.jsonl", "a", encoding="utf-8")  # noqa: SIM115

    @classmethod
    def open(cls, path: str | Path, definition: Mapping[str, Any], *,
             restart: bool = False,
             expected: Mapping[str, Mapping[str, Any]] | None = None) -> Store:
        """Open (or create) the store at ``path`` for the study ``definition``.

        ``expected`` maps the study's task ids to their
        :func:`~sedmag.study.journal.row_identity`: every row of the journal must be one
        of them (``None``: the rows' schema is checked, not their identity).

        Raises
        ------
        StoreError
            If another process holds the store, if it belongs to another definition
            (unless ``restart``, which empties it), if its manifest is damaged or missing
            while the journal holds missions, or if a journal row is damaged or not one of
            ``expected`` (:mod:`sedmag.study.journal`).
        """
        path = Path(path)
        path.mkdir(parents=True, exist_ok=True)
        fd = os.open(path / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise StoreError(f"store {path} is in use by another sedmag process") from None
        try:
            manifest, rows = cls._load(path, definition, restart, expected)
        except BaseException:
            os.close(fd)
            raise
        return cls(path, fd, manifest, rows)

    @staticmethod
    def _load(path: Path, definition: Mapping[str, Any], restart: bool,
              expected: Mapping[str, Mapping[str, Any]] | None,
              ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        digest = definition_sha256(definition)
        mpath, jpath = path / "manifest.json", path / "missions.jsonl"
        if not restart and mpath.exists():
            manifest = read_manifest(mpath, _count_lines(jpath))
            if manifest["definition_sha256"] != digest:
                raise StoreError(
                    f"store {path} holds study {manifest.get('study')!r} with another "
                    f"definition (seeds, grid, series or scenario changed); rerun with "
                    f"--restart to discard its {_count_lines(jpath)} missions, or use "
                    f"another --out")
            rows = read_journal(jpath, expected)  # before the manifest changes
        else:
            held = _count_lines(jpath)
            if not restart and (held or (path / "missions.parquet").exists()):
                raise StoreError(
                    f"store {path}: {mpath.name} is missing but {jpath.name} holds {held} "
                    f"missions; restore {mpath} (e.g. from a backup) or rerun with "
                    f"--restart to discard them")
            for p in (jpath, path / "missions.parquet"):
                if p.exists():
                    p.unlink()
            manifest = {"study": definition.get("name"), "definition_sha256": digest,
                        "definition": definition, "schema": [list(c) for c in ROW_SCHEMA],
                        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                        "sessions": []}
            rows = {}
        manifest["sessions"].append({
            "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            **provenance(), "python": platform.python_version(),
            "machine": platform.machine()})
        _write_atomic(mpath, json.dumps(manifest, indent=2) + "\n")
        return manifest, rows

    def append(self, row: Mapping[str, Any]) -> None:
        """Append one finished mission's row and make it durable (fsync)."""
        if row["task_id"] in self.rows:
            raise StoreError(f"mission {row['task_id']} is already in the store")
        self._journal.write(json.dumps(row, separators=(",", ":")) + "\n")
        self._journal.flush()
        os.fsync(self._journal.fileno())
        self.rows[row["task_id"]] = dict(row)

    def sorted_rows(self) -> list[dict[str, Any]]:
        """The rows in task order."""
        return sorted(self.rows.values(), key=lambda r: r["task_index"])

    def export_parquet(self) -> Path:
        """Write ``missions.parquet`` (task order, fixed schema) atomically; its path."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        schema = pa.schema([(name, _ARROW_TYPES[kind]) for name, kind, _ in ROW_SCHEMA])
        rows = self.sorted_rows()
        table = pa.table({name: [r.get(name) for r in rows] for name, _, _ in ROW_SCHEMA},
                         schema=schema)
        from sedmag.study.arrow import nest_json_columns  # JSON text -> structs, lists

        table = nest_json_columns(table)
        target = self.path / "missions.parquet"
        tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
        try:
            pq.write_table(table, tmp)
            os.replace(tmp, target)
        finally:
            if tmp.exists():
                tmp.unlink()
        return target

    def close(self) -> None:
        """Close the journal and release the lock."""
        if not self._journal.closed:
            self._journal.close()
            os.close(self._lock_fd)

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_rows(path: str | Path, definition: Mapping[str, Any],
              expected: Mapping[str, Mapping[str, Any]] | None = None,
              ) -> list[dict[str, Any]]:
    """The rows of the store at ``path`` in task order, read without taking its lock (a
    run may be appending: a partial last line is ignored, not cut off). ``expected`` as
    for :meth:`Store.open`.

    Raises
    ------
    StoreError
        If there is no store there, it holds another definition or it is damaged.
    """
    path = Path(path)
    mpath, jpath = path / "manifest.json", path / "missions.jsonl"
    if not mpath.exists():
        if _count_lines(jpath):
            raise StoreError(f"store {path}: {mpath.name} is missing but {jpath.name} holds "
                             f"{_count_lines(jpath)} missions; restore {mpath}, or rerun "
                             f"without --report-only and with --restart to start over")
        raise StoreError(f"no readable store in {path}")
    manifest = read_manifest(mpath, _count_lines(jpath))
    if manifest["definition_sha256"] != definition_sha256(definition):
        raise StoreError(f"store {path} holds another definition of study "
                         f"{manifest.get('study')!r}")
    rows = read_journal(jpath, expected, repair=False)
    return sorted(rows.values(), key=lambda r: r["task_index"])


def definition_sha256(definition: Mapping[str, Any]) -> str:
    """The study's identity: SHA-256 of its definition's canonical JSON, hex."""
    text = json.dumps(definition, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _count_lines(path: Path) -> int:
    try:
        with open(path, "rb") as fh:
            return sum(1 for _ in fh)
    except OSError:
        return 0


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def canonical_rows(rows: Iterable[Mapping[str, Any]]) -> str:
    """Rows in task order without wall-time fields, as JSON lines: equal for any executor
    and worker count (what the kill and Dask tests compare)."""
    ordered = sorted(rows, key=lambda r: r["task_index"])
    return "".join(json.dumps({k: v for k, v in r.items() if k not in WALL_TIME_FIELDS},
                              separators=(",", ":")) + "\n" for r in ordered)
