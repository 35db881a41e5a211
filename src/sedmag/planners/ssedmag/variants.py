"""The SSEDMAG planners as the registry builds them: their options (frozen dataclasses,
checked on construction) and ``plan``, which starts one drone's mission.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from sedmag.core.validation import Interval, Limit, OneOf
from sedmag.planners.balancing import PREDICTORS
from sedmag.planners.sedmag import SedmagPlanner
from sedmag.planners.ssedmag.run import SsedmagDrone
from sedmag.protocol import (
    MissionBrief,
    PlanGenerator,
)

__all__ = ["SsedmagPlanner", "SsedmagReducedPlanner", "SsedmagReducedBalancedPlanner"]


@dataclass(frozen=True)
class SsedmagPlanner(SedmagPlanner):
    """SSEDMAG: SEDMAG with the Smart WSA (paper Sec. III-B-1).

    Parameters
    ----------
    order_method, exact_max_expansions, exact_time_limit_s, reuse_tol_m, sweep_rounds,
    sweep_radius_m :
        as :class:`~sedmag.planners.sedmag.SedmagPlanner`.
    reduced : visit only the fixed sensors of the graph reduction (SSEDMAG-reduced).
    fly_to_localized : fly to an indirectly localized target's estimate (paper Fig. 4a,
        path ``d0``); False skips the flight (the next launch flies where it must).
    beacon_at_localized : beacon once at that estimate (sensor range): the target gets
        one near beacon (an estimate from far overheard beacons can be metres off), its
        neighbours overhear, and the beacon serves as the next launch beacon.
    trust_range_factor : beacons measured farther than this times the sensor range are
        not trusted for skipping a target or for a two-beacon fix (their absolute error
        is large); such targets are searched as usual.
    removed_trust_range_factor : the same for sensors the reduction removed (reduced
        variant only); larger, so that they localize from the beacons sent around their
        fixed neighbours without being visited (the point of the reduction).
    margin_m : slack of the neighbourhood test of two-beacon localization, m.
    min_baseline_m : two waypoints closer than this do not make a two-beacon fix, m.
    merge_m : candidates closer than this are one point, m.
    balance : with several drones, balance the cells' predicted localization times
        (:mod:`sedmag.planners.balancing`): ``"none"``, ``"paper"`` (the paper's
        statistical estimate) or ``"tour"`` (planned route plus expected search cost).
    beacon_ranges : ``"paper"`` (default): every beacon at the base range (the sensor
        range), the WSA probe at ``2 d0``, a repeat at double power only when the wanted
        sensor did not answer. ``"ramp"``: the launch beacon covers ``1.5`` times the
        estimated link plus 1 m and a candidate's ``1.2`` times the candidates' gap.
    repeat_sigmas : under the paper's policy, a repeat raises the power by this many
        shadowing sigmas (the radio's ``sigma_db``): with sigma sqrt(3) dB and exponent
        3.3, 1.27 times the range.
    removed_margin_m : reduced variant: the final sweep also reaches a removed sensor whose
        estimate its neighbour table contradicts with this slack (the test of Fig. 2: within
        ``r - removed_margin_m`` of an anchored non-neighbour or beyond ``r +
        removed_margin_m`` from an anchored neighbour), m; None: only the unlocalized.
    serve_removed : reduced variant: also search each removed sensor whose estimate is
        not trusted once all its fixed neighbours are reached, and in the final sweep.
        Default False, as the paper: removed sensors are not targeted; they localize
        from the beacons they overhear, and only those still unlocalized are swept.
    aim_probe : aim the WSA probe (default True): when the test of Fig. 2 rules out part
        of the circle of radius ``d0`` about the launch point where the target can be,
        the probe goes to the middle of the widest plausible arc and its range covers
        every plausible point (at most the paper's ``2 d0``, which still "guarantees ST
        coverage" of where the target can be). False: WSA's random bearing at ``2 d0``.
    aim_launch : aim the launch beacon (default True): when the test rules out part of the
        ring about the parent where the target can be, the launch beacon (base range) is
        sent from a point between the parent and the plausible part, so that the target
        hears it without a repeat and ``d0`` is short; if the target is silent there, the
        drone launches from the parent as before. False: always from the parent.
    removed_dop_m : reduced variant: once all fixed neighbours of a localized removed
        sensor are reached (or in the final sweep), the drone predicts the error of its
        estimate from the waypoints of the beacons it holds (the Cramer-Rao bound of the
        sensor's log-range fit at its estimate, m per dB of shadowing sigma); above this,
        one base-range beacon ``dop_offset_m`` from the estimate along the worst-fixed
        direction. None: removed sensors get no such beacon.
    dop_offset_m : distance of that beacon from the sensor's estimate, m.
    """

    name: str = "ssedmag"
    reduced: bool = False
    fly_to_localized: bool = True
    beacon_at_localized: bool = True
    trust_range_factor: float = 1.0
    removed_trust_range_factor: float = 3.0
    margin_m: float = 1.0
    min_baseline_m: float = 1.0
    merge_m: float = 0.3
    balance: str = "none"
    beacon_ranges: str = "paper"
    repeat_sigmas: float = 2.0
    removed_margin_m: float | None = 2.0
    serve_removed: bool = False
    aim_probe: bool = True
    aim_launch: bool = True
    removed_dop_m: float | None = 0.75
    dop_offset_m: float = 2.5

    limits: ClassVar[dict[str, Limit]] = {
        "balance": OneOf(("none", *PREDICTORS)),
        "beacon_ranges": OneOf(("paper", "ramp")),
        "repeat_sigmas": Interval(0, 20, closed="right"),
        "removed_margin_m": Interval(0, 100, unit="m"),
        "removed_dop_m": Interval(0, 100, unit="m"),
        "dop_offset_m": Interval(0, 100, unit="m"),
        "trust_range_factor": Interval(0, 100, closed="right"),
        "removed_trust_range_factor": Interval(0, 100, closed="right"),
        "margin_m": Interval(0, 100, unit="m"),
        "min_baseline_m": Interval(0, 100, unit="m"),
        "merge_m": Interval(0, 100, unit="m"),
    }

    def plan(self, brief: MissionBrief, rng: np.random.Generator) -> PlanGenerator:
        """Fly one drone's SSEDMAG mission (see the module docstring); with several
        drones each serves its own cell (:mod:`sedmag.planners.sectors`)."""
        return SsedmagDrone(self, brief, rng).run()


@dataclass(frozen=True)
class SsedmagReducedPlanner(SsedmagPlanner):
    """SSEDMAG-reduced: SSEDMAG over the fixed sensors of the graph reduction
    (paper Sec. III-B-2, :func:`sedmag.planning.graph.graph_reduction`)."""

    name: str = "ssedmag-reduced"
    reduced: bool = True


@dataclass(frozen=True)
class SsedmagReducedBalancedPlanner(SsedmagPlanner):
    """SSEDMAG-reduced with localization-time balancing between drones (paper
    Sec. III-C, :mod:`sedmag.planners.balancing`); with one drone it is SSEDMAG-reduced."""

    name: str = "ssedmag-reduced-balanced"
    reduced: bool = True
    balance: str = "paper"
