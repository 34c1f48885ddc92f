"""Pursuer against evader as a PettingZoo Parallel environment.

The pursuer is the robot of :class:`pbtrack.gym.TrackEnv` (its observation, its action, its
episode: the same world, sensors and ends); the evader is the goal, driven by its own
action through a :class:`~pbtrack.multiagent.evader.Commanded` motion.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from pbtrack.angles import wrap_to_pi
from pbtrack.gym.env import TrackEnv
from pbtrack.multiagent.evader import Commanded

PURSUER, EVADER = "pursuer", "evader"
MOTION = "pbtrack.multiagent.evader:Commanded"
"""The goal motion the environment gives the scenario."""
EVADER_OBSERVATION = ("range", "bearing", "aspect", "speed", "pursuer_speed")
"""The evader's observation, in order: the range to the pursuer [m], the pursuer's bearing
from the evader's heading [rad], the pursuer's heading from the line of sight to the evader
[rad] (0: coming straight at it), the evader's speed and the pursuer's [m/s]."""
OUTCOME = {"captured": 1.0, "false_capture": 1.0, "collision": -1.0}
"""The pursuer's reward at the end (the evader's is its negative): a capture +1, the
pursuer's collision −1; an escape, a loss or the time running out 0."""


class TrackParallelEnv(ParallelEnv):
    """Two agents, ``pursuer`` and ``evader``, stepped together.

    Args:
        scenario: a bundled scenario's name or a path; its goal becomes the evader, starting
            where the scenario's goal does.
        overrides: dotted keys, as the Gymnasium environment takes them.
        evader_speed: the evader's fastest speed [m/s] (the scenario goal's ``speed`` by
            default, else half the robot's).
        evader_turn_rate: its fastest turn [rad/s].
        reward: ``"capture"`` (zero-sum: the pursuer +1 on a capture, −1 on a collision,
            the evader the negative) or ``"env"`` (the pursuer the Gymnasium environment's
            own reward, the evader its negative).
        normalize: the evader's observation scaled into [-1, 1] (the pursuer's as
            ``TrackEnv``'s ``normalize``).
        **kwargs: the rest of :class:`~pbtrack.gym.TrackEnv`'s arguments (``observations``,
            ``starts``, ``render_mode``, ...).
    """

    metadata = {"name": "pbtrack_pursuit_v0", "render_modes": ["rgb_array"], "render_fps": 60}  # noqa: RUF012

    def __init__(
        self,
        scenario: str = "chase_vision",
        overrides: Mapping[str, Any] | None = None,
        evader_speed: float | None = None,
        evader_turn_rate: float = 1.0,
        reward: str = "capture",
        normalize: bool = True,
        **kwargs: Any,
    ) -> None:
        if reward not in ("capture", "env"):
            raise ValueError(f"reward must be 'capture' or 'env', got {reward!r}")
        if not (isinstance(evader_turn_rate, int | float) and 0.0 < evader_turn_rate <= 100.0):
            raise ValueError(
                f"evader_turn_rate must be in (0, 100] rad/s, got {evader_turn_rate!r}"
            )
        probe = TrackEnv(scenario, overrides, starts="scenario")
        goal, robot = probe.scenario.goal, probe.scenario.robot
        probe.close()
        speed = evader_speed
        if speed is None:
            speed = getattr(goal.motion, "speed", None) or 0.5 * robot.speed
        if not (isinstance(speed, int | float) and 0.0 < speed <= 50.0):
            raise ValueError(f"evader_speed must be in (0, 50] m/s, got {speed!r}")
        heading = getattr(goal.motion, "heading", None)
        motion = {"type": MOTION, "speed": float(speed), "max_turn_rate": float(evader_turn_rate)}
        if isinstance(heading, float):
            motion["heading"] = heading
        self._env = TrackEnv(
            scenario,
            {**dict(overrides or {}), "goal.motion": motion},
            normalize=normalize,
            **kwargs,
        )
        self.scenario = self._env.scenario
        self.evader_speed, self.evader_turn_rate = float(speed), float(evader_turn_rate)
        self.render_mode = self._env.render_mode
        self.metadata = {**self.metadata, "render_fps": self.scenario.world.control_hz}
        self.possible_agents = [PURSUER, EVADER]
        self.agents: list[str] = []
        self._reward, self.normalize = reward, normalize
        self._scale = self._scales()  # of the evader's observation
        self._spaces = {
            PURSUER: (self._env.observation_space, self._env.action_space),
            EVADER: (self._evader_observation_space(), spaces.Box(-1.0, 1.0, (2,), np.float32)),
        }
        self._evader: Commanded | None = None
        self.max_episode_steps = self._env.max_episode_steps

    @functools.cache  # noqa: B019 - PettingZoo asks for the same object
    def observation_space(self, agent: str) -> spaces.Space[Any]:
        return self._spaces[self._agent(agent)][0]

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> spaces.Space[Any]:
        return self._spaces[self._agent(agent)][1]

    def _agent(self, agent: str) -> str:
        if agent not in self.possible_agents:
            raise KeyError(f"no agent {agent!r}: the agents are {', '.join(self.possible_agents)}")
        return agent

    def _scales(self) -> np.ndarray:
        robot = self.scenario.robot
        return np.array(
            [
                self.scenario.world.escape_range,
                math.pi,
                math.pi,
                self.evader_speed,
                2.0 * robot.speed,
            ]
        )

    def _evader_observation_space(self) -> spaces.Box:
        scales = self._scale
        low = np.array([0.0, -1.0, -1.0, 0.0, -1.0])
        high = np.ones(5)
        if not self.normalize:
            low, high = low * scales, high * scales
        return spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)

    # -- the episode ---------------------------------------------------------------------
    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        """An episode, as ``TrackEnv.reset`` starts it; of ``options`` only ``overrides`` is
        read (PettingZoo's API test passes others, which the environment leaves)."""
        kept = None if options is None else {k: v for k, v in options.items() if k == "overrides"}
        observation, info = self._env.reset(seed=seed, options=kept or None)
        episode = self._episode()
        self._evader = episode.goal_motion.inner  # type: ignore[attr-defined]
        self.agents = list(self.possible_agents)
        observations = {PURSUER: observation, EVADER: self._evader_observation()}
        return observations, {PURSUER: info, EVADER: self._evader_info()}

    def step(self, actions: Mapping[str, Any]) -> tuple[dict[str, Any], ...]:
        if not self.agents:
            raise RuntimeError("the episode is over; reset() starts another")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"step needs an action for every agent: none for {', '.join(missing)}")
        evade = np.asarray(actions[EVADER], dtype=np.float64).reshape(-1)
        if evade.shape != (2,) or not np.all(np.isfinite(evade)):
            raise ValueError(
                f"the evader's action must be 2 finite numbers, got {actions[EVADER]!r}"
            )
        evade = np.clip(evade, -1.0, 1.0)
        assert self._evader is not None
        self._evader.command(
            0.5 * (evade[0] + 1.0) * self.evader_speed, evade[1] * self.evader_turn_rate
        )
        observation, reward, terminated, truncated, info = self._env.step(actions[PURSUER])
        if self._reward == "capture":
            reason = info.get("end_reason")
            reward = OUTCOME.get(reason, 0.0) if terminated else 0.0
        rewards = {PURSUER: float(reward), EVADER: 0.0 - float(reward)}  # (no −0.0)
        observations = {PURSUER: observation, EVADER: self._evader_observation()}
        infos = {PURSUER: info, EVADER: self._evader_info()}
        if "metrics" in info:
            infos[EVADER]["metrics"] = info["metrics"]
        terminations = dict.fromkeys(self.agents, bool(terminated))
        truncations = dict.fromkeys(self.agents, bool(truncated))
        if terminated or truncated:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def _episode(self) -> Any:
        """The Gymnasium environment's episode under way."""
        episode = self._env._episode
        assert episode is not None, "reset() first"
        return episode

    def _evader_observation(self) -> np.ndarray:
        episode = self._episode()
        truth = episode.truth()
        goal, base = truth.goal, truth.base
        dx, dy = base.x - goal.x, base.y - goal.y
        range_ = math.hypot(dx, dy)
        bearing = wrap_to_pi(math.atan2(dy, dx) - goal.heading)
        aspect = wrap_to_pi(base.yaw - math.atan2(-dy, -dx))  # 0: coming straight at it
        values = np.array([range_, bearing, aspect, goal.speed, base.speed])
        if self.normalize:
            values = values / self._scale
        space = self._spaces[EVADER][0]
        return np.clip(values, space.low, space.high).astype(np.float32)

    def _evader_info(self) -> dict[str, Any]:
        episode = self._episode()
        goal = episode.truth().goal
        return {"x": goal.x, "y": goal.y, "heading": goal.heading, "speed": goal.speed}

    def tracker_action(self, infos: Mapping[str, Mapping[str, Any]]) -> np.ndarray:
        """The built-in tracker's action for the pursuer (``TrackerPolicy``'s)."""
        return np.asarray(infos[PURSUER]["tracker_action"])

    @property
    def result(self) -> Any:
        """The last finished episode's result, as ``pbtrack run`` gives it."""
        return self._env.result

    def render(self) -> np.ndarray | None:
        return self._env.render()

    def close(self) -> None:
        self._env.close()


def parallel_env(scenario: str = "chase_vision", **kwargs: Any) -> TrackParallelEnv:
    """``pbtrack.multiagent.parallel_env(scenario=...)``: see :class:`TrackParallelEnv`."""
    return TrackParallelEnv(scenario, **kwargs)
