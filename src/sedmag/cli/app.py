"""The ``sedmag`` command: its group, ``sedmag planners``, and the error contract that
wraps every command (``run``, ``sweep`` and ``reproduce`` live in modules of their own).

Built on click. The error contract: a user mistake (bad option, unreadable or malformed
file, impossible scenario, unwritable output) ends with exactly one line on stderr,
``sedmag: error: ...`` naming the input at fault, and exit status 1 (2 for a malformed
command line); no traceback, and no output file (outputs are all-or-nothing, even across
a crash: :mod:`sedmag.io.commit`). Ctrl-C prints ``sedmag: aborted`` and exits 130; a
second Ctrl-C exits at once (SIGTERM likewise, status 143). A bug (an exception that is
not a user mistake, or a planner's :class:`~sedmag.core.errors.ProtocolViolation`) also
ends in one line, ``sedmag: error: internal error: ...``, exit 70; set
``SEDMAG_TRACEBACK=1`` to see its traceback.

Logging: what the library reports goes to the ``sedmag`` logger. By default its warnings
are collected like Python warnings and printed, one ``sedmag: warning:`` line each, only
on success; ``-v`` prints its info records (notes, fault events, a resumed store) as they
happen, ``-vv`` its debug records too (every mission, every redrawn field), as
``sedmag: info: ...`` lines; ``-q`` prints no notes and no warnings (errors only).
"""

from __future__ import annotations

import logging
import os
import signal
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

import click

from sedmag.cli.options import Note
from sedmag.cli.reproduce import reproduce
from sedmag.cli.run import run
from sedmag.cli.sweep import sweep
from sedmag.cli.warmup import warmup_command
from sedmag.core.errors import ProtocolViolation, SedmagError, stop_signal_cause
from sedmag.planners import planner_names

__all__ = ["cli", "main", "Interrupted"]


#: The library's logger (every module logs to a child of it).
_LOG = logging.getLogger("sedmag")


class _Collect(logging.Handler):
    """Keeps the library's warnings for the end of a successful command."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


class _Line(logging.Formatter):
    def format(self, record: logging.LogRecord) -> str:
        return f"sedmag: {record.levelname.lower()}: {' '.join(record.getMessage().split())}"


#: Per command: ``quiet`` (-q) and the live handler of -v (removed when main returns).
_STATE: dict[str, Any] = {}


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="sedmag")
@click.option("-v", "--verbose", count=True,
              help="Report what sedmag does on stderr as it happens: -v notes and fault "
                   "events, -vv also every mission and redrawn field.")
@click.option("-q", "--quiet", is_flag=True,
              help="No notes or warnings on stderr, only errors.")
def cli(verbose: int, quiet: bool) -> None:
    """Plan and simulate drone missions that localize ground IoT sensors."""
    if verbose and quiet:
        raise click.UsageError("give -v or -q, not both")
    _STATE["quiet"] = quiet
    if verbose:
        live = logging.StreamHandler(sys.stderr)
        live.setFormatter(_Line())
        _LOG.addHandler(live)
        _LOG.setLevel(logging.INFO if verbose == 1 else logging.DEBUG)
        _STATE["live"] = live


@cli.command()
def planners() -> None:
    """List the planner names, one a line."""
    for name in planner_names():
        click.echo(name)


for _command in (run, sweep, reproduce, warmup_command):
    cli.add_command(_command)


class Interrupted(BaseException):
    """Raised by the first Ctrl-C (SIGINT) or SIGTERM. Not a ``KeyboardInterrupt``, so
    that click does not print its own blank line; cleanup code (``finally``, staging
    removal, the sweep's worker shutdown) runs as for any exception."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


#: Signals that stop a command cleanly (the exit status is 128 + the signal's number).
_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class _Finish:
    """After the command's outputs are committed (:data:`sedmag.io.commit.COMMIT_HOOKS`)
    a stop signal no longer stops it: the outputs are complete, so the command finishes
    and exits 0 (``late`` records the signal for a note)."""

    def __init__(self) -> None:
        self.committed = False
        self.late: int | None = None

    def defer(self, signum: int, frame: FrameType | None) -> None:
        self.late = signum

    def commit(self) -> None:
        if not self.committed:
            self.committed = True
            for sig in _STOP_SIGNALS:
                signal.signal(sig, self.defer)


@contextmanager
def _sigint_policy(finish: _Finish, *, process: bool = False) -> Iterator[None]:
    """First SIGINT or SIGTERM: raise :class:`Interrupted` (clean stop). A second one:
    exit at once (128 + its number), whatever the first one's cleanup is doing. Once the
    outputs are committed, stop signals are recorded and ignored (``finish``). The
    previous handlers are restored; for the ``process`` itself (the ``sedmag`` command)
    a committed command ignores stop signals until it exits."""
    from sedmag.io.commit import COMMIT_HOOKS

    def exit_now(signum: int, frame: FrameType | None) -> None:
        os._exit(128 + signum)

    def stop(signum: int, frame: FrameType | None) -> None:
        for sig in _STOP_SIGNALS:
            signal.signal(sig, exit_now)
        raise Interrupted(signum)

    try:
        previous: list[Any] = [signal.signal(sig, stop) for sig in _STOP_SIGNALS]
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    COMMIT_HOOKS.append(finish.commit)
    try:
        yield
    finally:
        COMMIT_HOOKS.remove(finish.commit)
        for sig, handler in zip(_STOP_SIGNALS, previous, strict=True):
            signal.signal(sig, signal.SIG_IGN if process and finish.committed else handler)


def _abort(stop: BaseException) -> None:
    """A stop signal ended the command: one line, exit 128 + the signal's number (130 for
    a Ctrl-C that arrived as a ``KeyboardInterrupt`` or click's ``Abort``)."""
    click.echo("sedmag: aborted", err=True)
    sys.exit(128 + stop.signum if isinstance(stop, Interrupted) else 130)


def _internal(exc: BaseException) -> None:
    """A bug: one line, exit 70."""
    _fail(f"internal error: {type(exc).__name__}: {exc} (please report it; "
          f"SEDMAG_TRACEBACK=1 shows the traceback)", 70)


def _fail(message: str, code: int) -> None:
    click.echo(f"sedmag: error: {' '.join(message.split())}", err=True)
    sys.exit(code)


def main(argv: list[str] | None = None, *, process: bool = False) -> None:
    """Entry point: run the CLI under the error contract (see the module notes).
    ``process``: this is the ``sedmag`` process (:mod:`sedmag._entry`), which may ignore
    stop signals once its outputs are committed until it exits."""
    caught: list[warnings.WarningMessage] = []
    finish = _Finish()
    collect, level = _Collect(), _LOG.level
    _LOG.addHandler(collect)
    _LOG.setLevel(logging.WARNING)
    _STATE.clear()
    try:
        with _logging_restored(collect, level), _sigint_policy(finish, process=process), \
                warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("default")
            cli.main(args=argv, prog_name="sedmag", standalone_mode=False)
            if finish.late is not None:
                from sedmag.cli.options import note

                note(f"{signal.Signals(finish.late).name} arrived after the outputs were "
                     f"written; they are complete, so the command finished")
    except (Interrupted, KeyboardInterrupt, click.exceptions.Abort) as stop:
        _abort(stop)
    except click.ClickException as exc:
        _fail(exc.format_message(), exc.exit_code)
    except ProtocolViolation as exc:  # a planner broke the simulator's rules: a bug
        if os.environ.get("SEDMAG_TRACEBACK"):
            raise
        _internal(exc)
    except SedmagError as exc:
        _fail(str(exc), 1)
    except MemoryError:
        _fail("out of memory; use a smaller field, region or sweep", 1)
    except OSError as exc:
        where = f"cannot write {exc.filename}: " if exc.filename else ""
        _fail(f"{where}{exc.strerror or exc}", 1)
    except Exception as exc:
        cause = stop_signal_cause(exc)  # Ctrl-C inside compiled code (numba)
        if cause is not None:
            _abort(cause)
        if os.environ.get("SEDMAG_TRACEBACK"):
            raise
        _internal(exc)
    if _STATE.get("quiet"):
        return
    if "live" not in _STATE:  # with -v they were shown as they happened
        seen: set[str] = set()
        for record in collect.records:
            line = _Line().format(record)
            if line not in seen:
                seen.add(line)
                click.echo(line, err=True)
    for w in _unique(caught):
        kind = "note" if issubclass(w.category, Note) else "warning"
        click.echo(f"sedmag: {kind}: {' '.join(str(w.message).split())}", err=True)


@contextmanager
def _logging_restored(collect: logging.Handler, level: int) -> Iterator[None]:
    """Remove this command's handlers from the library's logger when it ends."""
    try:
        yield
    finally:
        _LOG.removeHandler(collect)
        live = _STATE.get("live")
        if live is not None:
            _LOG.removeHandler(live)
        _LOG.setLevel(level)


def _unique(caught: list[warnings.WarningMessage]) -> list[warnings.WarningMessage]:
    seen: set[str] = set()
    out = []
    for w in caught:
        if str(w.message) not in seen:
            seen.add(str(w.message))
            out.append(w)
    return out

