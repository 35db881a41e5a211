"""``sedmag.bounds``, the documented home of the Cramer-Rao bounds: they live in
:mod:`sedmag.physics.bounds` and are the same objects here."""

from sedmag.physics.bounds import position_crlb, position_crlb_ragged

__all__ = ["position_crlb", "position_crlb_ragged"]
