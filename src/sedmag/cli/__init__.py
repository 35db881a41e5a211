"""The command line (click): ``sedmag planners``, ``run``, ``sweep``, ``reproduce``,
``warmup``.

:mod:`~sedmag.cli.app` is the command group and the error contract around every command,
:mod:`~sedmag.cli.options` declares each shared option once, :mod:`~sedmag.cli.faults` the
fault options, and :mod:`~sedmag.cli.run`, :mod:`~sedmag.cli.sweep` and
:mod:`~sedmag.cli.reproduce` one command each; :mod:`~sedmag.cli.warmup` compiles the
kernels once and holds the cold-cache check behind the first mission's note. The CLI is
the top layer: it may import any other, and none imports it.
"""

from sedmag.cli.app import cli, main

__all__ = ["cli", "main"]
