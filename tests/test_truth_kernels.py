"""One compiled call per beacon (issue 22 item 3): :func:`sedmag.world.truth_kernels.beacon_kernel`
against the numpy path of :class:`sedmag.world.truth.World`, bit for bit.

Two worlds over the same field and the same radio seed, one compiled (the default) and
one on the numpy path (``compiled=False``), hear the same random beacons: every reply
(hearers, measured ground distances, newly localized), the reception counts, the
estimates and the generator's draws must be identical, under every radio the kernel
serves (the one- or two-slope law, disk reception, no shadowing, GNSS error).
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sedmag.core.config import DroneConfig, RadioConfig, Scenario
from sedmag.core.pathloss import FREE_SPACE_1M_DB
from sedmag.field.build import build_deployment
from sedmag.world import truth_kernels
from sedmag.world.faults import draw_faults
from sedmag.world.truth import World

RADIOS = {
    "paper": RadioConfig(),
    "two-slope": RadioConfig(two_slope=True),
    "noiseless": RadioConfig(sigma_db=0.0),
    "disk": RadioConfig(reception="disk"),
    "loud": RadioConfig(sigma_db=6.0, exponent=2.7),
}


def _fly(scenario: Scenario, seed: int, beacons: int, compiled: bool) -> list[bytes]:
    field = build_deployment(scenario, np.random.default_rng(seed))
    world = World(field, scenario, np.random.default_rng(seed + 1), compiled=compiled)
    plan = np.random.default_rng(seed + 2)
    lo, hi = field.positions.min(axis=0), field.positions.max(axis=0)
    out: list[bytes] = []
    for _ in range(beacons):
        x, y = lo + plan.random(2) * (hi - lo)
        range_m = float(plan.choice([9.0, 12.0, 20.0, 45.0, 200.0]))
        heard = world.beacon((float(x), float(y)), range_m, probe=bool(plan.random() < 0.2))
        out += [heard.sensors.tobytes(), heard.ground_distances_m.tobytes(),
                heard.newly_localized.tobytes()]
        if plan.random() < 0.1:  # the planners ask in between: estimates go stale again
            out.append(world.estimates(np.flatnonzero(world.localized)).tobytes())
    out += [world.received().tobytes(), world.localized.tobytes(),
            world.estimates(np.arange(world.size)).tobytes(),
            repr(sorted(world.received_by_range.items())).encode()]
    return out


@settings(max_examples=12, deadline=None)
@given(radio=st.sampled_from(sorted(RADIOS)), seed=st.integers(0, 10_000),
       sensors=st.integers(20, 300), gnss=st.sampled_from([0.0, 0.0, 2.0]))
def test_the_compiled_beacon_is_the_numpy_beacon_bit_for_bit(radio, seed, sensors, gnss):
    scenario = Scenario(sensors=sensors, radio=RADIOS[radio],
                        drone=DroneConfig(gnss_sigma_m=gnss))
    assert _fly(scenario, seed, 120, True) == _fly(scenario, seed, 120, False)


def test_receptions_outgrow_their_arrays_and_the_draws_their_block():
    """Enough beacons that the reception arrays (1,024 at first) and the block of drawn
    normals (4,096) are both refilled several times mid-mission."""
    scenario = Scenario(sensors=400)
    a = _fly(scenario, 11, 400, True)
    assert a == _fly(scenario, 11, 400, False)
    field = build_deployment(scenario, np.random.default_rng(11))
    world = World(field, scenario, np.random.default_rng(12))
    for _ in range(60):
        world.beacon(tuple(field.positions.mean(axis=0)), 200.0)  # everyone is a candidate
    assert int(world.received().sum()) > 4096
    assert world._rx_count == int(world.received().sum()) == int(world._counters[0])


def test_the_kernel_serves_the_default_channel_without_faults_only():
    scenario = Scenario(sensors=50)
    field = build_deployment(scenario, np.random.default_rng(0))
    assert World(field, scenario, np.random.default_rng(0))._compiled
    a2g = Scenario(sensors=50, radio=RadioConfig(channel="a2g"))
    assert not World(field, a2g, np.random.default_rng(0))._compiled
    lossy = Scenario(sensors=50, beacon_loss=0.2)
    faults = draw_faults(lossy, field.size, np.random.SeedSequence(0))
    assert not World(field, lossy, np.random.default_rng(0), faults)._compiled


def test_the_kernel_uses_the_path_loss_constant_of_the_core():
    assert truth_kernels._FREE_SPACE_1M_DB == FREE_SPACE_1M_DB
