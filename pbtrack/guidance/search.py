"""What the robot does while it cannot see the goal: stop, sweep the camera, then turn."""

from __future__ import annotations

import math

SEARCH_TURN_RATE = 0.8
"""Yaw rate of the robot once a full camera sweep has found nothing [rad/s]."""


def search_command(time_searching: float, pan_rate: float) -> tuple[float, float]:
    """(speed [m/s], yaw rate [rad/s]) after ``time_searching`` [s] of search.

    The camera sweeps at half its pan rate; once it has turned a full circle without a
    detection, the robot turns in place as well.
    """
    full_sweep = 2.0 * math.pi / (0.5 * pan_rate)
    return 0.0, (SEARCH_TURN_RATE if time_searching > full_sweep else 0.0)
