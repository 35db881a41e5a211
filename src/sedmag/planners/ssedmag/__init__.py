"""SSEDMAG and SSEDMAG-reduced: SEDMAG with the Smart WSA and graph reduction.

Smart WSA (paper Sec. III-B-1, Figs. 2 and 4) changes how the drone reaches the next
target ``T``; everything it uses is what the drone itself knows: its *beacon log* (every
:class:`~sedmag.protocol.BeaconHeard` it received: where it beaconed and each hearer's
measured distance), the neighbour tables, and the estimates sensors report.

1. *Indirect localization* (Fig. 4a): ``T`` already localized from overheard beacons
   (the drone saw it in ``BeaconHeard.newly_localized``) and its estimate is *trusted*
   (>= k logged beacons measured within ``trust_range_factor * r`` from non-collinear
   waypoints, and within ``r + margin_m`` of every *anchored* neighbour, i.e. one the
   drone reached or trusted). The drone asks for the estimate and, if
   ``fly_to_localized``, flies straight there and beacons once at sensor range; no
   search. An untrusted estimate (far beacons can leave it metres off) is searched.
2. *Two-beacon localization* (Figs. 2, 4b): ``T`` holds beacons from two distinct
   waypoints, so it is at one of the two circle intersections. A candidate within range
   ``r - margin_m`` of a localized sensor that is *not* ``T``'s neighbour, or farther
   than ``r + margin_m`` from a localized neighbour, is impossible. The drone flies to the
   possible one (or, when both remain, to a random one, as WSA) and beacons there.
3. Otherwise WSA (Fig. 4c): beacon at the best visited neighbour (launch, ``d0``), then
   at a random point of the circle of radius ``d0`` (probe), which gives two beacons and
   step 2. Before each step the drone re-checks 1 and 2: a launch beacon can be the
   target's second beacon, a probe beacon its third.

After the beacon at the first candidate the target holds three beacons from
non-collinear points (launch, probe and candidate lie on one circle), so it normally
localizes there. If the reply says the drone picked the wrong candidate, it flies on, as
WSA and the paper's Fig. 4 cost it: to the target's own estimate when the target has
localized, else to the other candidate, and beacons there.

Beacon ranges (``beacon_ranges="paper"``, the default): every beacon at the base range
(the one covering the sensor range, so the target's neighbours overhear, which the
reduced variant relies on), the probe at ``2 d0`` (WSA), and a repeat at higher power
(``repeat_sigmas`` shadowing sigmas more) only when the wanted sensor did not answer;
silence at the first of two candidates sends the drone to the other without a repeat.
``"ramp"`` is the earlier policy: launch ``1.5`` times the estimated link plus 1 m, a
candidate ``1.2`` times the candidates' gap, doubling on silence.

Aimed searches (``aim_launch``, ``aim_probe``, default on): the test of Fig. 2 that rules
out candidates also rules out part of the ring where a target can be (a measured distance
from the parent, or ``d0`` from the launch point). The launch beacon is sent from a point
between the parent and the plausible part of the ring (from the parent if the target is
silent there), and the probe goes to the middle of the plausible arc with a range that
covers every plausible point, at most the paper's ``2 d0``: fewer repeats, shorter and
narrower probes.

SSEDMAG-reduced (Sec. III-B-2): the drone computes the graph reduction of
:mod:`sedmag.planning.graph` from the neighbour tables (each sensor could do it from its 2-hop
table; the result is the same), visits only the fixed sensors in the visiting order
over the reduced graph (root: the fixed sensor nearest by RSS), and lets removed sensors
localize from the beacons sent around their fixed neighbours: they are not targeted
(unless ``serve_removed``). Once all fixed neighbours of a localized removed sensor are
reached, the drone predicts the error of its estimate from the waypoints of the beacons
it holds (``removed_dop_m``); a poorly fixed one gets one base-range beacon beside its
estimate along the worst-fixed direction. The final sweep reaches the sensors still
unlocalized, those the drone never relied on whose estimate is untrusted, and removed
sensors whose estimate contradicts their neighbour table (``removed_margin_m``); a sensor
the drone reached is not searched again because of trust. SEDMAG's sweep then reaches any
sensor left, so the mission ends 100 % localized on a connected deployment.
"""

from sedmag.planners.ssedmag.log import circle_candidates
from sedmag.planners.ssedmag.variants import (
    SsedmagPlanner,
    SsedmagReducedBalancedPlanner,
    SsedmagReducedPlanner,
)

__all__ = ["SsedmagPlanner", "SsedmagReducedPlanner", "SsedmagReducedBalancedPlanner",
           "circle_candidates"]
