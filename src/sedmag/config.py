"""Frozen configuration dataclasses with the paper's defaults (Table 1, Sec. IV-A).

Every physical quantity carries its unit in the field name or docstring. The dataclasses
validate themselves in ``__post_init__`` so a bad value fails where it is made, with a
message that names the value and the fix.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sedmag.energy import RotaryWing, check_energy_model
from sedmag.errors import ConfigError

__all__ = ["RadioConfig", "DroneConfig", "LocalizationConfig", "Scenario", "DEFAULT_REGION"]

#: The paper's monitoring area: 100 m x 100 m, as polygon vertices (m).
DEFAULT_REGION: tuple[tuple[float, float], ...] = ((0.0, 0.0), (100.0, 0.0), (100.0, 100.0),
                                                   (0.0, 100.0))


#: Reception models of :class:`RadioConfig` (see its ``reception`` attribute).
RECEPTION_MODELS = ("measured", "disk")

#: The CC2420's highest output power, dBm: the default ceiling of the drone's power control.
MAX_DRONE_POWER_DBM = 0.0


def _require(ok: bool, message: str) -> None:
    if not ok:
        raise ConfigError(message)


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

    def __post_init__(self) -> None:
        _require(self.reception in RECEPTION_MODELS,
                 f"reception={self.reception!r} is unknown; use 'measured' or 'disk'")
        _require(self.sigma_db >= 0, f"sigma_db={self.sigma_db} must be >= 0 dB")
        _require(self.exponent > 0, f"exponent={self.exponent} must be > 0")
        _require(self.ref_distance_m > 0, "ref_distance_m must be > 0 m")
        _require(self.tx_power_dbm > self.sensitivity_dbm,
                 f"tx_power_dbm={self.tx_power_dbm} must exceed sensitivity_dbm="
                 f"{self.sensitivity_dbm}, or nothing is ever heard")

    @property
    def sensor_range_m(self) -> float:
        """Nominal range of a sensor (and of the drone at the same power), m.

        The distance at which received power equals the sensitivity:
        ``8 * 10**(65/33)`` ~ 12.59 m at the paper's values.
        """
        from sedmag.radio import range_for_power

        return range_for_power(self.tx_power_dbm, self)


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
        2019, :mod:`sedmag.energy`): which one the metric ``energy_j`` reports; both are
        always computed.
    rotary_wing : the rotary-wing model's parameters (Zeng et al.'s Table I).
    beacon_hover_s : time the drone hovers at each beacon, s, charged at hover power by
        the rotary-wing model and written as the loiter time of beacon points in flight
        files. ``None``: the beacon airtime ``t_b``.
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

    def __post_init__(self) -> None:
        _require(self.altitude_m >= 0, f"altitude_m={self.altitude_m} must be >= 0 m")
        _require(self.speed_mps > 0, f"speed_mps={self.speed_mps} must be > 0 m/s")
        _require(self.move_energy_j_per_m >= 0 and self.beacon_energy_j >= 0,
                 "energy costs must be >= 0 J")
        _require(self.beacon_airtime_s >= 0, "beacon_airtime_s must be >= 0 s")
        _require(self.max_range_m is None or self.max_range_m > 0,
                 f"max_range_m={self.max_range_m} must be > 0 m")
        check_energy_model(self.energy_model)
        _require(self.beacon_hover_s is None or self.beacon_hover_s >= 0,
                 f"beacon_hover_s={self.beacon_hover_s} must be >= 0 s")

    @property
    def hover_s(self) -> float:
        """Hover time at each beacon, s (``beacon_hover_s``, default ``t_b``)."""
        return self.beacon_airtime_s if self.beacon_hover_s is None else self.beacon_hover_s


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
    """

    min_beacons: int = 3
    collinearity_tol_m: float = 0.05
    solver_iterations: int = 20

    def __post_init__(self) -> None:
        _require(self.min_beacons >= 3, f"min_beacons={self.min_beacons} must be >= 3")
        _require(self.collinearity_tol_m > 0, "collinearity_tol_m must be > 0 m")
        _require(self.solver_iterations >= 1, "solver_iterations must be >= 1")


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
    layout : ``"grown"`` (connected by construction; default), ``"uniform"`` or
        ``"clustered"`` (see :mod:`sedmag.deployment`).
    deployment_file : a text/CSV file of ``id x y`` rows; overrides sensors and layout.
    drones : number of drones, one equal-area sector each, where each starts (static
        planners fly one route per sector; the dynamic ones split the sensors among the
        drones, :mod:`sedmag.planners.sectors`).
    radio, drone, localization : the sub-configurations.
    max_resamples : how many times a generator redraws a disconnected deployment.
    origin : (lat, lon), degrees WGS84, of the local frame's (0, 0) (azimuthal
        equidistant, x east, y north; :mod:`sedmag.io.geo`). Needed by GeoJSON
        deployments and geographic outputs; ``None``: the field is only local metres.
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

    def __post_init__(self) -> None:
        _require(self.deployment_file is not None or self.density_per_m2 is not None
                 or self.sensors >= 1, f"sensors={self.sensors} must be >= 1")
        _require(self.density_per_m2 is None or self.density_per_m2 > 0,
                 f"density_per_m2={self.density_per_m2} must be > 0 sensors/m^2")
        _require(self.layout in ("grown", "uniform", "clustered"),
                 f"layout={self.layout!r} is unknown; use 'grown', 'uniform' or 'clustered'")
        _require(self.drones >= 1, f"drones={self.drones} must be >= 1")
        _require(self.region is None or len(self.region) >= 3,
                 "region needs at least 3 vertices")
        _require(self.max_resamples >= 1, "max_resamples must be >= 1")
        _require(self.origin is None or (len(self.origin) == 2
                                         and -90 <= self.origin[0] <= 90
                                         and -180 <= self.origin[1] <= 180),
                 f"origin={self.origin} must be (lat, lon) in degrees")

    @property
    def drone_max_range_m(self) -> float:
        """The drone's largest beacon range, m (default: the range at 0 dBm)."""
        if self.drone.max_range_m is not None:
            return self.drone.max_range_m
        from sedmag.radio import range_for_power

        return max(range_for_power(MAX_DRONE_POWER_DBM, self.radio), self.radio.sensor_range_m)
