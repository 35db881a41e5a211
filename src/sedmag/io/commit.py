"""Output files that appear all together or not at all, even across a crash.

A command's outputs (``--json``, ``--trace``, ``--plot``, ``--rows``, ...) are declared
as :class:`Output` objects: an option name, a path, the allowed name endings and a
``render`` function. :func:`check_outputs` refuses bad sets before any work is done (an
unwritable or missing directory, a directory given as a file, a wrong suffix, two
outputs or an output and an input naming the same file); :func:`write_outputs` renders
every output first and then commits them with :func:`commit_files`. A new output plugs
in by appending one more :class:`Output` to the list.

Commit protocol (a small write-ahead journal)
---------------------------------------------
1. In every target directory, make one hidden staging directory
   ``.sedmag-staging-XXXX`` (beside the targets, so the final renames stay on one file
   system) holding a ``lock`` file that the writer keeps locked (``flock``) for as long
   as it runs. The first one is the *primary*; the others hold a ``PRIMARY`` file that
   names it.
2. Write every content into its staging directory (flushed and ``fsync``-ed).
3. Write ``MANIFEST.json`` (staged file -> target) into the primary, atomically (write,
   ``fsync``, rename). This is the commit point.
4. Rename every staged file onto its target, then delete the staging directories.

A crash (including SIGKILL) before step 3 leaves only staging directories and no
target is touched; after step 3 the manifest says how to finish. Every later write to
the same directory (any ``sedmag`` command with an output there) first runs
:func:`recover_stale`: a staging directory whose lock no live process holds is *rolled
forward* if its set was committed (the remaining renames are done) and *rolled back*
(deleted) otherwise. So, once the next command has run, either the whole set is in
place or none of it, and no temporary file is left. Between the crash and that next
command a committed set may be half-renamed: POSIX cannot rename several files in one
atomic step. The protocol protects against process death, and with the ``fsync`` calls
against most power losses; it assumes a local file system with working ``flock``.
"""

from __future__ import annotations

import json
import os
import shutil
import stat
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from sedmag.core.errors import OutputError
from sedmag.core.inputs import file_kind, same_file

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no locks, stale dirs are aged out
    fcntl = None  # type: ignore[assignment]

__all__ = ["Output", "check_outputs", "write_outputs", "commit_files", "recover_stale",
           "output_directories", "STAGING_PREFIX"]

#: Name prefix of the hidden staging directories.
STAGING_PREFIX = ".sedmag-staging-"
_MANIFEST = "MANIFEST.json"
_POINTER = "PRIMARY"
_LOCK = "lock"
#: A staging directory without a lock file is only taken for stale after this long, s
#: (it may have been created an instant ago by a live writer).
_UNLOCKED_GRACE_S = 60.0


@dataclass(frozen=True)
class Output:
    """One output file of a command.

    Attributes
    ----------
    option : the option that names it, for messages (e.g. ``"--json"``).
    path : where it goes.
    render : returns its content (``str`` is written as UTF-8, ``bytes`` as is); called
        only after every output passed :func:`check_outputs` and the work succeeded.
    suffixes : allowed name endings, lower case (e.g. ``(".png",)``); empty: any.
    """

    option: str
    path: str | Path
    render: Callable[[], str | bytes]
    suffixes: tuple[str, ...] = ()


def _target(path: str | Path) -> Path:
    """Where an output is written: ``path`` with its links resolved. A symlink is written
    through (its target is replaced, the link stays), as a shell's ``>`` does."""
    return Path(os.path.realpath(path))


def _not_regular(path: Path) -> str | None:
    """What ``path`` is if it exists and is not a regular file (links followed), else None."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    return None if stat.S_ISREG(mode) else file_kind(mode)


def check_outputs(outputs: Sequence[Output], *,
                  inputs: Mapping[str, str | Path | None] | None = None) -> None:
    """Refuse a set of outputs that cannot all be written, before any work is done.

    Parameters
    ----------
    outputs : the outputs (``None`` paths must be left out by the caller).
    inputs : option -> input file (e.g. ``{"--deployment": "f.txt"}``): an output may not
        overwrite one.

    Raises
    ------
    OutputError
        Naming the option and the file: a directory given as a file, an existing path
        that is not a regular file (a FIFO, a device, a socket), a missing or unwritable
        directory, a wrong suffix, or two outputs (or an output and an input) naming the
        same file (compared after resolving links, and by device and inode).
    """
    for out in outputs:
        p = Path(out.path)
        if str(p) == "" or p.is_dir():
            raise OutputError(f"{out.option} {p}: is a directory, expected a file name")
        kind = _not_regular(p)
        if kind is not None:
            raise OutputError(f"{out.option} {p}: it is {kind}, not a regular file; an "
                              f"output is written to a new file and renamed onto its "
                              f"name, which would replace it")
        target = _target(p)
        parent = target.parent
        if not parent.is_dir():
            shown = parent if p.is_symlink() else (p.parent if str(p.parent) else Path("."))
            raise OutputError(f"{out.option} {p}: directory {shown} does not exist")
        if not os.access(parent, os.W_OK | os.X_OK) or (target.exists() and
                                                        not os.access(target, os.W_OK)):
            raise OutputError(f"{out.option} {p}: not writable")
        if out.suffixes and not p.name.lower().endswith(out.suffixes):
            raise OutputError(f"{out.option} {p}: the file name must end in "
                              + " or ".join(out.suffixes))
    for i, a in enumerate(outputs):
        for b in outputs[i + 1:]:
            if same_file(a.path, b.path):
                raise OutputError(f"{a.option} and {b.option} name the same file {a.path}; "
                                  f"give each output its own file")
        for option, path in (inputs or {}).items():
            if path is not None and same_file(a.path, path):
                raise OutputError(f"{a.option} {a.path} is the {option} input; it would be "
                                  f"overwritten")


#: Called (without arguments) at the commit point of a set of outputs, just before its
#: manifest is renamed into place (or when there is nothing to write): from then on the
#: set is complete whatever happens, unless that rename itself fails (an
#: :class:`~sedmag.core.errors.OutputError`). The CLI uses it to stop honouring stop
#: signals (docs/inputs.md, "A stop signal as a command finishes"): Python runs signal
#: handlers between bytecodes of the main thread, so a stop either lands before the hook
#: (nothing is written) or is deferred by it.
COMMIT_HOOKS: list[Callable[[], None]] = []


def _committing() -> None:
    for hook in list(COMMIT_HOOKS):
        hook()


def write_outputs(outputs: Sequence[Output]) -> None:
    """Render every output, then commit them all at once (:func:`commit_files`)."""
    contents = [(out.path, out.render()) for out in outputs]
    commit_files(contents)


def _directory(path: Path) -> Path:
    return Path(os.path.abspath(path.parent if str(path.parent) else "."))


def output_directories(paths: Iterable[str | Path]) -> set[str]:
    """The directories that outputs ``paths`` are written into (links resolved)."""
    return {str(_directory(_target(p))) for p in paths}


def _lock(directory: Path) -> IO[bytes] | None:
    """Lock ``directory/lock`` without waiting; the open file, or None if held or absent."""
    try:
        fh = open(directory / _LOCK, "rb+")  # noqa: SIM115 - held open while locked
    except OSError:
        return None
    if fcntl is not None:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            return None
    return fh


def _new_lock(stage: Path) -> IO[bytes]:
    """Create ``stage/lock`` already locked: it is locked under another name first, so a
    recovering process never sees it unlocked (without one, a young directory is left
    alone for ``_UNLOCKED_GRACE_S``)."""
    fh = open(stage / (_LOCK + ".new"), "wb+")  # noqa: SIM115 - held open while locked
    if fcntl is not None:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    os.replace(stage / (_LOCK + ".new"), stage / _LOCK)
    return fh


def _write(path: Path, content: str | bytes, mode: int) -> None:
    data = content.encode("utf-8") if isinstance(content, str) else content
    with open(path, "xb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.chmod(path, mode)


def _roll_forward(manifest: dict[str, Any]) -> None:
    """Finish a committed set: rename what is still staged; delete its staging dirs."""
    for staged, target in manifest["files"]:
        if os.path.exists(staged):
            os.replace(staged, target)
    primary = manifest["dirs"][0]
    for directory in manifest["dirs"][1:] + [primary]:
        shutil.rmtree(directory, ignore_errors=True)


def commit_files(files: Sequence[tuple[str | Path, str | bytes]]) -> None:
    """Write ``files`` (path, content) all-or-nothing (see the module notes).

    Raises
    ------
    OutputError
        With the target that could not be written; no target has changed then.
    """
    if not files:
        _committing()
        return
    targets = [_target(p) for p, _ in files]
    for given, target in zip((p for p, _ in files), targets, strict=True):
        kind = _not_regular(target)
        if kind is not None:
            raise OutputError(f"cannot write {given}: it is {kind}, not a regular file")
    directories = list(dict.fromkeys(_directory(t) for t in targets))
    recover_stale(directories)
    umask = os.umask(0)
    os.umask(umask)
    staging: dict[Path, Path] = {}
    locks: list[IO[bytes]] = []
    committed = False
    current = targets[0]  # the file being worked on, for messages
    try:
        for directory in directories:
            current = next(t for t in targets if _directory(t) == directory)
            stage = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=directory))
            staging[directory] = stage
            locks.append(_new_lock(stage))
            if len(staging) > 1:
                (stage / _POINTER).write_text(str(staging[directories[0]]))
        entries: list[list[str]] = []
        for k, (target, (_, content)) in enumerate(zip(targets, files, strict=True)):
            current = target
            staged = staging[_directory(target)] / f"{k}-{target.name}"
            _write(staged, content, 0o666 & ~umask)
            entries.append([str(staged), str(target)])
        manifest: dict[str, Any] = {"files": entries,
                                    "dirs": [str(staging[d]) for d in directories]}
        primary = staging[directories[0]]
        current = targets[0]
        _write(primary / (_MANIFEST + ".tmp"), json.dumps(manifest), 0o600)
        _committing()
        try:
            os.replace(primary / (_MANIFEST + ".tmp"), primary / _MANIFEST)
        except OSError as exc:
            raise OutputError(f"cannot write {targets[0]}: {exc.strerror}") from None
        committed = True
        _roll_forward(manifest)
    except BaseException as exc:
        if committed:  # finish what the manifest promised, then report the failure
            try:
                _roll_forward(manifest)
            except OSError:
                pass
        else:
            for stage in staging.values():
                shutil.rmtree(stage, ignore_errors=True)
        if isinstance(exc, OSError):  # e.g. a full disk: name the output it hit
            name = next(str(p) for (p, _), t in zip(files, targets, strict=True)
                        if t == current)
            raise OutputError(f"cannot write {name}: {exc.strerror or exc}") from None
        raise
    finally:
        for held in locks:
            held.close()


def recover_stale(directories: Iterable[str | Path]) -> list[str]:
    """Finish or undo the interrupted commits found in ``directories``.

    A staging directory whose lock is free (its writer died) is rolled forward when its
    set was committed, and deleted otherwise (see the module notes). Directories that a
    live writer holds are left alone.

    Returns
    -------
    One line per staging directory handled, saying what was done.
    """
    done: list[str] = []
    for directory in directories:
        try:
            names = sorted(os.listdir(directory))
        except OSError:
            continue
        for name in names:
            stage = Path(directory) / name
            if name.startswith(STAGING_PREFIX) and stage.is_dir():
                note = _recover_one(stage)
                if note:
                    done.append(note)
    return done


def _recover_one(stage: Path) -> str | None:
    held = _lock(stage)
    if held is None:
        if (stage / _LOCK).exists():
            return None  # a live writer holds it
        try:
            if time.time() - stage.stat().st_mtime < _UNLOCKED_GRACE_S:
                return None  # just created; its writer has not locked it yet
        except OSError:
            return None
    try:
        primary = stage
        if (stage / _POINTER).exists():
            primary = Path((stage / _POINTER).read_text())
            if not (primary / _MANIFEST).exists():
                shutil.rmtree(stage, ignore_errors=True)
                return f"removed an incomplete staging directory {stage}"
            if primary.exists():
                other = _lock(primary)
                if other is None and (primary / _LOCK).exists():
                    return None
                if other is not None:
                    other.close()
        manifest_path = primary / _MANIFEST
        if manifest_path.exists():
            try:
                manifest = json.loads(manifest_path.read_text())
            except (OSError, ValueError):
                manifest = None
            if manifest is not None:
                try:
                    _roll_forward(manifest)
                except OSError as exc:  # e.g. a target's directory was removed since
                    return (f"could not finish an interrupted write ({exc.strerror}: "
                            f"{exc.filename}); its files are kept in {primary}")
                return (f"finished an interrupted write of {len(manifest['files'])} files "
                        f"({', '.join(t for _, t in manifest['files'])})")
        shutil.rmtree(stage, ignore_errors=True)
        return f"removed an incomplete staging directory {stage}"
    finally:
        if held is not None:
            held.close()
