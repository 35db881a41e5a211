"""The planning layer: algorithms on what a drone knows, with no simulator in sight.

Visiting orders (:mod:`~sedmag.planning.ordering`: the paper's exact search, the scalable
solver, LKH-3), the sensor graph's hinge test and reduction (:mod:`~sedmag.planning.graph`)
and the paper's expected-path model (:mod:`~sedmag.planning.analysis`). Pure functions of
graphs and numbers: they import only the core and physics layers, and the planners build
on them.
"""
