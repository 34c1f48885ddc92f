"""What the robot does while it cannot see the goal.

After ``search_after`` without a detection (coasting on the filter until then), the robot
stops and looks where the filter predicts the goal, which may only be hidden; after twice
that, the camera sweeps a full circle; then the robot drives, at half speed and clear of
obstacles, to where the goal was last seen, sweeping as it goes, and turns in place there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from pbtrack.angles import wrap_to_pi
from pbtrack.guidance.avoidance import clear_heading
from pbtrack.perception.obstacles import ObstacleView

SEARCH_TURN_RATE = 0.8
"""Yaw rate of the robot turning in place to search [rad/s]."""
ARRIVED = 1.5
"""Distance from the last sighting at which the robot stops driving there [m]."""


def search_command(
    time_searching: float,
    pan_rate: float,
    x: float,
    y: float,
    yaw: float,
    last_seen: tuple[float, float] | None,
    cruise_speed: float,
    heading_gain: float,
    views: Sequence[ObstacleView] = (),
    deviation: float = 0.1,
) -> tuple[float, float]:
    """(speed [m/s], yaw rate [rad/s]) after ``time_searching`` [s] of search."""
    full_sweep = 2.0 * math.pi / (0.5 * pan_rate)
    if time_searching <= full_sweep:
        return 0.0, 0.0
    if last_seen is None or math.hypot(last_seen[0] - x, last_seen[1] - y) < ARRIVED:
        return 0.0, SEARCH_TURN_RATE
    bearing = math.atan2(last_seen[1] - y, last_seen[0] - x)
    left = clear_heading(bearing, views, "left", deviation)
    right = clear_heading(bearing, views, "right", deviation)
    heading = left if abs(wrap_to_pi(left - bearing)) <= abs(wrap_to_pi(right - bearing)) else right
    return 0.5 * cruise_speed, heading_gain * wrap_to_pi(heading - yaw)
