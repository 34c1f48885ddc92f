"""Step responses of the dynamic base: what its speed and yaw rate do after a command step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pbtrack.actuation.skid_steer import SkidSteerBase, identify_effective_track
from pbtrack.config.schema import RobotConfig, Scenario
from pbtrack.world import World


@dataclass(frozen=True)
class StepResponse:
    """Measured speed [m/s] and yaw rate [rad/s] at each control tick after the step."""

    t: np.ndarray  # [s]
    speed: np.ndarray
    yaw_rate: np.ndarray
    speed_cmd: float
    yaw_rate_cmd: float

    def settled(self, window: float = 1.0) -> tuple[float, float]:
        """Mean speed and yaw rate over the last ``window`` seconds."""
        tail = self.t >= self.t[-1] - window
        return float(np.mean(self.speed[tail])), float(np.mean(self.yaw_rate[tail]))

    @staticmethod
    def _rise_time(t: np.ndarray, values: np.ndarray, target: float) -> float | None:
        """Time from 10 % to 90 % of ``target`` [s]; None when never reached."""
        if target == 0.0:
            return None
        fraction = values / target
        above10, above90 = np.nonzero(fraction >= 0.1)[0], np.nonzero(fraction >= 0.9)[0]
        if not len(above10) or not len(above90):
            return None
        return float(t[above90[0]] - t[above10[0]])

    def rise_times(self) -> tuple[float | None, float | None]:
        """10–90 % rise times of speed and yaw rate [s]."""
        return (
            self._rise_time(self.t, self.speed, self.speed_cmd),
            self._rise_time(self.t, self.yaw_rate, self.yaw_rate_cmd),
        )

    def overshoots(self) -> tuple[float, float]:
        """Peak overshoot of speed and yaw rate as a fraction of the command."""

        def overshoot(values: np.ndarray, target: float) -> float:
            return 0.0 if target == 0.0 else max(0.0, float(np.max(values / target)) - 1.0)

        return overshoot(self.speed, self.speed_cmd), overshoot(self.yaw_rate, self.yaw_rate_cmd)


def step_response(
    speed: float,
    yaw_rate: float,
    heading: float = 0.0,
    duration: float = 4.0,
    robot: RobotConfig | None = None,
    control_hz: int = 60,
    physics_hz: int = 240,
    world: World | None = None,
) -> StepResponse:
    """Start the dynamic base at rest facing ``heading`` [rad] and command a constant
    (speed [m/s], yaw rate [rad/s]) for ``duration`` [s]."""
    robot = robot or RobotConfig(actuation="dynamic")
    scenario = Scenario(robot=robot)
    track = identify_effective_track(robot, physics_hz)
    own = world is None
    world = world or World()
    try:
        world.build(scenario, physics_hz)
        base = SkidSteerBase(world, robot, control_hz, physics_hz, track)
        base.reset(0.0, 0.0, heading, 0.0)
        ticks = round(duration * control_hz)
        speeds, rates = np.empty(ticks), np.empty(ticks)
        for i in range(ticks):
            base.advance(speed, yaw_rate)
            state = base.state()
            speeds[i], rates[i] = state.speed, state.yaw_rate
    finally:
        if own:
            world.close()
    return StepResponse(np.arange(1, ticks + 1) / control_hz, speeds, rates, speed, yaw_rate)
