"""The unicycle model (1), integrated exactly over a step of constant inputs, and the
relative kinematics of a goal seen from the robot (20)."""

from __future__ import annotations

import math


def unicycle_step(
    x: float, y: float, heading: float, speed: float, yaw_rate: float, duration: float
) -> tuple[float, float, float]:
    """Pose after ``duration`` [s] at constant speed [m/s] and yaw rate [rad/s]. (1)

    ``ẋ = v cos θ``, ``ẏ = v sin θ``, ``θ̇ = ω``: a circular arc (a segment when ω = 0), so the
    result is exact whatever the step. The heading is not wrapped.
    """
    if abs(yaw_rate) < 1e-12:
        return (
            x + speed * duration * math.cos(heading),
            y + speed * duration * math.sin(heading),
            heading,
        )
    half = 0.5 * yaw_rate * duration  # the chord runs at the mean heading, sinc-shortened:
    chord = speed * duration * (math.sin(half) / half if half else 1.0)  # no (v/ω)(sin − sin)
    return (
        x + chord * math.cos(heading + half),
        y + chord * math.sin(heading + half),
        heading + yaw_rate * duration,
    )


def relative_rates(
    range_: float,
    los: float,
    goal_speed: float,
    goal_heading: float,
    robot_speed: float,
    robot_heading: float,
) -> tuple[float, float]:
    """Range rate [m/s] and LOS rate [rad/s] of the goal seen from the robot. (20)

    ``ṙ = vG cos(θG − σ) − vR cos(θR − σ)`` and ``r σ̇ = vG sin(θG − σ) − vR sin(θR − σ)``.
    """
    if range_ <= 0.0:
        raise ValueError("the LOS rate is undefined at zero range")
    range_rate = goal_speed * math.cos(goal_heading - los) - robot_speed * math.cos(
        robot_heading - los
    )
    los_rate = (
        goal_speed * math.sin(goal_heading - los) - robot_speed * math.sin(robot_heading - los)
    ) / range_
    return range_rate, los_rate
