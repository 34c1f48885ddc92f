"""A random obstacle field drawn from the scenario's seed."""

from __future__ import annotations

import math

import numpy as np

from pbtrack.config.schema import BoxObstacle, CylinderObstacle, ObstacleFieldConfig

MAX_TRIES = 200
"""Draws per obstacle before the field is declared too crowded."""


def draw_obstacle_field(
    field: ObstacleFieldConfig,
    rng: np.random.Generator,
    keep_clear_of: list[tuple[float, float]],
) -> list[CylinderObstacle | BoxObstacle]:
    """``field.count`` cylinders and boxes of random size and place, none within
    ``keep_clear`` of the given points (the robot's and goal's starts) and none nearer than
    ``spacing`` to another. Raises ValueError when they cannot all be placed."""
    placed: list[tuple[float, float, float]] = []  # x, y, enclosing radius
    obstacles: list[CylinderObstacle | BoxObstacle] = []
    for _ in range(field.count):
        for _ in range(MAX_TRIES):
            x = float(rng.uniform(*field.x))
            y = float(rng.uniform(*field.y))
            size = float(rng.uniform(field.min_size, field.max_size))
            is_box = bool(rng.random() < 0.4)
            yaw = float(rng.uniform(0.0, math.pi)) if is_box else 0.0
            reach = size * (math.sqrt(2.0) if is_box else 1.0)
            if any(
                math.hypot(x - px, y - py) < field.keep_clear + reach for px, py in keep_clear_of
            ):
                continue
            if any(math.hypot(x - ox, y - oy) < reach + r + field.spacing for ox, oy, r in placed):
                continue
            break
        else:
            raise ValueError(
                f"obstacle_field: could not place {field.count} obstacles in the area "
                f"(placed {len(obstacles)}); enlarge it or lower count, size or spacing"
            )
        placed.append((x, y, reach))
        height = float(rng.uniform(0.8, 1.5))
        if is_box:
            obstacles.append(
                BoxObstacle(type="box", x=x, y=y, size=(2 * size, 2 * size, height), yaw=yaw)
            )
        else:
            obstacles.append(
                CylinderObstacle(type="cylinder", x=x, y=y, radius=size, height=height)
            )
    return obstacles
