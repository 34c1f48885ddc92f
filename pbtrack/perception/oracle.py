"""Ground-truth perception (the paper's assumption A4): σ, σ̇ and r from the true states."""

from __future__ import annotations

import math

from pbtrack.angles import los_angle, unwrap_next
from pbtrack.goal.motion import GoalState
from pbtrack.kinematics import relative_rates
from pbtrack.perception.estimate import LosEstimate


class OraclePerception:
    """Exact LOS angle (9), unwrapped, and LOS rate from the relative kinematics (20)."""

    def __init__(self) -> None:
        self._los: float | None = None

    def observe(
        self, x: float, y: float, heading: float, speed: float, goal: GoalState
    ) -> LosEstimate:
        """The LOS seen from a robot at (x, y) [m] heading ``heading`` [rad] at ``speed`` [m/s]."""
        wrapped = los_angle(x, y, goal.x, goal.y)
        los = wrapped if self._los is None else unwrap_next(self._los, wrapped)
        self._los = los
        range_ = math.hypot(goal.x - x, goal.y - y)
        los_rate = (
            relative_rates(range_, los, goal.speed, goal.heading, speed, heading)[1]
            if range_ > 0.0
            else 0.0
        )
        return LosEstimate(los, los_rate, range_, True)
