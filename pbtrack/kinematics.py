"""The unicycle model (1), integrated exactly over a step of constant inputs."""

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
    new_heading = heading + yaw_rate * duration
    radius = speed / yaw_rate
    return (
        x + radius * (math.sin(new_heading) - math.sin(heading)),
        y - radius * (math.cos(new_heading) - math.cos(heading)),
        new_heading,
    )
