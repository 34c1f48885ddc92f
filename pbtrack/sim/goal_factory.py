"""Builds a goal motion from the scenario's ``goal`` section."""

from __future__ import annotations

import numpy as np

from pbtrack import plugins
from pbtrack.config.schema import (
    CircleMotion,
    GoalConfig,
    LineMotion,
    RandomMotion,
    StationaryMotion,
    UserMotion,
    WaypointsMotion,
    WeaveMotion,
)
from pbtrack.goal.motion import (
    Circle,
    GoalMotion,
    Line,
    RandomManoeuvres,
    Stationary,
    Waypoints,
    Weave,
)


def make_goal_motion(goal: GoalConfig, rng: np.random.Generator, horizon: float) -> GoalMotion:
    """The goal's motion; random manoeuvres are drawn from ``rng`` up to ``horizon`` [s]."""
    motion = goal.motion
    match motion:
        case StationaryMotion():
            return Stationary(goal.x, goal.y)
        case LineMotion():
            return Line(goal.x, goal.y, motion.heading, motion.speed)
        case CircleMotion():
            return Circle(goal.x, goal.y, *motion.center, motion.speed, motion.clockwise)
        case WeaveMotion():
            return Weave(
                goal.x,
                goal.y,
                motion.heading,
                motion.speed,
                motion.amplitude,
                motion.period,
                motion.type,
            )
        case RandomMotion():
            return RandomManoeuvres(
                rng,
                goal.x,
                goal.y,
                motion.heading,
                motion.speed,
                motion.min_turn_radius,
                motion.mean_segment,
                horizon,
            )
        case WaypointsMotion():
            points = ((goal.x, goal.y), *motion.points)
            return Waypoints(points, motion.speed, motion.loop)
        case UserMotion():
            return plugins.build_motion(motion.type, (goal.x, goal.y), motion.options, rng)
    raise TypeError(f"unknown goal motion {motion!r}")  # pragma: no cover (schema forbids it)
