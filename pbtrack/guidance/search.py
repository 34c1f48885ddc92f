"""What the robot does while it cannot see the goal.

Until ``search_after`` without a detection, PN coasts on the filter. Then the robot drives,
clear of obstacles, toward where the goal should be by now: its last measured position moved
on at the velocity fitted to its last sightings (or, if it was never seen, where it is said
to start). Moving changes what the obstacles hide. The camera stays on that point. Within
``ARRIVED`` of it, the robot turns in place and the camera sweeps.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from pbtrack.angles import wrap_to_pi
from pbtrack.guidance.avoidance import clear_heading
from pbtrack.guidance.laws import heading_loop
from pbtrack.perception.obstacles import ObstacleView

SEARCH_TURN_RATE = 0.8
"""Yaw rate of the robot turning in place to search [rad/s]."""
SEARCH_SPEED = 0.5
"""Speed while searching near obstacles, as a fraction of the cruise speed."""
SLOW_WITHIN = 1.0
"""The search slows to ``SEARCH_SPEED`` within this distance of an obstacle's C_i [m]."""
ARRIVED = 1.5
"""Distance from the predicted goal at which the robot stops driving there [m]."""


def arrived(x: float, y: float, target: tuple[float, float] | None) -> bool:
    """Whether there is nowhere left to drive: no target, or within ``ARRIVED`` of it."""
    return target is None or math.hypot(target[0] - x, target[1] - y) < ARRIVED


def search_command(
    x: float,
    y: float,
    yaw: float,
    target: tuple[float, float] | None,
    cruise_speed: float,
    heading_gain: float,
    views: Sequence[ObstacleView] = (),
    deviation: float = 0.1,
) -> tuple[float, float]:
    """(speed [m/s], yaw rate [rad/s]) toward ``target`` [m], the predicted goal.

    The heading is held clear of the obstacles' cones (on the side nearer the bearing), and
    the speed (the cruise speed, half of it near an obstacle) falls as cos of the
    heading error, to nothing beyond 90°.
    """
    if arrived(x, y, target):
        return 0.0, SEARCH_TURN_RATE
    assert target is not None
    bearing = math.atan2(target[1] - y, target[0] - x)
    left = clear_heading(bearing, views, "left", deviation)
    right = clear_heading(bearing, views, "right", deviation)
    heading = left if abs(wrap_to_pi(left - bearing)) <= abs(wrap_to_pi(right - bearing)) else right
    error = wrap_to_pi(heading - yaw)
    near = any(v.range - v.radius < SLOW_WITHIN for v in views)
    speed = (SEARCH_SPEED if near else 1.0) * cruise_speed
    return speed * max(0.0, math.cos(error)), heading_loop(heading_gain, heading, yaw)
