""":class:`SedmagEnv`: one drone localizing a sensor field, as a Gymnasium environment.

Spaces, reward and episode end in docs/rl.md; the simulator side in
:mod:`sedmag.env.episode`, the observation (protocol data only) in :mod:`sedmag.env.view`.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from sedmag.core.config import Scenario
from sedmag.core.errors import ConfigError, ConfigTypeError, PlannerError
from sedmag.env.episode import EnvOptions, Episode, Field, RewardConfig
from sedmag.env.spaces import action_space, observation, observation_space
from sedmag.field.deployment import Deployment
from sedmag.world.results import MissionResult

__all__ = ["SedmagEnv"]

#: The largest mission seed drawn by a reset without a seed.
_SEED_SPAN = 2**63 - 1


class SedmagEnv(gymnasium.Env[dict[str, Any], np.ndarray]):
    """One drone, one sensor field per episode, on sedmag's simulator.

    Parameters
    ----------
    scenario : the mission (default ``Scenario(sensors=40)``); one drone.
    deployment : fly this field in every episode (default: the scenario's, drawn from
        each episode's seed as :func:`~sedmag.run_mission` draws it).
    reward : the reward's weights (:class:`~sedmag.env.episode.RewardConfig`).
    move, max_step_m, max_steps, max_energy_j, slots : see
        :class:`~sedmag.env.episode.EnvOptions`.

    ``reset(seed=S)`` flies the mission of seed ``S`` (same seed, same episode); a reset
    without a seed draws the mission seed from the environment's generator. The step's
    ``info`` holds protocol facts only (``localized``, ``energy_j``, ``steps``,
    ``seed``); the score, from the truth, is :meth:`result`, for the experimenter.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, scenario: Scenario | None = None, *, deployment: Deployment | None = None,
                 reward: RewardConfig | None = None, move: str = "target",
                 max_step_m: float | None = None, max_steps: int | None = None,
                 max_energy_j: float | None = None, slots: int | None = None,
                 render_mode: str | None = None) -> None:
        scenario = Scenario(sensors=40) if scenario is None else scenario
        if isinstance(scenario, Scenario) and scenario.drones != 1:
            raise ConfigError(f"SedmagEnv flies one drone (scenario.drones={scenario.drones});"
                              f" use sedmag.env.SedmagParallelEnv for several")
        if render_mode is not None:
            raise ConfigError(f"render_mode={render_mode!r}: SedmagEnv does not render; "
                              f"score an episode with env.result() and sedmag.io.plots")
        self.reward_config = RewardConfig() if reward is None else reward
        if not isinstance(self.reward_config, RewardConfig):
            raise ConfigTypeError(f"reward={reward!r}: must be a sedmag.env.RewardConfig")
        self.field = Field(scenario, deployment, EnvOptions(move, max_step_m, max_steps,
                                                            max_energy_j, slots))
        self.observation_space = observation_space(self.field)
        self.action_space = action_space()
        self.render_mode = None
        self._episode: Episode | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        mission_seed = seed if seed is not None else int(self.np_random.integers(_SEED_SPAN))
        self._episode = Episode(self.field, mission_seed)
        return observation(self._episode, 0), self._info()

    def step(self, action: np.ndarray) -> tuple[dict[str, np.ndarray], float, bool, bool,
                                                dict[str, Any]]:
        ep = self._episode
        if ep is None or ep.finished:
            raise PlannerError("the episode has ended (or never began): call reset() first")
        w = self.reward_config
        out = ep.step(0, action)
        ep.steps += 1
        reward = w.localized * out.newly_localized - w.energy_per_j * out.energy_j
        terminated = ep.all_localized or out.battery_out
        opts = self.field.options
        truncated = not terminated and (
            ep.steps >= self.field.max_steps
            or (opts.max_energy_j is not None and ep.energy_j(0) >= opts.max_energy_j))
        if terminated or truncated:
            penalty, home = ep.finish(w)
            reward -= penalty + w.energy_per_j * home[0]
        return observation(ep, 0), float(reward), terminated, truncated, self._info()

    def _info(self) -> dict[str, Any]:
        ep = self._episode
        assert ep is not None
        return {"localized": ep.view.localized_count, "energy_j": ep.energy_j(0),
                "steps": ep.steps, "seed": ep.seed}

    @property
    def brief(self) -> Any:
        """The drone's :class:`~sedmag.protocol.MissionBrief` (public facts)."""
        if self._episode is None:
            raise PlannerError("call reset() first")
        return self._episode.briefs[0]

    def result(self) -> MissionResult:
        """The episode so far scored as a mission (errors against the true positions,
        the simulator's side: for evaluation, never for the agent's input)."""
        if self._episode is None:
            raise PlannerError("call reset() first")
        return self._episode.result()
