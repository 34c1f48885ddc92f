"""Geometry shared by the run logs: the camera head's frame, quaternions of rotations, the
polar histogram's outline."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from pbtrack.angles import rotation_from_quaternion

if TYPE_CHECKING:
    from pbtrack.sensors.camera import Camera

HEAD_FROM_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
"""The camera head's axes (x forward, y left, z up) from the optical frame's."""
OPTICAL_IN_HEAD = (-0.5, 0.5, -0.5, 0.5)
"""That rotation as a quaternion (x, y, z, w)."""


def quaternion(rotation: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix (each component's magnitude from the diagonal, its
    sign from the antisymmetric part: exact for a rotation, and fast)."""
    (a, b, c), (d, e, f), (g, h, k) = rotation.tolist()
    w = math.sqrt(max(0.0, 1.0 + a + e + k)) / 2.0
    x = math.copysign(math.sqrt(max(0.0, 1.0 + a - e - k)) / 2.0, h - f)
    y = math.copysign(math.sqrt(max(0.0, 1.0 - a + e - k)) / 2.0, c - g)
    z = math.copysign(math.sqrt(max(0.0, 1.0 - a - e + k)) / 2.0, d - b)
    return x, y, z, w


def camera_head(
    camera: Camera, base_position: tuple[float, ...], base_quaternion: tuple[float, ...]
) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """The camera head's frame (x forward, z up, at the optical centre) in the base's: its
    position [m] and its rotation (x, y, z, w), from the camera's true pose now."""
    position, rotation = camera.pose()
    base_rotation = rotation_from_quaternion(*base_quaternion)  # world from base
    relative = base_rotation.T @ (np.asarray(position) - np.asarray(base_position))
    return relative, quaternion(base_rotation.T @ rotation @ HEAD_FROM_OPTICAL.T)


def histogram_outline(
    gammas: np.ndarray, histogram: np.ndarray, x: float, y: float, view_range: float
) -> list[tuple[float, float]]:
    """H(γ) drawn around (x, y) [m]: H(γ) = r_i / R_view where an obstacle covers γ, 0 where
    γ is free (38)–(39), so the outline lies at the obstacle's range where covered and at
    R_view where free."""
    return [
        (x + view_range * (h or 1.0) * math.cos(g), y + view_range * (h or 1.0) * math.sin(g))
        for g, h in zip(gammas.tolist(), histogram.tolist(), strict=True)
    ]
