"""The one entry point of the visiting orders: :func:`visiting_order` picks the exact
search or the scalable solver by name.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sedmag.core.errors import PlannerError
from sedmag.planning.ordering.common import VisitingOrder
from sedmag.planning.ordering.exact import exact_dft_order
from sedmag.planning.ordering.scalable import scalable_order

__all__ = ["METHODS", "visiting_order"]

METHODS = ("exact-dft", "scalable")
"""Names accepted by :func:`visiting_order`."""


def visiting_order(
    graph: Any,
    root: int,
    *,
    method: str = "scalable",
    rng: np.random.Generator,
    **options: Any,
) -> VisitingOrder:
    """Visiting order of the sensors by the chosen method (paper Sec. III-A-1).

    Parameters
    ----------
    graph : scipy.sparse.csr_matrix
        Symmetric ``(N, N)`` link lengths, m (absent = no link); connected.
    root : int
        Index of the first sensor.
    method : {"scalable", "exact-dft"}
        :func:`scalable_order` (default) or :func:`exact_dft_order`.
    rng : numpy.random.Generator
        Randomness for the scalable solver (the exact search does not use it).
    **options
        Keyword options of the chosen solver (e.g. ``time_limit_s`` for ``"exact-dft"``).

    Returns
    -------
    VisitingOrder

    Raises
    ------
    ValueError
        (:class:`~sedmag.core.errors.PlannerError`) for an unknown method, naming the valid ones.
    """
    if method == "scalable":
        return scalable_order(graph, root, rng=rng, **options)
    if method == "exact-dft":
        return exact_dft_order(graph, root, **options)
    raise PlannerError(f"unknown visiting-order method {method!r}; valid: {', '.join(METHODS)}")
