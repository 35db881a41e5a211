"""The ``sedmag`` command's entry point: stop signals are handled from the first line.

Importing the CLI loads numpy, scipy, numba and shapely (1-2 CPU-s). A Ctrl-C or SIGTERM
in that time would end the process with Python's traceback; here it prints the CLI's
``sedmag: aborted`` and exits with 128 + the signal's number, as it does later
(:func:`sedmag.cli.main` installs its own handling once loaded).
"""

from __future__ import annotations

import os
import signal
from types import FrameType


def _abort(signum: int, frame: FrameType | None) -> None:
    os.write(2, b"sedmag: aborted\n")
    os._exit(128 + signum)


def main() -> None:
    """Install the early stop handler, then load and run the CLI."""
    previous = {sig: signal.signal(sig, _abort) for sig in (signal.SIGINT, signal.SIGTERM)}
    from sedmag.cli.app import main as cli_main

    for sig, handler in previous.items():
        signal.signal(sig, handler)
    cli_main(process=True)
