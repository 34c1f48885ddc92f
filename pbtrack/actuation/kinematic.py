"""The paper's robot: the base pose follows the unicycle model (1) exactly."""

from __future__ import annotations

from pbtrack.actuation.base import BaseState
from pbtrack.kinematics import unicycle_step
from pbtrack.world import World


class KinematicBase:
    """Integrates (1) in closed form over each control period and places the robot there.

    The command is achieved at once (no acceleration limit): the ideal model of the paper.
    """

    def __init__(self, world: World, control_dt: float) -> None:
        self._world = world
        self._dt = control_dt
        self._state = BaseState(0.0, 0.0, 0.0, 0.0, 0.0)

    def reset(self, x: float, y: float, yaw: float, speed: float) -> None:
        self._state = BaseState(x, y, yaw, speed, 0.0)
        self._world.set_robot_pose(x, y, yaw)

    def state(self) -> BaseState:
        return self._state

    def advance(self, speed: float, yaw_rate: float) -> None:
        s = self._state
        x, y, yaw = unicycle_step(s.x, s.y, s.yaw, speed, yaw_rate, self._dt)  # (1)
        self._state = BaseState(x, y, yaw, speed, yaw_rate)
        self._world.set_robot_pose(x, y, yaw)
