"""The world layer: the truth side of the simulator.

It alone holds true sensor positions (:mod:`~sedmag.world.truth`), executes the planners'
actions (:mod:`~sedmag.world.flight`), relays the drones' messages
(:mod:`~sedmag.world.station`), applies faults (:mod:`~sedmag.world.faults`), runs the
mission loop (:mod:`~sedmag.world.mission`, :func:`run_mission`) and scores the result
(:mod:`~sedmag.world.score`, :mod:`~sedmag.world.results`). Planners live beside it, in
:mod:`sedmag.planners`, and reach it only through :mod:`sedmag.protocol`: neither layer
imports the other.
"""
