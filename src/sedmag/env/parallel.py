""":class:`SedmagParallelEnv`: several drones localizing one sensor field, as a
PettingZoo parallel environment.

Agents ``drone_0`` .. ``drone_{M-1}``, one per drone of the scenario (each starts in its
equal-area sector, as in :func:`~sedmag.run_mission`). Each step, every live agent moves
and beacons; the drones act in the order of their mission clocks (ties by index), as the
mission loop orders them. They share every reply through the ground station, so each
agent observes the team's sensor slots, every drone's position (``drones``), its own
position, energy and the replies to its own last beacon (``heard_now``). Spaces, reward
and episode end in docs/rl.md.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from sedmag.core.config import Scenario
from sedmag.core.errors import ConfigError, ConfigTypeError, PlannerError
from sedmag.env.episode import EnvOptions, Episode, Field, RewardConfig
from sedmag.env.spaces import action_space, observation, observation_space
from sedmag.field.deployment import Deployment
from sedmag.world.results import MissionResult

__all__ = ["SedmagParallelEnv"]

_SEED_SPAN = 2**63 - 1


class SedmagParallelEnv(ParallelEnv[str, dict[str, Any], np.ndarray]):
    """Several drones, one sensor field per episode (module docstring).

    Parameters are those of :class:`~sedmag.env.single.SedmagEnv`; ``scenario`` defaults
    to ``Scenario(sensors=40, drones=2)``. Rewards are per agent: its own energy and the
    sensors its own beacons localized; the end-of-episode penalty goes to every agent
    still flying when the episode ends. ``max_energy_j`` is each drone's budget: a drone
    over it is truncated alone (with a battery, it flies home), the others go on.
    """

    metadata: dict[str, Any] = {"render_modes": [], "name": "sedmag_v0"}

    def __init__(self, scenario: Scenario | None = None, *,
                 deployment: Deployment | None = None, reward: RewardConfig | None = None,
                 move: str = "target", max_step_m: float | None = None,
                 max_steps: int | None = None, max_energy_j: float | None = None,
                 slots: int | None = None, render_mode: str | None = None) -> None:
        scenario = Scenario(sensors=40, drones=2) if scenario is None else scenario
        if render_mode is not None:
            raise ConfigError(f"render_mode={render_mode!r}: SedmagParallelEnv does not "
                              f"render; score an episode with env.result()")
        self.reward_config = RewardConfig() if reward is None else reward
        if not isinstance(self.reward_config, RewardConfig):
            raise ConfigTypeError(f"reward={reward!r}: must be a sedmag.env.RewardConfig")
        self.field = Field(scenario, deployment, EnvOptions(move, max_step_m, max_steps,
                                                            max_energy_j, slots))
        m = scenario.drones
        self.possible_agents = [f"drone_{i}" for i in range(m)]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.observation_spaces = {a: observation_space(self.field, m)
                                   for a in self.possible_agents}
        self.action_spaces = {a: action_space() for a in self.possible_agents}
        self.render_mode = None
        self._rng = np.random.default_rng()
        self._episode: Episode | None = None

    def observation_space(self, agent: str) -> spaces.Space:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[dict[str, dict[str, Any]], dict[str, dict[str, Any]]]:
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        mission_seed = seed if seed is not None else int(self._rng.integers(_SEED_SPAN))
        self._episode = ep = Episode(self.field, mission_seed)
        self.agents = list(self.possible_agents)
        return ({a: observation(ep, self._index[a]) for a in self.agents},
                {a: self._info(a) for a in self.agents})

    def step(self, actions: dict[str, np.ndarray]) -> tuple[
            dict[str, dict[str, Any]], dict[str, float], dict[str, bool], dict[str, bool],
            dict[str, dict[str, Any]]]:
        ep = self._episode
        if ep is None or not self.agents:
            raise PlannerError("the episode has ended (or never began): call reset() first")
        if set(actions) != set(self.agents):
            raise PlannerError(f"actions for {sorted(actions)}: every live agent acts "
                               f"each step, and only they ({sorted(self.agents)})")
        w, opts = self.reward_config, self.field.options
        live = [self._index[a] for a in self.agents]
        rewards: dict[str, float] = {}
        battery_out = set()
        for i in sorted(live, key=lambda k: (ep.drones[k].clock_s, k)):
            out = ep.step(i, actions[self.possible_agents[i]])
            rewards[self.possible_agents[i]] = \
                w.localized * out.newly_localized - w.energy_per_j * out.energy_j
            if out.battery_out:
                battery_out.add(i)
        ep.steps += 1
        done = ep.all_localized
        term = {self.possible_agents[i]: done or i in battery_out for i in live}
        trunc = {self.possible_agents[i]: not term[self.possible_agents[i]] and (
            ep.steps >= self.field.max_steps
            or (opts.max_energy_j is not None and ep.energy_j(i) >= opts.max_energy_j))
            for i in live}
        leaving = {a for a in self.agents if term[a] or trunc[a]}
        if leaving == set(self.agents):  # the episode ends
            penalty, home = ep.finish(w)
            for a in self.agents:
                rewards[a] -= penalty + w.energy_per_j * home[self._index[a]]
        else:
            for a in leaving:
                rewards[a] -= w.energy_per_j * ep.retire(self._index[a])
        acted = list(self.agents)
        obs = {a: observation(ep, self._index[a]) for a in acted}
        infos = {a: self._info(a) for a in acted}
        self.agents = [a for a in acted if a not in leaving]
        return obs, {a: float(rewards[a]) for a in acted}, term, trunc, infos

    def _info(self, agent: str) -> dict[str, Any]:
        ep = self._episode
        assert ep is not None
        return {"localized": ep.view.localized_count, "energy_j": ep.energy_j(self._index[agent]),
                "steps": ep.steps, "seed": ep.seed}

    def brief(self, agent: str) -> Any:
        """The agent's :class:`~sedmag.protocol.MissionBrief` (public facts)."""
        if self._episode is None:
            raise PlannerError("call reset() first")
        return self._episode.briefs[self._index[agent]]

    def result(self) -> MissionResult:
        """The episode so far scored as a mission (the truth side: for evaluation)."""
        if self._episode is None:
            raise PlannerError("call reset() first")
        return self._episode.result()
