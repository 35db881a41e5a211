"""Expected drone path per target under the Smart WSA (paper Sec. III-C-a, eqs. 4-11, Fig. 4).

The paper's model: when the drone goes for the next target, the target has already
received ``N_B`` beacons from the ``k`` sensors visited so far, each visited sensor being
within range with probability ``N0 / N`` (``N0 = pi r^2 delta``, eq. 6). Seven cases
(Fig. 4, eqs. 4-5) give the path to the target:

=====  =======================================  ============================  =============
case   situation                                probability                   length
=====  =======================================  ============================  =============
a      ``N_B >= 3``: localized already          ``P(N_B >= 3)``               ``d0``
b      ``N_B = 2``, two-beacon fix              ``P(N_B = 2) Y``              ``d0``
c      ``N_B = 2``, right candidate first       ``P(N_B = 2) (1 - Y) / 2``    ``d0``
d      ``N_B = 2``, wrong candidate first       ``P(N_B = 2) (1 - Y) / 2``    ``d0 + 4 d0/pi``
e      ``N_B = 1``, fix after the probe         ``P(N_B = 1) Z``              ``d0 + 4 d0/pi``
f      ``N_B = 1``, right candidate first       ``P(N_B = 1) (1 - Z) / 2``    ``d0 + 4 d0/pi``
g      ``N_B = 1``, wrong candidate first       ``P(N_B = 1) (1 - Z) / 2``    ``d0 + 8 d0/pi``
=====  =======================================  ============================  =============

``Y = 1 - (1 - N1/N)^(k-2)`` and ``Z = 1 - (1 - N1/N)^(k-1)`` (eqs. 7-8) are the chances
that some visited sensor lies in the *gray area* (in range of the wrong candidate, not of
the right one), which holds ``N1`` sensors on average (eqs. 9-11). The ``N_B = 0`` case
(a plain WSA) is missing from eq. 5; we give it WSA's mean ``d0 (1 + 8/pi)``.

What is wrong as written. Eq. 9 gives ``E[N1] = delta (0.9 r^7 - 0.74 r^6)(pi^2/2 + 2)``,
which is ``m^5`` per ``m^2`` times... i.e. it has units of m^5, not a count: at the paper's
``r = 12.59`` m and ``delta = 0.048`` it is ~1.4e7 sensors, more than the network holds, so
``N1/N > 1`` and ``Y``, ``Z`` leave [0, 1] (:func:`paper_expected_path` clips them). Eq. 11's
"density" ``f(theta) = 0.9 r^5 - 0.74 r^4`` does not integrate to 1 over theta either.

Corrected estimator (:func:`expected_path_per_target`):

* ``N1 = delta * A_gray(g)``, with ``A_gray(g) = pi r^2 - lens(g)`` the part of the wrong
  candidate's disc outside the right one's, ``g = 2 d0 sin(phi)`` the candidates' gap and
  ``phi`` uniform on (0, pi) (the probe's random direction, paper eq. 1), averaged over
  ``phi``; only *visited* sensors can rule a candidate out, so the per-sensor chance is
  ``A_gray / A``.
* ``d0`` in case (a) is the drone's hop to the next target along the visiting order: for an
  open path through ``N`` random points of area ``A`` that is ``~0.7124 sqrt(A / N)``
  (Beardwood-Halton-Hammersley); in the search cases the drone first flies that hop to the
  target's parent and then searches from a link's distance, ``2 r / 3`` on average.
* The expectation is averaged over the mission, ``k = 0 .. N-1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["PathModel", "paper_expected_path", "expected_path_per_target", "gray_area",
           "BHH_CONSTANT"]

#: Beardwood-Halton-Hammersley constant of the shortest tour through random points (2-D).
BHH_CONSTANT = 0.7124

_LENGTH_FACTORS = np.array([1.0, 1.0, 1.0, 1.0 + 4 / math.pi, 1.0 + 4 / math.pi,
                            1.0 + 4 / math.pi, 1.0 + 8 / math.pi, 1.0 + 8 / math.pi])


@dataclass(frozen=True)
class PathModel:
    """Expected path to one target.

    Attributes
    ----------
    expected_m : expected path to the target, m.
    probabilities : (8,) probabilities of cases a-g of eq. 5 and of ``N_B = 0`` (WSA).
    lengths_m : (8,) path of each case, m.
    y, z : the two-beacon fix probabilities of eqs. 7-8 (clipped to [0, 1]).
    n1 : expected number of sensors in the gray area (eq. 9, or the corrected count).
    """

    expected_m: float
    probabilities: np.ndarray
    lengths_m: np.ndarray
    y: float
    z: float
    n1: float


def _cases(k: int, n: int, p_hear: float, p_gray: float) -> tuple[np.ndarray, float, float]:
    """Case probabilities of eq. 5 (plus ``N_B = 0``) after ``k`` visited sensors."""
    p_hear = min(max(p_hear, 0.0), 1.0)
    p_gray = min(max(p_gray, 0.0), 1.0)
    from scipy.stats import binom  # 0.5-1 CPU s to import: on first use

    pm = binom.pmf([0, 1, 2], k, p_hear) if k > 0 else np.array([1.0, 0.0, 0.0])
    p3 = max(1.0 - pm.sum(), 0.0)
    y = 1.0 - (1.0 - p_gray) ** max(k - 2, 0)
    z = 1.0 - (1.0 - p_gray) ** max(k - 1, 0)
    probs = np.array([p3, pm[2] * y, pm[2] * (1 - y) / 2, pm[2] * (1 - y) / 2, pm[1] * z,
                      pm[1] * (1 - z) / 2, pm[1] * (1 - z) / 2, pm[0]])
    return probs, y, z


def paper_expected_path(density_per_m2: float, range_m: float, n: int, k: int, *,
                        d0_m: float | None = None) -> PathModel:
    """The paper's eqs. 4-11, as written, for the target after ``k`` visited sensors.

    Parameters
    ----------
    density_per_m2 : sensor density delta, 1/m^2.
    range_m : sensor range r, m.
    n : number of sensors N.
    k : sensors visited so far (0 <= k < N).
    d0_m : distance from the drone's waypoint to the target, m (default ``2 r / 3``, the
        mean distance to a neighbour).

    Returns
    -------
    PathModel, with ``n1`` from eq. 9 (not clipped) and ``y``, ``z`` clipped to [0, 1].
    """
    r, delta = float(range_m), float(density_per_m2)
    d0 = 2.0 * r / 3.0 if d0_m is None else float(d0_m)
    n0 = math.pi * r * r * delta
    n1 = delta * (0.9 * r**7 - 0.74 * r**6) * (math.pi**2 / 2 + 2)
    probs, y, z = _cases(k, n, n0 / n, n1 / n)
    lengths = d0 * _LENGTH_FACTORS
    return PathModel(float(probs @ lengths), probs, lengths, y, z, n1)


def gray_area(gap_m: np.ndarray | float, range_m: float) -> np.ndarray:
    """Area (m^2) of a disc of radius ``range_m`` outside another one ``gap_m`` away (m)."""
    g = np.minimum(np.asarray(gap_m, dtype=float), 2.0 * range_m)
    r = float(range_m)
    lens = 2 * r * r * np.arccos(g / (2 * r)) - 0.5 * g * np.sqrt(np.maximum(4 * r * r - g * g,
                                                                              0.0))
    return math.pi * r * r - lens


def expected_path_per_target(density_per_m2: float, range_m: float, n: int, *,
                             area_m2: float | None = None, d0_m: float | None = None,
                             hop_m: float | None = None,
                             stop_at_first_candidate: bool = True) -> float:
    """Corrected expected drone path per target (m), averaged over a whole mission.

    The estimator a balancing step needs: feed it a sector's density, the sensors' range
    and the sector's sensor count, get the mean path per target; multiply by the count
    and divide by the speed for the sector's expected localization time (paper eq. 3).

    Parameters
    ----------
    density_per_m2 : sensor density delta, 1/m^2.
    range_m : sensor range r, m.
    n : number of sensors to localize N (>= 1).
    area_m2 : area of the region, m^2 (default ``n / density``).
    d0_m : search radius, the parent-to-target distance, m (default ``2 r / 3``).
    hop_m : the drone's mean hop between consecutive targets, m (default
        ``BHH_CONSTANT * sqrt(area / n)``).
    stop_at_first_candidate : the drone stops at the first candidate once the target has
        localized there (our SWSA, :mod:`sedmag.planners.ssedmag`): the wrong-first cases
        (d, g) then cost what the right-first ones (c, f) cost. False: the paper's WSA.

    Returns
    -------
    float
        Expected path per target, m (see the module notes for the corrections).
    """
    if n < 1 or density_per_m2 <= 0 or range_m <= 0:
        raise ValueError("need n >= 1, density_per_m2 > 0 and range_m > 0")
    r, delta = float(range_m), float(density_per_m2)
    area = n / delta if area_m2 is None else float(area_m2)
    d0 = 2.0 * r / 3.0 if d0_m is None else float(d0_m)
    hop = BHH_CONSTANT * math.sqrt(area / n) if hop_m is None else float(hop_m)
    phi = (np.arange(64) + 0.5) * math.pi / 64
    a_gray = float(gray_area(2.0 * d0 * np.sin(phi), r).mean())
    p_hear = min(math.pi * r * r / area, 1.0)
    p_gray = min(a_gray / area, 1.0)
    factors = _LENGTH_FACTORS.copy()
    if stop_at_first_candidate:
        factors[3], factors[6] = factors[2], factors[5]
    search = d0 * (factors - 1.0)  # beyond the first leg
    lengths = hop + search
    ks = np.unique(np.linspace(0, n - 1, min(n, 200)).astype(int))
    # _cases for every k at once (binom.pmf of 0 trials is [1, 0, 0], as _cases takes it)
    from scipy.stats import binom

    pm = binom.pmf(np.arange(3)[None, :], ks[:, None], p_hear)
    p3 = np.maximum(1.0 - pm.sum(axis=1), 0.0)
    y = 1.0 - (1.0 - p_gray) ** np.maximum(ks - 2, 0)
    z = 1.0 - (1.0 - p_gray) ** np.maximum(ks - 1, 0)
    probs = np.column_stack([p3, pm[:, 2] * y, pm[:, 2] * (1 - y) / 2, pm[:, 2] * (1 - y) / 2,
                             pm[:, 1] * z, pm[:, 1] * (1 - z) / 2, pm[:, 1] * (1 - z) / 2,
                             pm[:, 0]])
    return float((probs @ lengths).mean())
