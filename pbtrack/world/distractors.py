"""Distractors: upright cylinders, of the goal's colour by default, drawn from the seed."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pbtrack import streams
from pbtrack.config.schema import (
    BoxObstacle,
    CylinderObstacle,
    DistractorsConfig,
    footprint_radius,
)

DISTRACTOR_STREAM = streams.DISTRACTORS
"""Distractors come from ``np.random.default_rng([seed, DISTRACTOR_STREAM])``."""
MAX_TRIES = 200
"""Draws per distractor before the area is declared too crowded."""
GAP = 0.5
"""Least free gap between a distractor and any other obstacle [m]."""


def draw_distractors(
    config: DistractorsConfig,
    rng: np.random.Generator,
    robot: tuple[float, float],
    goal: tuple[float, float],
    goal_color: tuple[float, float, float],
    obstacles: Sequence[CylinderObstacle | BoxObstacle] = (),
) -> list[CylinderObstacle]:
    """``config.count`` cylinders in the area, each at least ``keep_clear`` from the segment
    between the robot's and the goal's starts, and :data:`GAP` clear of each other and of
    the circles that hold ``obstacles``' footprints. Raises ValueError when they cannot all
    be placed."""
    color = goal_color if config.color == "goal" else config.color
    placed: list[CylinderObstacle] = []
    for _ in range(config.count):
        for _ in range(MAX_TRIES):
            x, y = float(rng.uniform(*config.x)), float(rng.uniform(*config.y))
            radius = float(rng.uniform(*config.radius))
            height = float(rng.uniform(*config.height))
            if segment_distance((x, y), robot, goal) < config.keep_clear + radius:
                continue
            if any(
                math.hypot(x - other.x, y - other.y) < radius + GAP + footprint_radius(other)
                for other in (*obstacles, *placed)
            ):
                continue
            break
        else:
            raise ValueError(
                f"world.distractors: could not place {config.count} distractors in the area "
                f"(placed {len(placed)}); enlarge it or lower count, radius or keep_clear"
            )
        placed.append(
            CylinderObstacle(
                type="cylinder", x=x, y=y, radius=radius, height=height, color=tuple(color)
            )
        )
    return placed


def segment_distance(
    point: tuple[float, float], a: tuple[float, float], b: tuple[float, float]
) -> float:
    """Distance from ``point`` to the segment from ``a`` to ``b`` [m]."""
    (px, py), (ax, ay), (bx, by) = point, a, b
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else min(1.0, max(0.0, ((px - ax) * dx + (py - ay) * dy) / length2))
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))
