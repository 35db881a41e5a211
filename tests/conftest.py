"""Shared fixtures: small named scenarios, as in PyVRP's tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from sedmag import Scenario

DATA = Path(__file__).resolve().parents[1] / "src" / "sedmag" / "data"
INTEL_LAB = DATA / "intel-lab-motes.txt"

SMALL_REGION = ((0.0, 0.0), (60.0, 0.0), (60.0, 60.0), (0.0, 60.0))


@pytest.fixture
def small_scenario() -> Scenario:
    """60 sensors in 60 m x 60 m: a few hundred beacons, well under a second."""
    return Scenario(sensors=60, region=SMALL_REGION)


@pytest.fixture
def intel_lab() -> Path:
    """The Intel Berkeley Lab deployment (54 motes)."""
    return INTEL_LAB


class ActionSpy:
    """Wraps a planner and records every action it yields (``beacon_ranges`` for the
    beacons' ranges, m)."""

    def __init__(self, inner) -> None:
        self.inner = inner
        self.name = inner.name
        self.actions: list[object] = []

    def plan(self, brief, rng):
        gen = self.inner.plan(brief, rng)
        obs = None
        try:
            while True:
                action = gen.send(obs)
                self.actions.append(action)
                obs = yield action
        except StopIteration as stop:
            return stop.value

    @property
    def beacon_ranges(self) -> list[float]:
        from sedmag.protocol import Beacon

        return [a.range_m for a in self.actions if isinstance(a, Beacon)]


TINY_STUDY = """
[study]
name = "tiny"
seeds = {seeds}
[scenario]
region_size = 50
[grid]
density = [0.016, 0.024]
[[series]]
label = "SEDMAG"
planner = "sedmag"
[[series]]
label = "SSEDMAG-reduced"
planner = "ssedmag-reduced"
[[series]]
label = "Zcurve"
planner = "zcurve"
{extra}
[[figure]]
id = "energy"
y = "energy_j"
[[figure.claim]]
text = "SSEDMAG-reduced below SEDMAG"
check = {{ kind = "below", series = ["SSEDMAG-reduced"], than = "SEDMAG" }}
"""


@pytest.fixture
def study_file(tmp_path):
    """Factory: a small study file (40-60 sensors in 50 m x 50 m, 3 series, 2 densities)
    with ``seeds`` seeds; ``extra`` is appended TOML (e.g. another series)."""

    def make(seeds: int = 2, extra: str = "", name: str = "tiny.toml") -> Path:
        path = tmp_path / name
        path.write_text(TINY_STUDY.format(seeds=seeds, extra=extra))
        return path

    return make
