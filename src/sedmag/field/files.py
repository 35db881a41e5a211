"""Deployment files: text or CSV rows of ``id x y`` (metres), whitespace or commas, ``#``
comments, an optional ``id,x,y`` header; parsed strictly (plain decimal numbers, 64-bit
ids), each error naming the file and line.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import shapely

from sedmag.core.config import MAX_COORDINATE_M, MAX_SENSORS
from sedmag.core.errors import DeploymentError
from sedmag.core.inputs import MAX_INPUT_BYTES, read_input_text
from sedmag.field.deployment import Deployment, checked_deployment

__all__ = ["load_deployment", "MAX_FILE_BYTES"]

#: The largest deployment file read, bytes (64 MiB): the one input cap of
#: :mod:`sedmag.core.inputs`.
MAX_FILE_BYTES = MAX_INPUT_BYTES


#: A sensor id: a decimal integer (no underscores, no '+').
_ID = re.compile(r"-?[0-9]+")


#: A coordinate: a plain decimal number, optionally with an exponent (no underscores,
#: 'inf', 'nan' or hexadecimal, all of which Python's ``float`` would accept).
_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")


_INT64 = 2**63


def _is_number(text: str) -> bool:
    return _NUMBER.fullmatch(text) is not None


def _read_text(path: Path) -> str:
    """The file's text: UTF-8, with or without a byte-order mark; anything else (UTF-16,
    binary) is refused with a message that says what the file seems to be."""
    return read_input_text(path, "deployment file", error=DeploymentError)


def _parse_row(path: Path, lineno: int, raw: str, fields: list[str]) -> tuple[int, float, float]:
    bad = f"{path}:{lineno}: expected 'id x y' (integer id, finite metres), got {raw.strip()!r}"
    if len(fields) != 3 or not _ID.fullmatch(fields[0]) or not all(
            _NUMBER.fullmatch(f) for f in fields[1:]):
        raise DeploymentError(bad)
    ident, x, y = int(fields[0]), float(fields[1]), float(fields[2])
    if not -_INT64 <= ident < _INT64:
        raise DeploymentError(f"{path}:{lineno}: id {fields[0][:30]} does not fit a 64-bit "
                              f"integer")
    if not (abs(x) <= MAX_COORDINATE_M and abs(y) <= MAX_COORDINATE_M):
        raise DeploymentError(f"{path}:{lineno}: coordinates must be finite and within "
                              f"+-{MAX_COORDINATE_M:g} m, got {raw.strip()[:60]!r}")
    return ident, x, y


def load_deployment(path: str | Path, range_m: float, *,
                    region: shapely.Polygon | None = None) -> Deployment:
    """Load ``id x y`` rows (whitespace or comma separated, ``#`` comments) from ``path``.

    A first row of three non-numeric names (a CSV header such as ``id,x,y``) is skipped.
    The file is UTF-8 (a byte-order mark is allowed and ignored); ids are decimal integers
    that fit 64 bits, coordinates plain decimal numbers (``1e3`` yes; ``1_0``, ``inf``,
    ``nan``, ``0x10`` no), at most :data:`~sedmag.core.config.MAX_SENSORS` rows.

    The region defaults to the bounding box of the sensors, padded by one sensor range
    so that static planners and searches have room around the outermost sensors.

    Raises
    ------
    DeploymentError
        For a missing, unreadable, empty or malformed file, duplicate ids, too many
        sensors, or a disconnected graph.
    """
    path = Path(path)
    text = _read_text(path)
    ids: list[int] = []
    xy: list[tuple[float, float]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].replace(",", " ").strip()
        if not line:
            continue
        fields = line.split()
        if not ids and len(fields) == 3 and not any(_is_number(f) for f in fields):
            continue  # a header row
        ident, x, y = _parse_row(path, lineno, raw, fields)
        ids.append(ident)
        xy.append((x, y))
        if len(ids) > MAX_SENSORS:
            raise DeploymentError(f"{path}: more than {MAX_SENSORS} sensors (the limit)")
    if not ids:
        raise DeploymentError(f"{path}: no sensors (expected rows of 'id x y')")
    return checked_deployment(np.asarray(ids, dtype=np.int64), np.asarray(xy, dtype=float),
                              range_m, region=region, source=str(path))
