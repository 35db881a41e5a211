"""Golden regression metrics: the exact metrics of every registered planner on a few
fixed missions (``tests/golden/metrics.json``). Any change of results fails here and
must be explained by the commit that regenerates the file:

    SEDMAG_REGEN_GOLDEN=1 .venv/bin/python -m pytest tests/test_golden.py   # or make golden

Floats are compared to 1e-6 relative, everything else exactly; wall-time fields
(``*_time_s``) are left out. The float tolerance is for the platform, not for the code:
numpy's SIMD loops and OpenBLAS pick kernels by CPU, so the same code and seed give
floats that differ in their last digits between machines (up to 2.5e-8 relative, in the
location errors, between the machine that wrote this table and an AMD EPYC without
AVX-512 on 2026-12-17; every count, and so every decision of a planner, was the same).
A change of results moves a metric by far more than 1e-6, and every integer exactly.
"""

from __future__ import annotations

import functools
import json
import math
import os
import pathlib
from typing import Any

import pytest

from sedmag import Scenario, get_planner, run_mission
from sedmag.checks import without_wall_times
from sedmag.core.config import DroneConfig
from sedmag.planners import planner_names

GOLDEN = pathlib.Path(__file__).parent / "golden" / "metrics.json"
SEEDS = (0, 1)
SQUARE_60 = ((0.0, 0.0), (60.0, 0.0), (60.0, 60.0), (0.0, 60.0))
SCENARIO = Scenario(sensors=60, region=SQUARE_60)

#: Missions beyond the single-drone, fault-free, paper-energy one, keyed ``NAME@SEED:VARIANT``:
#: an independent review slipped a bug past the suite that made a 6-drone balanced
#: mission fly 19 % farther, because the table held none of these.
VARIANTS: dict[str, Scenario] = {
    "6drones": Scenario(sensors=120, drones=6,
                        region=((0.0, 0.0), (80.0, 0.0), (80.0, 80.0), (0.0, 80.0))),
    "faults": Scenario(sensors=60, region=SQUARE_60, beacon_loss=0.2, dead_sensors=0.1,
                       battery_j=400.0),
    "rotary": Scenario(sensors=60, region=SQUARE_60,
                       drone=DroneConfig(energy_model="rotary-wing", beacon_hover_s=1.0)),
}


def _scenario(variant: str) -> Scenario:
    return SCENARIO if not variant else VARIANTS[variant]


def _key(name: str, seed: int, variant: str = "") -> str:
    return f"{name}@{seed}" + (f":{variant}" if variant else "")


def _measure(name: str, seed: int, variant: str = "") -> dict[str, Any]:
    return without_wall_times(run_mission(_scenario(variant), get_planner(name),
                                          seed=seed).metrics())


def _differences(want: Any, got: Any, where: str = "") -> list[str]:
    if isinstance(want, dict) and isinstance(got, dict):
        out = [f"{where}.{k}: missing" for k in want.keys() - got.keys()]
        out += [f"{where}.{k}: new" for k in got.keys() - want.keys()]
        for k in want.keys() & got.keys():
            out += _differences(want[k], got[k], f"{where}.{k}")
        return out
    if isinstance(want, list) and isinstance(got, list) and len(want) == len(got):
        return [d for i, (a, b) in enumerate(zip(want, got, strict=True))
                for d in _differences(a, b, f"{where}[{i}]")]
    if isinstance(want, float) and isinstance(got, float):
        return [] if math.isclose(want, got, rel_tol=1e-6, abs_tol=1e-12) else [
            f"{where}: {want!r} -> {got!r}"]
    return [] if want == got else [f"{where}: {want!r} -> {got!r}"]


@functools.cache
def _golden() -> dict[str, Any]:
    if os.environ.get("SEDMAG_REGEN_GOLDEN"):
        table = {_key(n, s, v): _measure(n, s, v) for n in planner_names() for s in SEEDS
                 for v in ("", *VARIANTS)}
        GOLDEN.write_text(json.dumps(table, indent=1, sort_keys=True) + "\n")
    return json.loads(GOLDEN.read_text())


@pytest.mark.parametrize("variant", ["", *VARIANTS])
@pytest.mark.parametrize("name", planner_names())
def test_metrics_equal_the_golden_table(name, variant):
    golden = _golden()
    for seed in SEEDS:
        key = _key(name, seed, variant)
        assert key in golden, f"{key} has no golden metrics: regenerate (see module doc)"
        diff = _differences(golden[key], _measure(name, seed, variant))
        assert not diff, f"{key} changed:\n" + "\n".join(sorted(diff)[:20])


def test_the_golden_table_names_only_registered_planners():
    stale = {k.split("@")[0] for k in _golden()} - set(planner_names())
    assert not stale, f"golden metrics for unregistered planners: {sorted(stale)}"
