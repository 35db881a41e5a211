"""Sensors' visiting order (paper Sec. III-A-1): the ``planning.ordering`` package.

SEDMAG's drone knows the sensor graph ``G(V, E)``: vertices are sensors, an edge joins two
neighbouring sensors and weighs their RSS-estimated distance (m). Starting from the root (the
sensor closest to the drone), it visits every sensor once, moving between consecutive targets
along shortest paths of ``G``. The paper (Sec. III-A-1) enumerates every depth-first tree (DFT)
of ``G`` from the root, costs each by the length of the walk that visits its nodes in DFS
order, and keeps the cheapest. This module provides

* :func:`exact_dft_order`, that paper-faithful search, made practical by branch and bound with
  a budget of expanded states (exponential in the worst case, as in the paper; the budget
  is counted, not timed, so the result does not depend on the machine's load; an opt-in
  wall-time limit exists and makes the result machine-dependent);
* :func:`scalable_order`, an open travelling-salesman path from the root over the
  shortest-path metric of ``G``, followed by a repair that makes the order *feasible*, i.e.
  every sensor after the root is adjacent in ``G`` to an earlier one (so WSA can always
  start from a visited neighbour). Up to ``dense_max_n`` sensors (default 2,000) the path
  is LKH-3's (through ``elkai``) on the dense integer matrix of graph distances in
  millimetres, with a dummy node that fixes the root and frees the end; its seed comes from
  the caller's generator and its budget is counted in trials, so the order is reproducible.
  Beyond that, or with ``dense_max_n=0``, a sparse solver (nearest-neighbour start, 2-opt
  and Or-opt with candidate lists, iterated local search) that needs no ``N x N`` matrix,
  compiled with numba (``oracle_kernels``, ``tour_kernels``); its pure-Python form stays
  (:func:`~sedmag.planning.ordering.scalable._sparse_order_python`) as the reference the
  tests compare it with.

Definitions
-----------
visiting order
    A permutation of ``range(N)`` whose first entry is the root.
planned length (m)
    ``sum_k d(order[k], order[k+1])`` with ``d`` the shortest-path distance in ``G`` (Dijkstra
    on the estimated weights), exactly how the paper costs a DFT's visiting order.
feasible
    Every node after the first has an edge to at least one node earlier in the order. Every
    DFS order is feasible.

Modules
-------
``common``  the result type, planned lengths, feasibility; ``exact``  the paper's search;
``scalable``  the scalable solver; ``lkh``  LKH-3 through elkai; ``oracle`` and ``tour``
the sparse solver's distances and local search, with their compiled forms
``oracle_kernels`` and ``tour_kernels``; ``visiting``  :func:`visiting_order`, the one
entry point.
"""

from sedmag.planning.ordering.common import VisitingOrder, is_feasible, planned_length
from sedmag.planning.ordering.exact import exact_dft_order
from sedmag.planning.ordering.lkh import lkh_open_path
from sedmag.planning.ordering.scalable import scalable_order
from sedmag.planning.ordering.visiting import METHODS, visiting_order

__all__ = [
    "VisitingOrder",
    "planned_length",
    "is_feasible",
    "exact_dft_order",
    "scalable_order",
    "lkh_open_path",
    "visiting_order",
    "METHODS",
]
