"""Frozen configuration dataclasses with the paper's defaults (Table 1, Sec. IV-A).

Every physical quantity carries its unit in the field name or docstring. The dataclasses
validate themselves in ``__post_init__`` so a bad value fails where it is made, with a
message that names the value and the fix.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from sedmag.core.errors import ConfigError, ConfigTypeError
from sedmag.core.pathloss import A2G_ENVIRONMENTS, range_for_power
from sedmag.core.validation import Interval, Limit, OneOf, check_fields

__all__ = ["RadioConfig", "DroneConfig", "RotaryWing", "ENERGY_MODELS", "LocalizationConfig",
           "Scenario", "DEFAULT_REGION", "MAX_SENSORS", "MAX_LINKS", "MAX_DRONE_SENSORS",
           "MAX_COORDINATE_M", "MAX_SIGMA_DB", "LAYOUTS", "polygon_area", "expected_links",
           "check_drone_sensors", "RADIO_PRESETS", "radio_preset"]

#: The paper's monitoring area: 100 m x 100 m, as polygon vertices (m).
DEFAULT_REGION: tuple[tuple[float, float], ...] = ((0.0, 0.0), (100.0, 0.0), (100.0, 100.0),
                                                   (0.0, 100.0))


#: Reception models of :class:`RadioConfig` (see its ``reception`` attribute).
RECEPTION_MODELS = ("measured", "disk")

#: Beacon channels of :class:`RadioConfig` (see its ``channel`` attribute).
CHANNELS = ("paper", "a2g")

#: The largest field a mission accepts (generated or loaded), sensors. Missions are
#: measured up to 1e6 sensors (docs/scale.md: 100 drones on a uniform field at the
#: paper's density, 3.7-15.1 GB peak); beyond that memory, not an algorithm, is the
#: limit, so more is refused instead of attempted.
MAX_SENSORS = 1_000_000

#: The most sensor-to-sensor links a field may have (both the neighbour tables and the
#: radio's state grow with them): 1,000,000 uniform sensors at the paper's density have
#: about 12 million (mean degree 24). A dense field (``--sensors 30000 --region-size
#: 100``, mean degree ~1500) is refused before it is drawn instead of exhausting memory.
MAX_LINKS = 15_000_000

#: The most drone-sensor pairs a mission may have (drones x sensors): each drone keeps
#: state for every sensor of the field (some 30 bytes each), so 100 drones over
#: 1,000,000 sensors, the largest mission measured (docs/scale.md), hold about 3 GB.
MAX_DRONE_SENSORS = 100_000_000

#: The largest |coordinate| of a region vertex or sensor, m (10,000 km: any planar frame
#: on Earth). Larger values are refused so that areas and distances stay finite.
MAX_COORDINATE_M = 1e7

#: The largest shadowing standard deviation, dB. At 20 dB one standard deviation
#: already multiplies a reported distance by 10**(20 / 33) ~ 4 (exponent 3.3); beyond it
#: the RSS-to-distance model carries no information and distances overflow.
MAX_SIGMA_DB = 20.0

#: Field generators (see :mod:`sedmag.field.deployment`).
LAYOUTS = ("grown", "uniform", "clustered", "hotspot")

#: The CC2420's highest output power, dBm: the default ceiling of the drone's power control.
MAX_DRONE_POWER_DBM = 0.0

#: Names accepted by ``DroneConfig.energy_model`` / ``--energy-model``
#: (:mod:`sedmag.physics.energy`).
ENERGY_MODELS = ("paper", "rotary-wing")


def _require(ok: bool, message: str) -> None:
    if not ok:
        raise ConfigError(message)


def check_drone_sensors(drones: int, sensors: int) -> None:
    """Refuse a mission of more than :data:`MAX_DRONE_SENSORS` drone-sensor pairs."""
    _require(drones * sensors <= MAX_DRONE_SENSORS,
             f"drones={drones} over {sensors} sensors: every drone keeps state for every "
             f"sensor, and at most {MAX_DRONE_SENSORS} drone-sensor pairs are supported "
             f"(100 drones over 1,000,000 sensors): use fewer drones or sensors")


def polygon_area(points: Sequence[tuple[float, float]]) -> float:
    """Area of a simple polygon (m^2) by the shoelace formula."""
    total = 0.0
    for (x0, y0), (x1, y1) in zip(points, [*points[1:], points[0]], strict=True):
        total += x0 * y1 - x1 * y0
    return abs(total) / 2.0


def expected_links(n: int, area_m2: float, range_m: float) -> float:
    """Expected links of ``n`` uniform sensors in ``area_m2`` at range ``range_m``: each of
    the ``n (n - 1) / 2`` pairs is a link with probability ``pi r^2 / area`` (at most 1;
    an over-estimate near the edges)."""
    return n * (n - 1) / 2 * min(1.0, math.pi * range_m * range_m / area_m2)


def _region_tuple(region: object) -> tuple[tuple[float, float], ...]:
    """``region`` as a tuple of finite (x, y) pairs within MAX_COORDINATE_M, or an error."""
    if hasattr(region, "tolist") and not isinstance(region, (str, bytes)):
        region = region.tolist()  # a numpy array of vertices
    if isinstance(region, (str, bytes)) or not isinstance(region, Sequence):
        raise ConfigTypeError(f"region={region!r}: must be a sequence of (x, y) vertices, m")
    out = []
    for point in region:
        ok = (isinstance(point, Sequence) and not isinstance(point, (str, bytes))
              and len(point) == 2
              and all(isinstance(c, numbers.Real) and not isinstance(c, bool) for c in point))
        if not ok:
            raise ConfigTypeError(f"region vertex {point!r}: must be a pair of numbers (x, y), m")
        x, y = float(point[0]), float(point[1])
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ConfigError(f"region vertex ({x}, {y}): coordinates must be finite, m")
        if max(abs(x), abs(y)) > MAX_COORDINATE_M:
            raise ConfigError(f"region vertex ({x:g}, {y:g}): coordinates must be within "
                              f"+-{MAX_COORDINATE_M:g} m")
        out.append((x, y))
    if len(out) < 3:
        raise ConfigError("region needs at least 3 vertices")
    return tuple(out)


def _failure_pair(value: object, drones: int) -> tuple[int, float]:
    """``value`` as a checked (drone index, mission time s) pair, or an error."""
    ok = (isinstance(value, Sequence) and not isinstance(value, (str, bytes))
          and len(value) == 2 and isinstance(value[0], numbers.Integral)
          and not isinstance(value[0], bool) and isinstance(value[1], numbers.Real)
          and not isinstance(value[1], bool))
    if not ok:
        raise ConfigTypeError(f"drone_failure={value!r}: must be a pair (drone index, "
                              f"mission time in s), or a sequence of such pairs")
    assert isinstance(value, Sequence)
    drone, at = int(value[0]), float(value[1])
    if not 0 <= drone < drones:
        raise ConfigError(f"drone_failure drone {drone}: not a drone of this mission (drones "
                          f"are 0..{drones - 1})")
    if not (math.isfinite(at) and at >= 0):
        raise ConfigError(f"drone_failure time {at:g}: must be a finite mission time >= 0 s")
    return drone, at


def _drone_failure(value: object, drones: int
                   ) -> tuple[int, float] | tuple[tuple[int, float], ...]:
    """``value`` checked: one failure as the pair ``(drone, time_s)``, several as a tuple
    of pairs in drone order (one per drone); a sequence of one pair is that pair."""
    if (isinstance(value, Sequence) and not isinstance(value, (str, bytes)) and value
            and isinstance(value[0], Sequence) and not isinstance(value[0], (str, bytes))):
        pairs = [_failure_pair(v, drones) for v in value]
        seen: dict[int, float] = {}
        for drone, at in pairs:
            if drone in seen:
                raise ConfigError(f"drone_failure: drone {drone} fails twice (at {seen[drone]:g} "
                                  f"s and {at:g} s); give one failure per drone")
            seen[drone] = at
        return pairs[0] if len(pairs) == 1 else tuple(sorted(pairs))
    return _failure_pair(value, drones)


@dataclass(frozen=True)
class RadioConfig:
    """IEEE 802.15.4 Annex E radio (paper eq. 12) with log-normal shadowing.

    Attributes
    ----------
    tx_power_dbm : sensor (and default drone) transmit power, dBm (paper: -25).
    sensitivity_dbm : receiver sensitivity, dBm (paper: -90).
    pl_ref_db : path loss at the reference distance, dB (58.5 at 8 m).
    ref_distance_m : reference distance of the path-loss law, m (8).
    exponent : path-loss exponent (3.3).
    sigma_db : shadowing standard deviation, dB. The paper says "variance 3", so the
        default is sqrt(3); pass 3.0 to read it as a standard deviation.
    two_slope : use the standard's two-slope form (free space, 40.2 + 20 log10 d, up to
        8 m) instead of eq. 12 at all distances.
    channel : the drone-to-sensor channel of beacons. ``"paper"`` (default): the law above
        with shadowing ``sigma_db``, as for sensor-to-sensor links. ``"a2g"``: the
        air-to-ground model of Al-Hourani et al. 2014 (:mod:`sedmag.physics.radio`): free
        space (40.2 + 20 log10 d dB at 2.4 GHz) plus an excess loss per link state, line
        of sight with a probability that grows with the elevation angle, shadowing
        ``sigma_db`` in line of sight and ``nlos_sigma_db`` without; a sensor turns RSS
        into distance by the line-of-sight law. Hello links stay on the law above.
    a2g_environment : ``suburban``, ``urban``, ``dense-urban`` or ``highrise-urban``
        (the parameters of :data:`sedmag.core.pathloss.A2G_ENVIRONMENTS`).
    nlos_sigma_db : shadowing without line of sight, dB (5.3: the upper end of the
        2.8-5.3 dB measured over suburban and open fields, Khawaja et al. 2017).
    reception : who hears a transmission. ``"measured"`` (default): a receiver hears it
        iff the RSS it measures (the same shadowed draw from which it reports its
        distance) is at least the sensitivity, so the set of hearers tells a planner
        nothing that the reported distances do not. ``"disk"``: iff the noise-free RSS
        is, i.e. iff the true distance is within range (the paper's implicit model; a
        planner can read true distances from who hears, see docs/assumptions.md).
    """

    tx_power_dbm: float = -25.0
    sensitivity_dbm: float = -90.0
    pl_ref_db: float = 58.5
    ref_distance_m: float = 8.0
    exponent: float = 3.3
    sigma_db: float = math.sqrt(3.0)
    two_slope: bool = False
    reception: str = "measured"
    channel: str = "paper"
    a2g_environment: str = "suburban"
    nlos_sigma_db: float = 5.3

    limits: ClassVar[dict[str, Limit]] = {
        "tx_power_dbm": Interval(-100, 30, unit="dBm"),
        "sensitivity_dbm": Interval(-200, 30, unit="dBm"),
        "pl_ref_db": Interval(0, 200, unit="dB"),
        "ref_distance_m": Interval(0, 1000, closed="right", unit="m"),
        "exponent": Interval(1, 10, unit=""),
        "sigma_db": Interval(0, MAX_SIGMA_DB, unit="dB"),
        "reception": OneOf(RECEPTION_MODELS),
        "channel": OneOf(CHANNELS),
        "a2g_environment": OneOf(tuple(A2G_ENVIRONMENTS)),
        "nlos_sigma_db": Interval(0, MAX_SIGMA_DB, unit="dB"),
    }

    def __post_init__(self) -> None:
        check_fields(self)
        _require(self.tx_power_dbm > self.sensitivity_dbm,
                 f"tx_power_dbm={self.tx_power_dbm} must exceed sensitivity_dbm="
                 f"{self.sensitivity_dbm}, or nothing is ever heard")

    @property
    def sensor_range_m(self) -> float:
        """Nominal range of a sensor (and of the drone at the same power), m.

        The distance at which received power equals the sensitivity:
        ``8 * 10**(6.5/33)`` ~ 12.59 m at the paper's values.
        """
        return range_for_power(self.tx_power_dbm, self)


#: Named radio settings (``--radio-preset``; docs/real-world.md). ``paper``: the paper's
#: Table 1 (-25 dBm, -90 dBm sensitivity, IEEE 802.15.4 Annex E path loss), a 12.59 m
#: range. ``cc2420-0dbm``: a typical 802.15.4 radio (TI CC2420) at its highest output,
#: 0 dBm, with the datasheet's guaranteed sensitivity (-90 dBm; -95 dBm typical) under the
#: same path-loss law: a 72.1 m range, so a drone can fly at 20-30 m above the sensors.
RADIO_PRESETS: dict[str, dict[str, float]] = {
    "paper": {},
    "cc2420-0dbm": {"tx_power_dbm": 0.0, "sensitivity_dbm": -90.0},
}


def radio_preset(name: str, **overrides: object) -> RadioConfig:
    """The :class:`RadioConfig` of preset ``name`` (:data:`RADIO_PRESETS`), with
    ``overrides`` (fields of :class:`RadioConfig`; ``None`` values are ignored)."""
    if name not in RADIO_PRESETS:
        raise ConfigError(f"radio preset {name!r}: unknown; choose one of "
                          f"{', '.join(RADIO_PRESETS)}")
    given = {k: v for k, v in overrides.items() if v is not None}
    return RadioConfig(**{**RADIO_PRESETS[name], **given})  # type: ignore[arg-type]


_G = 9.80665  # standard gravity, m/s^2


def _finite_at_least(value: float, low: float, *, strict: bool) -> bool:
    """Whether ``value`` is a finite number above ``low`` (or at it, unless ``strict``)."""
    if not isinstance(value, numbers.Real):
        return False
    x = float(value)
    return math.isfinite(x) and (x > low if strict else x >= low)

# Gauss-Legendre nodes on [0, 1] for the acceleration phases (P is smooth in V).
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X, _GL_W = (_GL_X + 1.0) / 2.0, _GL_W / 2.0


@dataclass(frozen=True)
class RotaryWing:
    """Rotary-wing propulsion parameters (Zeng, Xu and Zhang 2019, Table I) and the
    power curve they define (their eq. 12; the model is described in
    :mod:`sedmag.physics.energy`, which charges a mission with it).

    Attributes
    ----------
    blade_profile_w : P0, blade profile power in hover, W (79.86).
    induced_w : Pi, induced power in hover, W (88.63).
    tip_speed_mps : U_tip, rotor blade tip speed, m/s (120).
    induced_velocity_mps : v0, mean rotor induced velocity in hover, m/s (4.03).
    fuselage_drag_ratio : d0 (0.6).
    air_density_kg_m3 : rho, kg/m^3 (1.225).
    rotor_solidity : s (0.05).
    rotor_disc_area_m2 : A, m^2 (0.503).
    weight_n : W, aircraft weight, N (20); gives the mass for the kinetic energy.
    accel_mps2 : optional acceleration, m/s^2; ``None``: legs are flown at cruise speed
        from end to end (the paper's constant-speed assumption).
    """

    blade_profile_w: float = 79.86
    induced_w: float = 88.63
    tip_speed_mps: float = 120.0
    induced_velocity_mps: float = 4.03
    fuselage_drag_ratio: float = 0.6
    air_density_kg_m3: float = 1.225
    rotor_solidity: float = 0.05
    rotor_disc_area_m2: float = 0.503
    weight_n: float = 20.0
    accel_mps2: float | None = None

    def __post_init__(self) -> None:
        # every parameter is a finite number (an infinite power or speed is no drone)
        for name in ("blade_profile_w", "induced_w", "fuselage_drag_ratio",
                     "air_density_kg_m3", "rotor_solidity", "rotor_disc_area_m2"):
            if not _finite_at_least(getattr(self, name), 0.0, strict=False):
                raise ConfigError(f"RotaryWing.{name}={getattr(self, name)} must be a finite "
                                  f"number >= 0")
        for name in ("tip_speed_mps", "induced_velocity_mps", "weight_n"):
            if not _finite_at_least(getattr(self, name), 0.0, strict=True):
                raise ConfigError(f"RotaryWing.{name}={getattr(self, name)} must be a finite "
                                  f"number > 0")
        if self.accel_mps2 is not None and not _finite_at_least(self.accel_mps2, 0.0,
                                                                strict=True):
            raise ConfigError(f"accel_mps2={self.accel_mps2} must be a finite number > 0 "
                              f"m/s^2 (or None)")

    def power_w(self, speed_mps: float | np.ndarray) -> np.ndarray:
        """Propulsion power P(V), W, at horizontal speed ``speed_mps`` (m/s)."""
        v = np.asarray(speed_mps, dtype=float)
        v0 = self.induced_velocity_mps
        blade = self.blade_profile_w * (1.0 + 3.0 * v**2 / self.tip_speed_mps**2)
        induced = self.induced_w * np.sqrt(np.sqrt(1.0 + v**4 / (4.0 * v0**4))
                                           - v**2 / (2.0 * v0**2))
        parasite = (0.5 * self.fuselage_drag_ratio * self.air_density_kg_m3
                    * self.rotor_solidity * self.rotor_disc_area_m2 * v**3)
        return np.asarray(blade + induced + parasite)

    @property
    def hover_power_w(self) -> float:
        """P(0) = P0 + Pi, W."""
        return float(self.power_w(0.0))

    @property
    def mass_kg(self) -> float:
        """W / g, kg."""
        return self.weight_n / _G

    def leg_energy_j(self, lengths_m: np.ndarray, speed_mps: float) -> float:
        """Energy (J) to fly straight legs of ``lengths_m`` (m) at cruise ``speed_mps``."""
        lengths = np.asarray(lengths_m, dtype=float)
        lengths = lengths[lengths > 0]
        v = speed_mps
        if self.accel_mps2 is None:
            return float(lengths.sum() / v * self.power_w(v))
        a = self.accel_mps2
        ramp = v * v / a  # distance of speeding up plus slowing down to and from v
        peak = np.where(lengths >= ramp, v, np.sqrt(a * lengths))
        # time-integral of P over one ramp 0 -> peak at constant a: (peak/a) * mean P
        ramp_j = (peak / a) * (self.power_w(np.outer(peak, _GL_X)) @ _GL_W)
        cruise_j = np.maximum(lengths - ramp, 0.0) / v * self.power_w(v)
        kinetic_j = 0.5 * self.mass_kg * peak**2
        return float((2.0 * ramp_j + cruise_j + kinetic_j).sum())


@dataclass(frozen=True)
class DroneConfig:
    """The drone: altitude, speed and the energy model of paper eq. 13.

    Attributes
    ----------
    altitude_m : flight altitude h, m. Not given by the paper; default 1 m (our
        assumption, see docs/assumptions.md).
    speed_mps : cruise speed v, m/s (2).
    move_energy_j_per_m : e_tp, J per metre flown (0.1).
    beacon_energy_j : e_b, J per beacon broadcast, charged regardless of power (0.001).
    beacon_airtime_s : t_b, airtime of one 20-byte beacon at 250 kbit/s, s (0.64 ms).
    max_range_m : the largest beacon range the drone's power control can reach, m.
        ``None`` means the range at 0 dBm, the CC2420's highest output power (about 72 m
        at the paper's radio values); planners use less power whenever they can.
    energy_model : ``"paper"`` (eq. 13, the default) or ``"rotary-wing"`` (Zeng et al.
        2019, :mod:`sedmag.physics.energy`): which one the metric ``energy_j`` reports; both are
        always computed.
    rotary_wing : the rotary-wing model's parameters (Zeng et al.'s Table I).
    beacon_hover_s : time the drone hovers at each beacon, s, charged at hover power by
        the rotary-wing model and written as the hold time of beacon points in flight
        files. ``None``: the beacon airtime ``t_b``.
    gnss_sigma_m : standard deviation of the drone's own position error per axis, m
        (GNSS: about 1-3 m, RTK about 0.02 m; 0, the paper's perfect knowledge, by
        default). Each beacon is sent from the true position, which is the reported one
        plus an independent N(0, sigma^2) draw per axis; the beacon carries, and the
        planner knows, only the reported position (docs/real-world.md).
    """

    altitude_m: float = 1.0
    speed_mps: float = 2.0
    move_energy_j_per_m: float = 0.1
    beacon_energy_j: float = 0.001
    beacon_airtime_s: float = 20 * 8 / 250_000
    max_range_m: float | None = None
    energy_model: str = "paper"
    rotary_wing: RotaryWing = field(default_factory=RotaryWing)
    beacon_hover_s: float | None = None
    gnss_sigma_m: float = 0.0

    limits: ClassVar[dict[str, Limit]] = {
        "altitude_m": Interval(0, None, unit="m"),
        "speed_mps": Interval(0, 1000, closed="right", unit="m/s"),
        "move_energy_j_per_m": Interval(0, None, unit="J/m"),
        "beacon_energy_j": Interval(0, None, unit="J"),
        "beacon_airtime_s": Interval(0, 3600, unit="s"),
        "max_range_m": Interval(0, MAX_COORDINATE_M, closed="right", unit="m"),
        "energy_model": OneOf(ENERGY_MODELS),
        "beacon_hover_s": Interval(0, 3600, unit="s"),
        "gnss_sigma_m": Interval(0, 100, unit="m"),
    }

    def __post_init__(self) -> None:
        check_fields(self)
        if not isinstance(self.rotary_wing, RotaryWing):
            raise ConfigTypeError(f"rotary_wing={self.rotary_wing!r}: must be a "
                                  f"sedmag.core.config.RotaryWing")

    @property
    def hover_s(self) -> float:
        """Hover time at each beacon, s (``beacon_hover_s``, default ``t_b``)."""
        return self.beacon_airtime_s if self.beacon_hover_s is None else self.beacon_hover_s


#: Which fixes count (LocalizationConfig.fix_test).
FIX_TESTS = ("consistency", "none")


@dataclass(frozen=True)
class LocalizationConfig:
    """When a sensor may localize and how it solves.

    Attributes
    ----------
    min_beacons : k, beacons from distinct non-collinear waypoints needed before a sensor
        localizes (3; the paper's Figs. 9-10 also use 4).
    collinearity_tol_m : waypoints count as collinear when their RMS distance from the
        best-fit line through them is below this, m. Waypoints closer than this to each
        other count as one waypoint.
    solver_iterations : Levenberg-Marquardt iterations after the linear start.
    fix_test : which fixes count. ``"consistency"`` (the default): only a fix that passes
        the sensor's own consistency test (:mod:`sedmag.physics.consistency`; a failed
        one leaves the sensor unlocalized, listening, so planners revisit it).
        ``"none"``: the paper's rule, every fix from enough non-collinear beacons counts
        (to compare with the paper; sensors may then count while metres off).
    """

    min_beacons: int = 3
    collinearity_tol_m: float = 0.05
    solver_iterations: int = 20
    fix_test: str = "consistency"

    limits: ClassVar[dict[str, Limit]] = {
        "min_beacons": Interval(3, 1000),
        "collinearity_tol_m": Interval(0, 100, closed="right", unit="m"),
        "solver_iterations": Interval(1, 1000),
        "fix_test": OneOf(FIX_TESTS),
    }

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class Scenario:
    """Everything that defines a mission except the planner and the seed.

    Attributes
    ----------
    sensors : number of sensors to place (ignored when ``deployment_file`` is given).
    density_per_m2 : sensors per m^2 instead of a count (the paper's x axis, 0.008 to
        0.048); the count is then ``round(density * region area)``.
    region : polygon vertices, m. ``None``: the paper's 100 m x 100 m square for generated
        fields, the sensors' bounding box padded by one sensor range for loaded ones.
    layout : ``"grown"`` (connected by construction; default), ``"uniform"``,
        ``"clustered"`` or ``"hotspot"`` (see :mod:`sedmag.field.deployment`).
    deployment_file : a text/CSV file of ``id x y`` rows; overrides sensors and layout.
    drones : number of drones, one equal-area sector each, where each starts (static
        planners fly one route per sector; the dynamic ones split the sensors among the
        drones, :mod:`sedmag.planners.sectors`).
    radio, drone, localization : the sub-configurations.
    max_resamples : how many times a generator redraws a disconnected deployment.
    origin : (lat, lon), degrees WGS84, of the local frame's (0, 0) (azimuthal
        equidistant, x east, y north; :mod:`sedmag.field.frame`). Needed by GeoJSON
        deployments and geographic outputs; ``None``: the field is only local metres.
    beacon_loss : probability in [0, 1) that one sensor's reception of one beacon is
        lost (a fault, :mod:`sedmag.world.faults`; 0: none, the paper's model).
    dead_sensors : fraction in [0, 1) of the sensors that are in the field but never
        answer (``round(F N)`` of them, drawn from the seed's fault stream; 0: none).
    drone_failure : ``(drone, time_s)``: that drone stops for good at that mission time
        (s); several drones failing: a sequence of such pairs, one per drone (kept as a
        tuple of pairs in drone order; a sequence of one pair becomes that pair);
        ``None``: no drone fails. :attr:`drone_failures` gives them as a dict.
    battery_j : each drone's energy budget, J, under the paper's energy model: a drone
        that could not fly home within it returns to its take-off point (``None``: no
        budget, and drones do not fly home, as in the paper).
    oracle : also compute the reference path ``path_oracle_m`` from the true positions
        (:mod:`sedmag.world.oracle`, docs/bounds.md; seconds per mission, so off by
        default). It changes no draw and nothing a planner sees.
    fence_margin_m : the geofence, m: every move is kept inside the region grown by this
        margin (a target outside is pulled back to the fence; :mod:`sedmag.world.flight`).
        ``None``: no fence, the paper's open sky (``sedmag run`` sets 5 m for missions
        with a geographic frame; docs/real-world.md).
    """

    sensors: int = 240
    density_per_m2: float | None = None
    region: tuple[tuple[float, float], ...] | None = None
    layout: str = "grown"
    deployment_file: str | None = None
    drones: int = 1
    radio: RadioConfig = field(default_factory=RadioConfig)
    drone: DroneConfig = field(default_factory=DroneConfig)
    localization: LocalizationConfig = field(default_factory=LocalizationConfig)
    max_resamples: int = 100
    origin: tuple[float, float] | None = None
    beacon_loss: float = 0.0
    dead_sensors: float = 0.0
    drone_failure: tuple[int, float] | tuple[tuple[int, float], ...] | None = None
    battery_j: float | None = None
    oracle: bool = False
    fence_margin_m: float | None = None

    limits: ClassVar[dict[str, Limit]] = {
        "beacon_loss": Interval(0, 1, closed="left", unit=""),
        "dead_sensors": Interval(0, 1, closed="left", unit=""),
        "battery_j": Interval(0, None, closed="neither", unit="J"),
        "fence_margin_m": Interval(0, MAX_COORDINATE_M, unit="m"),
        "sensors": Interval(1, MAX_SENSORS),
        "density_per_m2": Interval(0, None, closed="neither", unit="sensors/m^2"),
        "layout": OneOf(LAYOUTS),
        "drones": Interval(1, 1000),
        "max_resamples": Interval(1, 10_000),
    }

    def __post_init__(self) -> None:
        if isinstance(self.deployment_file, os.PathLike):
            object.__setattr__(self, "deployment_file", os.fspath(self.deployment_file))
        if self.region is not None:
            object.__setattr__(self, "region", _region_tuple(self.region))
        check_fields(self)
        if self.drone_failure is not None:
            object.__setattr__(self, "drone_failure",
                               _drone_failure(self.drone_failure, self.drones))
        if self.origin is not None:
            pair = self.origin
            if not (hasattr(pair, "__len__") and not isinstance(pair, (str, bytes))
                    and len(pair) == 2
                    and all(isinstance(v, numbers.Real) and not isinstance(v, bool)
                            for v in pair)):
                raise ConfigTypeError(f"origin={pair!r}: must be a (lat, lon) pair of "
                                      f"numbers, degrees")
            _require(-90 <= pair[0] <= 90 and -180 <= pair[1] <= 180,
                     f"origin={pair} must be (lat, lon) in degrees")
        for name, kind in (("radio", RadioConfig), ("drone", DroneConfig),
                           ("localization", LocalizationConfig)):
            if not isinstance(getattr(self, name), kind):
                raise ConfigTypeError(f"{name}={getattr(self, name)!r}: must be a "
                                      f"sedmag.{kind.__name__}")
        if self.deployment_file is None:
            area = polygon_area(self.region or DEFAULT_REGION)
            count = float(self.sensors)
            if self.density_per_m2 is not None:
                count = self.density_per_m2 * area
                _require(count <= MAX_SENSORS,
                         f"density_per_m2={self.density_per_m2:g} over {area:g} m^2 gives "
                         f"{count:.3g} sensors; at most {MAX_SENSORS} are supported")
            check_drone_sensors(self.drones, round(count))
            links = expected_links(round(count), area, self.radio.sensor_range_m) \
                if area > 0 else 0.0
            _require(links <= MAX_LINKS,
                     f"{round(count)} sensors in {area:g} m^2 would have about {links:.3g} "
                     f"neighbour links (mean degree {2 * links / max(count, 1):.0f}); at "
                     f"most {MAX_LINKS} are supported: use fewer sensors or a larger region")
        _require(self.battery_j is None or self.drone.energy_model == "paper",
                 f"battery_j={self.battery_j} J needs the paper's energy model (eq. 13); "
                 f"with energy_model={self.drone.energy_model!r} a drone's remaining energy "
                 f"is not modelled")
        h, r = self.drone.altitude_m, self.radio.sensor_range_m
        _require(h < r, f"altitude_m={h:g} is at or above the sensor range ({r:.2f} m with "
                        f"these radio settings): a beacon sent at the sensors' power reaches "
                        f"no sensor on the ground; use an altitude below {r:.2f} m")

    @property
    def drone_failures(self) -> dict[int, float]:
        """Each failing drone's failure time, s (empty when no drone fails)."""
        f = self.drone_failure
        if f is None:
            return {}
        if isinstance(f[0], tuple):
            return {int(d): float(t) for d, t in f}  # type: ignore[misc]
        return {int(f[0]): float(f[1])}  # type: ignore[arg-type]

    @property
    def drone_max_range_m(self) -> float:
        """The drone's largest beacon range, m (default: the range at 0 dBm)."""
        if self.drone.max_range_m is not None:
            return self.drone.max_range_m
        return max(range_for_power(MAX_DRONE_POWER_DBM, self.radio), self.radio.sensor_range_m)
