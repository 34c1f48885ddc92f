"""Angle and rotation helpers [rad]. LOS angles are kept unwrapped (continuous in time)
throughout."""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_to_pi(angle: float) -> float:
    """The angle mapped to [-π, π) [rad]."""
    return (angle + math.pi) % TWO_PI - math.pi


def unwrap_next(previous: float, wrapped: float) -> float:
    """The unwrapped angle nearest ``previous`` that equals ``wrapped`` modulo 2π [rad]."""
    return previous + wrap_to_pi(wrapped - previous)


def los_angle(robot_x: float, robot_y: float, goal_x: float, goal_y: float) -> float:
    """Line-of-sight angle robot→goal from the world +x axis, wrapped to (-π, π] [rad]. (9)"""
    return math.atan2(goal_y - robot_y, goal_x - robot_x)


def yaw_from_quaternion(qx: float, qy: float, qz: float, qw: float) -> float:
    """The rotation about z [rad] of a unit quaternion (x, y, z, w)."""
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def rotation_from_quaternion(qx: float, qy: float, qz: float, qw: float) -> np.ndarray:
    """The rotation matrix (3 × 3) of a unit quaternion (x, y, z, w)."""
    return np.array(
        [
            [1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy - qz * qw), 2.0 * (qx * qz + qy * qw)],
            [2.0 * (qx * qy + qz * qw), 1.0 - 2.0 * (qx * qx + qz * qz), 2.0 * (qy * qz - qx * qw)],
            [2.0 * (qx * qz - qy * qw), 2.0 * (qy * qz + qx * qw), 1.0 - 2.0 * (qx * qx + qy * qy)],
        ]
    )
