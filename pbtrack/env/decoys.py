"""Decoys: moving look-alikes of the goal, their starts, headings and motions drawn from the
seed."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from pbtrack import streams
from pbtrack.actuation.base import BaseState
from pbtrack.config.schema import (
    BoxObstacle,
    CylinderObstacle,
    DecoysConfig,
    GoalConfig,
    footprint_radius,
    inside_footprint,
)
from pbtrack.goal.factory import make_motion
from pbtrack.goal.motion import GoalMotion, GoalState
from pbtrack.goal.reactive import PursuerState, takes_pursuer
from pbtrack.world.distractors import MAX_TRIES, segment_distance


@dataclass(frozen=True)
class Decoy:
    """One decoy: a ball of ``radius`` [m] and ``color`` moving by ``motion``."""

    radius: float  # [m]
    color: tuple[float, float, float]  # RGB in [0, 1]
    motion: GoalMotion

    @cached_property
    def reactive(self) -> bool:
        """Its motion reacts to the robot."""
        return takes_pursuer(self.motion)

    def state(self, t: float, robot: BaseState | None = None) -> GoalState:
        """Where it is at ``t`` [s] (a reactive motion seeing the ``robot``)."""
        if robot is not None and self.reactive:
            pursuer = PursuerState(robot.x, robot.y, robot.yaw, robot.speed)
            return self.motion.state(t, pursuer)  # type: ignore[call-arg]
        return self.motion.state(t)


def draw_decoys(
    config: DecoysConfig,
    seed: int,
    robot: tuple[float, float],
    goal: GoalConfig,
    obstacles: Sequence[CylinderObstacle | BoxObstacle],
    horizon: float,
) -> list[Decoy]:
    """``config.count`` decoys: each start uniform in the area (about the goal's start with
    ``around: goal``), ``keep_clear`` from the segment between the robot's and the goal's
    starts and clear of ``obstacles`` and of each other; each heading uniform in [−π, π)
    unless written. Starts and headings come from
    ``[seed, DECOYS]``, decoy k's motion from ``[seed, DECOYS, k + 1]``, so that one more
    decoy leaves the others as they were. Raises ValueError when they cannot all be placed."""
    rng = np.random.default_rng([seed, streams.DECOYS])
    ox, oy = (goal.x, goal.y) if config.around == "goal" else (0.0, 0.0)
    radius = goal.radius if config.radius == "goal" else config.radius
    color = goal.color if config.color == "goal" else config.color
    starts: list[tuple[float, float]] = []
    decoys = []
    for k in range(config.count):
        for _ in range(MAX_TRIES):
            x, y = ox + float(rng.uniform(*config.x)), oy + float(rng.uniform(*config.y))
            heading = float(rng.uniform(-math.pi, math.pi))
            if segment_distance((x, y), robot, (goal.x, goal.y)) < config.keep_clear + radius:
                continue
            if any(
                inside_footprint(o, x, y) or math.hypot(x - o.x, y - o.y) < footprint_radius(o)
                for o in obstacles
            ) or any(math.dist((x, y), other) < 2.0 * radius + 0.1 for other in starts):
                continue
            break
        else:
            raise ValueError(
                f"world.decoys: could not place {config.count} decoys in the area (placed "
                f"{len(starts)}); enlarge it or lower count, radius or keep_clear"
            )
        starts.append((x, y))
        motion = config.motion
        if config.heads:
            chosen = heading if config.heading == "drawn" else config.heading
            motion = motion.model_copy(update={"heading": chosen})
        own = np.random.default_rng([seed, streams.DECOYS, k + 1])
        decoys.append(Decoy(radius, tuple(color), make_motion(motion, (x, y), own, horizon)))
    return decoys
