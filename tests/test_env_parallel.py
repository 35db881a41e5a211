"""The PettingZoo parallel environment (sedmag.env.SedmagParallelEnv, docs/rl.md):
PettingZoo's API test, same seed same episode, episodes that end, the team's shared
view, and one drone equal to the Gymnasium environment."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

from pettingzoo.test import parallel_api_test  # noqa: E402

from sedmag import Scenario  # noqa: E402
from sedmag.env import SedmagEnv, SedmagParallelEnv  # noqa: E402
from sedmag.errors import PlannerError  # noqa: E402


def _episode(env, seed, actions_seed):
    """(observations, rewards, ends) of one episode under seeded random actions, as
    bytes-comparable lists in agent order."""
    rng = np.random.default_rng(actions_seed)
    obs, _ = env.reset(seed=seed)
    seen, rewards, ends = [obs], [], []
    while env.agents:
        actions = {a: rng.uniform(-1, 1, 3).astype(np.float32) for a in env.agents}
        obs, rew, term, trunc, _ = env.step(actions)
        seen.append(obs)
        rewards.append(sorted(rew.items()))
        ends.append((sorted(term.items()), sorted(trunc.items())))
    return seen, rewards, ends


def _bytes(seen) -> bytes:
    return b"".join(o[a][k].tobytes() for o in seen for a in sorted(o) for k in sorted(o[a]))


def test_pettingzoo_parallel_api_test_passes(capsys):
    parallel_api_test(SedmagParallelEnv(), num_cycles=1000)
    # drones leave one by one: each a battery, and an energy budget below it
    parallel_api_test(SedmagParallelEnv(Scenario(sensors=40, drones=3, battery_j=25.0),
                                        max_energy_j=20.0), num_cycles=1000)
    assert capsys.readouterr().out.count("Passed Parallel API test") == 2


def test_same_seed_same_episode_byte_for_byte():
    scenario = Scenario(sensors=40, drones=3)
    a = _episode(SedmagParallelEnv(scenario), 5, 1)
    b = _episode(SedmagParallelEnv(scenario), 5, 1)
    assert _bytes(a[0]) == _bytes(b[0]) and a[1:] == b[1:]
    c = _episode(SedmagParallelEnv(scenario), 6, 1)
    assert _bytes(c[0]) != _bytes(a[0])


def test_random_agents_finish_an_episode_on_40_sensors():
    env = SedmagParallelEnv(Scenario(sensors=40, drones=2))
    seen, rewards, ends = _episode(env, 3, 2)
    assert 1 <= len(rewards) <= env.field.max_steps
    last_term, last_trunc = ends[-1]
    assert all(t or u for (_, t), (_, u) in zip(last_term, last_trunc, strict=True))
    assert all(math.isfinite(r) for step in rewards for _, r in step)
    with pytest.raises(PlannerError, match="reset"):
        env.step({})


def test_the_drones_share_what_they_hear():
    """drone_1 sees the replies to drone_0's beacon (through the ground station), but
    they are not its own (heard_now)."""
    env = SedmagParallelEnv(Scenario(sensors=40, drones=2))
    env.reset(seed=1)
    idle = np.array([0.5, 0.5, -1.0])
    actions = {"drone_0": np.array([0.0, 0.0, 1.0]), "drone_1": idle}
    obs, *_ = env.step(actions)
    o0, o1 = obs["drone_0"], obs["drone_1"]
    assert o0["heard_now"].sum() > o1["heard_now"].sum()
    for k in ("heard", "last_beacon", "last_distance_m", "localized", "estimate"):
        assert np.array_equal(o0[k], o1[k]), k
    assert np.array_equal(o0["drones"], o1["drones"]) and o0["drones"].shape == (2, 2)
    assert not np.array_equal(o0["position"], o1["position"])
    with pytest.raises(PlannerError, match="every live agent"):
        env.step({"drone_0": idle})


def test_one_drone_is_the_gymnasium_environment():
    scenario = Scenario(sensors=40)
    par, single = SedmagParallelEnv(scenario), SedmagEnv(scenario)
    p_obs, _ = par.reset(seed=4)
    s_obs, _ = single.reset(seed=4)
    rng = np.random.default_rng(0)
    while True:
        assert p_obs["drone_0"].keys() == s_obs.keys()
        assert all(np.array_equal(p_obs["drone_0"][k], s_obs[k]) for k in s_obs)
        a = rng.uniform(-1, 1, 3)
        p_obs, p_r, p_te, p_tr, _ = par.step({"drone_0": a})
        s_obs, s_r, s_te, s_tr, _ = single.step(a)
        assert (p_r["drone_0"], p_te["drone_0"], p_tr["drone_0"]) == (s_r, s_te, s_tr)
        if s_te or s_tr:
            break
    assert not par.agents
    assert par.result().metrics()["energy_j"] == single.result().metrics()["energy_j"]
