"""The evader an agent drives: a goal motion whose speed and yaw rate are set each step, and
a random evader that turns as pbtrack's ``random`` goal motion does."""

from __future__ import annotations

import math

import numpy as np

from pbtrack.goal.motion import GoalState
from pbtrack.goal.reactive import PursuerState
from pbtrack.kinematics import unicycle_step


class Commanded:
    """A goal moved by commands: each step it follows the unicycle (1) at the speed [m/s] and
    yaw rate [rad/s] last given by :meth:`command` (at rest until the first), exactly.

    Made by the scenario's ``goal.motion`` ``{type: "pbtrack.multiagent.evader:Commanded",
    speed, max_turn_rate, heading}`` (its fastest speed, its fastest turn, where it faces at
    the start); :func:`pbtrack.multiagent.parallel_env` writes that for you.
    """

    reactive = True

    def __init__(
        self,
        start: tuple[float, float],
        rng: np.random.Generator,
        speed: float,
        max_turn_rate: float,
        heading: float = 0.0,
    ) -> None:
        self.top_speed = float(speed)  # [m/s]
        self.max_turn_rate = float(max_turn_rate)  # [rad/s]
        self._x, self._y = map(float, start)
        self._heading, self._t = float(heading), 0.0
        self._speed, self._rate = 0.0, 0.0

    def command(self, speed: float, yaw_rate: float) -> None:
        """Move at ``speed`` [m/s] turning at ``yaw_rate`` [rad/s] until the next command
        (clipped to [0, top speed] and ± the fastest turn)."""
        self._speed = min(max(float(speed), 0.0), self.top_speed)
        self._rate = min(max(float(yaw_rate), -self.max_turn_rate), self.max_turn_rate)

    def state(self, t: float, pursuer: PursuerState | None = None) -> GoalState:
        if t > self._t:
            self._x, self._y, heading = unicycle_step(
                self._x, self._y, self._heading, self._speed, self._rate, t - self._t
            )
            self._heading = math.remainder(heading, 2.0 * math.pi)
            self._t = t
        return GoalState(self._x, self._y, self._heading, self._speed)


class RandomEvader:
    """Random manoeuvres as actions: arcs of turn rate uniform within ± ``speed /
    min_turn_radius`` and of duration exponential with mean ``mean_segment`` [s] (clipped to
    [0.5, 4] × it), at constant ``speed``, drawn from ``seed`` in the order pbtrack's
    ``random`` goal motion draws them; each step holds the rate of the arc it starts in.

    Called with the step's time [s], it gives the evader's (speed [m/s], yaw rate [rad/s]).
    """

    def __init__(
        self, seed: int, speed: float, min_turn_radius: float = 5.0, mean_segment: float = 4.0
    ) -> None:
        self._rng = np.random.default_rng(seed)
        self.speed, self._max_rate, self._mean = speed, speed / min_turn_radius, mean_segment
        self._ends, self._rates = [0.0], [0.0]

    def __call__(self, t: float) -> tuple[float, float]:
        while self._ends[-1] <= t:
            rate = float(self._rng.uniform(-self._max_rate, self._max_rate))
            mean = self._mean
            duration = float(np.clip(self._rng.exponential(mean), 0.5 * mean, 4.0 * mean))
            self._rates.append(rate)
            self._ends.append(self._ends[-1] + duration)
        i = next(k for k, end in enumerate(self._ends) if end > t)
        return self.speed, self._rates[i]
