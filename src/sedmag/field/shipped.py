"""Deployments shipped inside the package, by name (``--deployment intel-lab``).

The files live in ``sedmag/data`` and are found with :mod:`importlib.resources`, so a
name works from an installed wheel as well as from the source tree.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["SHIPPED_DEPLOYMENTS", "resolve_deployment", "shipped_path"]

#: Shipped deployment names and their files in ``sedmag/data``.
SHIPPED_DEPLOYMENTS: dict[str, str] = {
    "intel-lab": "intel-lab-motes.txt",
}


def shipped_path(name: str) -> Path:
    """The file of shipped deployment ``name``.

    Raises
    ------
    KeyError
        If ``name`` is not shipped.
    """
    filename = SHIPPED_DEPLOYMENTS[name]
    return Path(str(resources.files("sedmag").joinpath("data", filename)))


def resolve_deployment(name_or_path: str) -> str:
    """``name_or_path`` itself when it is an existing file, else the shipped file of that
    name, else ``name_or_path`` unchanged (loading it then reports the missing file).

    A file in the working directory wins over a shipped name, so a user's own
    ``intel-lab`` file is never shadowed.
    """
    if Path(name_or_path).is_file() or name_or_path not in SHIPPED_DEPLOYMENTS:
        return name_or_path
    return str(shipped_path(name_or_path))
