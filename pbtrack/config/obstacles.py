"""The ``obstacles`` and ``obstacle_field`` sections, and the footprint of an obstacle."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import (
    Field,
    ValidationInfo,
    field_validator,
)

from pbtrack.config.primitives import (
    Angle,
    Color,
    Coordinate,
    Length,
    NonNegativeFloat,
    Point,
    Section,
    _ordered,
    _real,
)


class ObstacleFieldConfig(Section):
    count: Annotated[int, Field(strict=True, ge=1, le=500)]
    """Obstacles to place."""
    x: Point
    """[min, max] of the obstacles' centres along x [m]."""
    y: Point
    """[min, max] along y [m]."""
    min_size: _real(gt=0.0, le=100.0) = 0.3
    """Smallest radius (cylinders) or half-side (boxes) [m]."""
    max_size: _real(gt=0.0, le=100.0) = 1.0
    """Largest [m]; at least ``min_size``."""
    keep_clear: Length = 3.0
    """No obstacle comes nearer than this to the robot's or the goal's start [m]."""
    spacing: NonNegativeFloat = 2.0
    """Least free gap between two obstacles [m]."""

    @field_validator("x", "y")
    @classmethod
    def _range_ordered(cls, bounds: tuple[float, float]) -> tuple[float, float]:
        return _ordered(bounds)

    @field_validator("max_size")
    @classmethod
    def _sizes_ordered(cls, max_size: float, info: ValidationInfo) -> float:
        min_size = info.data.get("min_size")
        if min_size is not None and max_size < min_size:
            raise ValueError(f"must be ≥ min_size ({min_size})")
        return max_size


class CylinderObstacle(Section):
    type: Literal["cylinder"]
    """An upright cylinder."""
    x: Coordinate
    """Centre, x [m]."""
    y: Coordinate
    """Centre, y [m]."""
    radius: _real(gt=0.0, le=100.0)
    """[m]"""
    height: _real(gt=0.0, le=100.0) = 1.0
    """[m]"""
    color: Color = (0.45, 0.45, 0.5)
    """RGB in [0, 1]."""


class BoxObstacle(Section):
    type: Literal["box"]
    """A box standing on the ground."""
    x: Coordinate
    """Centre, x [m]."""
    y: Coordinate
    """Centre, y [m]."""
    size: tuple[_real(gt=0.0, le=200.0), _real(gt=0.0, le=200.0), _real(gt=0.0, le=200.0)]
    """Edge lengths along x, y, z before the yaw [m]."""
    yaw: Angle = 0.0
    """Rotation about the vertical [rad]."""
    color: Color = (0.5, 0.42, 0.38)
    """RGB in [0, 1]."""


Obstacle = Annotated[CylinderObstacle | BoxObstacle, Field(discriminator="type")]


def footprint_radius(obstacle: CylinderObstacle | BoxObstacle) -> float:
    """Radius of the circle about an obstacle's centre that holds its footprint [m]."""
    if isinstance(obstacle, CylinderObstacle):
        return obstacle.radius
    return math.hypot(obstacle.size[0], obstacle.size[1]) / 2


def inside_footprint(obstacle: CylinderObstacle | BoxObstacle, x: float, y: float) -> bool:
    """Whether the point (x, y) [m] is inside the obstacle's footprint."""
    dx, dy = x - obstacle.x, y - obstacle.y
    if isinstance(obstacle, CylinderObstacle):
        return math.hypot(dx, dy) < obstacle.radius
    cos, sin = math.cos(obstacle.yaw), math.sin(obstacle.yaw)
    along, across = cos * dx + sin * dy, -sin * dx + cos * dy
    return abs(along) < obstacle.size[0] / 2 and abs(across) < obstacle.size[1] / 2
