"""The reinforcement-learning door (sedmag.env, docs/rl.md): the Gymnasium environment
passes Gymnasium's checker, is deterministic per seed, ends its episodes, flies the
simulator's own missions, and shows the agent protocol data only."""

from __future__ import annotations

import importlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from sedmag import Scenario, run_mission  # noqa: E402
from sedmag.env import RewardConfig, SedmagEnv  # noqa: E402
from sedmag.errors import ConfigError, PlannerError  # noqa: E402
from sedmag.field.deployment import Deployment, unit_disk_graph  # noqa: E402
from sedmag.protocol import Beacon, MoveTo, RequestEstimates  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

# the unbounded counts and energies (docs/rl.md) make check_env warn; nothing is wrong
pytestmark = pytest.mark.filterwarnings("ignore:.*maximum value is infinity")


def _episode(env, seed, actions_seed, limit=10_000):
    """(observations, rewards, ends) of one episode under seeded random actions."""
    rng = np.random.default_rng(actions_seed)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for _ in range(limit):
        obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        observations.append(obs)
        rewards.append(r)
        if term or trunc:
            return observations, rewards, (term, trunc)
    raise AssertionError("the episode did not end")


def _rmse(result) -> float:
    """The result's RMSE, 0 when no sensor is localized (then it is NaN)."""
    return result.rmse_m if result.rmse_m is not None and math.isfinite(result.rmse_m) else 0.0


def _bytes(observations) -> bytes:
    return b"".join(o[k].tobytes() for o in observations for k in sorted(o))


def test_gymnasium_check_env_passes():
    check_env(SedmagEnv(), skip_render_check=True)
    check_env(SedmagEnv(Scenario(sensors=30, battery_j=40.0), move="displacement"),
              skip_render_check=True)


def test_a_random_agent_finishes_an_episode_on_40_sensors():
    env = SedmagEnv(Scenario(sensors=40))
    assert env.observation_space["heard"].shape == (40,)
    env.action_space.seed(3)
    obs, _ = env.reset(seed=3)
    step = 0
    while step < env.field.max_steps:
        obs, reward, term, trunc, info = env.step(env.action_space.sample())
        step += 1
        assert obs in env.observation_space and math.isfinite(reward)
        assert term == (info["localized"] == 40)  # no battery: only that terminates
        if term or trunc:
            break
    assert term or trunc
    assert step <= env.field.max_steps == 400
    assert info["steps"] == step
    if term:  # every sensor reported localized
        assert info["localized"] == 40 and obs["localized"].all()
    with pytest.raises(PlannerError, match="reset"):
        env.step(env.action_space.sample())


def test_same_seed_same_episode_byte_for_byte():
    env = SedmagEnv(Scenario(sensors=40))
    a_obs, a_rew, a_end = _episode(env, 7, 1)
    b_obs, b_rew, b_end = _episode(SedmagEnv(Scenario(sensors=40)), 7, 1)
    assert _bytes(a_obs) == _bytes(b_obs)
    assert np.array(a_rew).tobytes() == np.array(b_rew).tobytes() and a_end == b_end
    c_obs, _, _ = _episode(env, 8, 1)  # another seed: another field
    assert _bytes(c_obs) != _bytes(a_obs)
    # a reset without a seed continues the seeded generator: reproducible too
    env.reset(seed=5)
    first = env.reset()[0]
    env.reset(seed=5)
    assert _bytes([env.reset()[0]]) == _bytes([first])


def test_an_episode_is_the_simulators_mission_with_the_same_actions(monkeypatch):
    """The env drives the simulator: a planner yielding the episode's actions through
    run_mission gets the same metrics, and the rewards add up to the localized count
    minus the energy and the truth's RMSE."""
    from sedmag.env import episode

    executed = []
    real = episode.execute

    def spy(world, drone, i, action, *args):
        executed.append(action)
        return real(world, drone, i, action, *args)

    monkeypatch.setattr(episode, "execute", spy)
    scenario = Scenario(sensors=40)
    env = SedmagEnv(scenario, max_steps=60)
    rng = np.random.default_rng(2)
    env.reset(seed=11)
    total, done = 0.0, False
    while not done:
        _, r, term, trunc, _ = env.step(rng.uniform(-1, 1, 3))
        total, done = total + r, term or trunc
    mine = env.result()
    assert {type(a) for a in executed} == {MoveTo, Beacon, RequestEstimates}

    class Replay:
        name = "rl-agent"

        def plan(self, brief, rng):
            for a in executed:  # noqa: UP028 (a list iterator takes no send())
                yield a
            return {}

    theirs = run_mission(scenario, Replay(), seed=11)
    skip = {"wall_time_s", "planning_time_s"}
    a, b = mine.metrics(), theirs.metrics()
    assert {k: v for k, v in a.items() if k not in skip} == \
        {k: v for k, v in b.items() if k not in skip}
    expected = int(mine.localized.sum()) - mine.energy_j - _rmse(mine)
    assert total == pytest.approx(expected, rel=1e-9, abs=1e-9)


# --- the information boundary ---------------------------------------------------------


def test_the_observation_module_imports_only_the_protocol():
    """sedmag.env.view builds every observation; it reads protocol objects alone."""
    sys.path.insert(0, str(ROOT / "tests"))
    try:
        from test_layout import SRC, _imports, _modules
    finally:
        sys.path.remove(str(ROOT / "tests"))
    mods = _modules(SRC)
    assert _imports("sedmag.env.view", mods["sedmag.env.view"], set(mods)) == {
        "sedmag.protocol"}


def _two_fields(scenario):
    """A field of 30 sensors around the centre and 10 in a far corner (over 45 m from
    the start), and the same field with the far group translated by 0.5 m: the same
    links, the same link lengths, other true positions."""
    from sedmag.field.generators import generate_deployment
    from sedmag.field.regions import make_region

    r = scenario.radio.sensor_range_m
    centre = generate_deployment(30, make_region(((30, 30), (70, 30), (70, 70), (30, 70))),
                                 "grown", r, np.random.default_rng(4))
    corner = np.array([(6.0 + 3 * i, 6.0 + 3 * j) for i in range(3) for j in range(3)]
                      + [(9.0, 13.5)])
    region = make_region(((0, 0), (100, 0), (100, 100), (0, 100)))
    a = np.vstack([centre.positions, corner])
    b = np.vstack([centre.positions, corner + 0.5])
    ids = np.arange(40, dtype=np.int64)
    assert np.array_equal(unit_disk_graph(a, r).indptr, unit_disk_graph(b, r).indptr)
    far = np.arange(40) >= 30
    return Deployment(ids, a, region), Deployment(ids.copy(), b, region), far


def _near_beacons(env, steps=6):
    """Observations of beacons at the sensor range, within 4 m of the start."""
    rng = np.random.default_rng(0)
    out = []
    for _ in range(steps):
        a = np.append(rng.uniform(-0.3, 0.3, 2), -1.0).astype(np.float32)
        out.append(env.step(a)[0])
    return out


def test_the_observation_never_holds_the_true_positions():
    """Two fields that differ only in the true positions of sensors far from the drone
    give the same observations, byte for byte, reset and steps; a sensor moved near the
    drone changes them (the comparison can see a difference)."""
    scenario = Scenario(sensors=40)
    start = (50.0, 50.0)
    a, b, far = _two_fields(scenario)
    assert np.linalg.norm(a.positions[far] - start, axis=1).min() > 45.0
    kw = {"move": "displacement", "max_step_m": 4.0}
    env_a, env_b = SedmagEnv(scenario, deployment=a, **kw), SedmagEnv(scenario, deployment=b, **kw)
    first_a, first_b = env_a.reset(seed=9)[0], env_b.reset(seed=9)[0]
    assert env_a.brief.start == start
    seen_a, seen_b = _near_beacons(env_a), _near_beacons(env_b)
    assert sum(o["heard"].sum() for o in seen_a) > 0  # the beacons were heard
    assert _bytes([first_a, *seen_a]) == _bytes([first_b, *seen_b])
    # control: move the sensors nearest the start instead
    near = np.argsort(np.linalg.norm(a.positions - start, axis=1))[:3]
    moved = a.positions.copy()
    moved[near] += 0.5
    env_c = SedmagEnv(scenario, deployment=Deployment(a.ids.copy(), moved, a.region), **kw)
    first_c = env_c.reset(seed=9)[0]
    assert _bytes([first_c, *_near_beacons(env_c)]) != _bytes([first_a, *seen_a])


# --- episode ends, rewards, options -------------------------------------------------------


def test_a_step_budget_truncates():
    env = SedmagEnv(Scenario(sensors=40), max_steps=3)
    env.reset(seed=1)
    ends = [env.step(np.array([0.0, 0.0, -1.0]))[2:4] for _ in range(3)]
    assert ends == [(False, False), (False, False), (False, True)]


def test_an_energy_budget_truncates():
    env = SedmagEnv(Scenario(sensors=40), max_energy_j=5.0)  # 50 m of flight
    env.reset(seed=1)
    corners = [np.array([-1.0, -1.0, -1.0]), np.array([1.0, 1.0, -1.0])]
    for k in range(10):
        _, _, term, trunc, info = env.step(corners[k % 2])
        if term or trunc:
            break
    assert trunc and not term and info["energy_j"] >= 5.0 and k == 0  # 70.7 m to a corner


def test_the_battery_running_out_ends_the_episode_at_home():
    env = SedmagEnv(Scenario(sensors=40, battery_j=12.0))
    env.reset(seed=1)
    start = env.brief.start
    corners = [np.array([-1.0, -1.0, -1.0]), np.array([1.0, 1.0, -1.0])]
    total = 0.0
    for k in range(10):
        obs, r, term, trunc, info = env.step(corners[k % 2])
        total += r
        if term or trunc:
            break
    assert term and not trunc
    assert tuple(obs["position"]) == pytest.approx(start)
    assert info["energy_j"] <= 12.0 * (1 + 1e-12)
    assert env.result().faults["per_drone"][0]["ended"] == "battery"


def test_reward_weights_are_applied():
    def total(reward):
        env = SedmagEnv(Scenario(sensors=40), reward=reward, max_steps=5)
        env.reset(seed=2)
        points = [(0, 0), (0.2, 0), (0, 0.2), (0.2, 0.2), (0.1, -0.1)]
        return sum(env.step(np.array([x, y, -0.5]))[1] for x, y in points), env.result()

    base, res = total(RewardConfig())
    none, _ = total(RewardConfig(energy_per_j=0.0, localized=0.0, error_per_m=0.0))
    assert none == 0.0
    penalty, _ = total(RewardConfig(energy_per_j=0.0, localized=0.0, error_per_m=0.0,
                                    unlocalized=2.0))
    assert penalty == -2.0 * (40 - int(res.localized.sum())) < 0
    assert 0 < int(res.localized.sum()) < 40 and _rmse(res) > 0
    assert base == pytest.approx(int(res.localized.sum()) - res.energy_j - _rmse(res))


@pytest.mark.parametrize("kwargs, message", [
    ({"move": "jump"}, "move='jump'"),
    ({"max_steps": 0}, "max_steps=0"),
    ({"scenario": Scenario(sensors=40, drones=2)}, "SedmagParallelEnv"),
    ({"scenario": Scenario(sensors=40, drone_failure=(0, 10.0))}, "drone_failure"),
    ({"slots": 10}, "slots=10"),
    ({"render_mode": "human"}, "render"),
])
def test_bad_options_are_one_clear_error(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        SedmagEnv(**kwargs)


def test_a_non_finite_action_is_refused():
    env = SedmagEnv()
    env.reset(seed=0)
    with pytest.raises(PlannerError, match="finite"):
        env.step(np.array([np.nan, 0.0, 0.0]))


def test_padding_slots_are_marked_absent():
    env = SedmagEnv(Scenario(sensors=30), slots=40)
    obs, _ = env.reset(seed=0)
    assert obs["present"].tolist() == [1] * 30 + [0] * 10
    check_env(env, skip_render_check=True)


def test_without_the_rl_extra_the_import_error_says_what_to_install(monkeypatch):
    import sedmag.env

    monkeypatch.setitem(sys.modules, "gymnasium", None)
    monkeypatch.delitem(sys.modules, "sedmag.env.single", raising=False)
    monkeypatch.delitem(sys.modules, "sedmag.env.spaces", raising=False)
    monkeypatch.delitem(vars(sedmag.env), "SedmagEnv", raising=False)
    with pytest.raises(ImportError, match=r"needs gymnasium .*pip install 'sedmag\[rl\]'"):
        importlib.import_module("sedmag.env").SedmagEnv  # noqa: B018


def test_the_docs_examples_run(capsys):
    """docs/rl.md's Python blocks run as written, except the one marked not run (it
    needs stable-baselines3, not a dependency)."""
    import re

    text = (ROOT / "docs" / "rl.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    run = [b for b in blocks if not b.startswith("# not run")]
    assert len(run) == 1 and len(blocks) == 2
    for block in run:
        exec(compile(block, "rl.md", "exec"), {})
    assert "steps, return" in capsys.readouterr().out
    loop = next(b for b in blocks if b.startswith("# not run"))
    compile(loop, "rl.md", "exec")  # at least it parses
    assert len(loop.strip().splitlines()) <= 25


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=3, max_size=3),
       st.sampled_from(["target", "displacement"]))
def test_every_action_flies_inside_the_region_within_the_drones_range(action, move):
    """Any action (beyond [-1, 1] too) on a triangular region: the point is in the
    region, the range between the sensor range's and the drone's maximum."""
    field = _TRIANGLE[move]
    point, range_m = field.decode(np.array(action), (40.0, 20.0))
    assert field.region.buffer(1e-9).covers(shapely.Point(point))
    assert field.base_range_m - 1e-9 <= range_m <= field.max_range_m + 1e-9


def _triangle_fields():
    from sedmag.env.episode import EnvOptions, Field

    scenario = Scenario(sensors=40, region=((0, 0), (100, 0), (50, 80)))
    return {m: Field(scenario, None, EnvOptions(move=m)) for m in ("target", "displacement")}


_TRIANGLE = _triangle_fields()
