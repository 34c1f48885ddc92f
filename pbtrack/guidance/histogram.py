"""The polar obstacle histogram (38)/(39) and the collision-course test (37). Pure."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pbtrack.angles import wrap_to_pi
from pbtrack.perception.obstacles import ObstacleView


def polar_histogram(
    views: Sequence[ObstacleView], view_range: float, resolution: float
) -> tuple[np.ndarray, np.ndarray]:
    """H(γ) on a grid of γ over [−π, π) [rad]. (38)/(39)

    ``h_i(γ) = r_i / R_view`` for γ in [β_i1, β_i2] and 0 elsewhere, for the obstacles in
    the active region (r_i ≤ R_view). Where several cover one γ, the union keeps the
    nearest (the smallest distance ratio): that is the one the robot would meet first.
    """
    gammas = np.arange(-math.pi, math.pi, resolution)
    histogram = np.zeros_like(gammas)
    for view in views:
        if view.range - view.radius > view_range:
            continue
        inside = np.abs(np.angle(np.exp(1j * (gammas - view.los)))) <= view.half_width
        ratio = min(view.range / view_range, 1.0)
        covered = inside & ((histogram == 0) | (histogram > ratio))
        histogram[covered] = ratio
    return gammas, histogram


def value_at(gammas: np.ndarray, histogram: np.ndarray, gamma: float) -> float:
    """H at angle γ [rad] (nearest bin)."""
    resolution = gammas[1] - gammas[0]
    index = round((wrap_to_pi(gamma) + math.pi) / resolution) % len(gammas)
    return float(histogram[index])


def on_collision_course(heading: float, view: ObstacleView) -> bool:
    """θR ∈ [β_i1, β_i2], angles compared modulo 2π. (37)"""
    return abs(wrap_to_pi(heading - view.los)) <= view.half_width
