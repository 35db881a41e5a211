"""``python -m sedmag`` is the ``sedmag`` command."""

from sedmag._entry import main

main()
