"""Opening input files: the one place every input (a deployment, a region, a study file,
a study's deployment, a store's files) is read from disk.

:func:`read_input` refuses, each with one line naming the file:

- a path that does not exist ("no such file") or cannot be read;
- a path that is not a regular file (a FIFO, a directory, a device, a socket), found
  with ``os.stat`` *before* opening it, so a FIFO never blocks the reader; the file is
  then opened with ``O_NONBLOCK`` and checked again on the open descriptor, so a FIFO
  put there in between cannot block it either;
- a file larger than :data:`MAX_INPUT_BYTES` (64 MiB; every input is read into memory
  whole), named with its size, before it is read.

:func:`same_file` says whether two paths are one file (device and inode, after
resolving links), for refusing an output that would overwrite an input.
"""

from __future__ import annotations

import gc
import os
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from sedmag.core.errors import SedmagError

__all__ = ["InputError", "MAX_INPUT_BYTES", "read_input", "read_input_text", "check_input",
           "same_file", "collection_paused", "file_kind"]

#: The largest input file read, bytes (64 MiB): a deployment of 1,000,000 sensors as text
#: is about 25 MB, as GeoJSON about 60 MB.
MAX_INPUT_BYTES = 64 * 2**20


class InputError(SedmagError, ValueError):
    """An input file that cannot be used (missing, not a regular file, too large)."""


def file_kind(mode: int) -> str:
    """What a non-regular file is, for messages: ``"a FIFO"``, ``"a directory"``, ..."""
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISREG, "a regular file")):
        if test(mode):
            return name
    return "not a regular file"


def _cap(max_bytes: int) -> str:
    mib = f", {max_bytes / 2**20:g} MiB" if max_bytes >= 2**20 else ""
    return f"at most {max_bytes} bytes{mib} (sedmag.core.inputs.MAX_INPUT_BYTES)"


def _refuse(error: type[Exception], what: str, path: str | Path, why: str) -> Exception:
    return error(f"cannot read {what} {path}: {why}")


def check_input(path: str | Path, what: str = "input file", *,
                max_bytes: int | None = None,
                error: type[Exception] = InputError) -> os.stat_result:
    """``os.stat`` of ``path`` if it is a readable regular file of at most ``max_bytes``;
    else ``error`` (default :class:`InputError`) with one line naming ``what`` and the
    path. Nothing is opened, so a FIFO does not block. ``max_bytes`` defaults to
    :data:`MAX_INPUT_BYTES`."""
    max_bytes = MAX_INPUT_BYTES if max_bytes is None else max_bytes
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise _refuse(error, what, path, "no such file") from None
    except OSError as exc:
        raise _refuse(error, what, path, exc.strerror or str(exc)) from None
    if not stat.S_ISREG(st.st_mode):
        raise _refuse(error, what, path, f"it is {file_kind(st.st_mode)}, not a regular file")
    if st.st_size > max_bytes:
        raise error(f"{what} {path}: {st.st_size} bytes; an input file is {_cap(max_bytes)}")
    return st


def read_input(path: str | Path, what: str = "input file", *,
               max_bytes: int | None = None,
               error: type[Exception] = InputError) -> bytes:
    """The bytes of input file ``path``, after :func:`check_input`'s checks; ``what``
    names it in messages (e.g. ``"deployment file"``), ``error`` is the exception raised.

    The file is opened non-blocking and checked again on the descriptor (a regular file
    of at most ``max_bytes``, also while it is read), so neither a FIFO swapped in after
    the check nor a file that grows makes the reader block or read without bound.
    """
    max_bytes = MAX_INPUT_BYTES if max_bytes is None else max_bytes
    check_input(path, what, max_bytes=max_bytes, error=error)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)
                     | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise _refuse(error, what, path, exc.strerror or str(exc)) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise _refuse(error, what, path,
                          f"it is {file_kind(st.st_mode)}, not a regular file")
        chunks: list[bytes] = []
        size = 0
        while True:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            size += len(chunk)
            if size > max_bytes:
                raise error(f"{what} {path}: grew while read; an input file is "
                            f"{_cap(max_bytes)}")
            chunks.append(chunk)
    except OSError as exc:
        raise _refuse(error, what, path, exc.strerror or str(exc)) from None
    finally:
        os.close(fd)
    return b"".join(chunks)


def read_input_text(path: str | Path, what: str = "input file", *,
                    max_bytes: int | None = None,
                    error: type[Exception] = InputError) -> str:
    """:func:`read_input` decoded as UTF-8 (a byte-order mark is dropped); UTF-16 text,
    binary data (NUL bytes) and other non-UTF-8 bytes are refused, saying which."""
    data = read_input(path, what, max_bytes=max_bytes, error=error)
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise error(f"{path}: UTF-16 text; save it as UTF-8 (plain text)")
    if b"\x00" in data:
        raise error(f"{path}: a binary file (it contains NUL bytes), not text")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                    f"{exc.start})") from None


def same_file(a: str | Path, b: str | Path) -> bool:
    """Whether ``a`` and ``b`` name one file: the same path once links and ``..`` are
    resolved, or (both existing) the same device and inode (a hard link)."""
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return False
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


@contextmanager
def collection_paused() -> Iterator[None]:
    """Garbage collection paused, around a parser that hostile input can drive to the
    interpreter's recursion limit (TOML or JSON nested 100,000 deep): a collection that
    started down there would run finalizers at that depth, where they fail with a
    RecursionError of their own ("unraisable", printed after the command's one line)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()
