"""The core layer: configuration, validation, errors and the version.

It imports nothing else of sedmag, so every other layer can build on it. The
configuration carries the two laws its parameters define: the link budget
(:mod:`sedmag.core.pathloss`), from which a radio's range follows, and the rotary-wing
power curve (:class:`~sedmag.core.config.RotaryWing`).
"""
