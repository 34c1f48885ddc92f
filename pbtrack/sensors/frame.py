"""What a camera frame is: its pixels, where it was taken, and the scene it shows."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pbtrack.actuation.base import BaseState
from pbtrack.config.schema import MOUNT_TILT

Window = tuple[int, int, int, int]
"""A rectangle of the image: (top, bottom, left, right) [px], bottom and right excluded."""


@dataclass(frozen=True)
class Frame:
    """One rendered camera frame, or the part of it inside ``window``, and the camera's pose
    when it was taken, as the robot believes it (from its odometry then and the pan encoder:
    the true pose when the odometry is the truth)."""

    rgb: np.ndarray  # (h, w, 3) uint8: the window's pixels
    depth: np.ndarray  # (h, w) float32, along the optical axis [m]
    position: np.ndarray  # optical centre in the world [m]
    rotation: np.ndarray  # world-from-optical rotation (3 × 3)
    window: Window  # where these pixels lie in the whole image
    image_size: tuple[int, int]  # the whole image's (height, width) [px]

    @property
    def whole(self) -> bool:
        """Whether this is the whole image (a window may touch every edge but one)."""
        height, width = self.image_size
        return self.window == (0, height, 0, width)

    def depth_at(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Depth [m] at pixels given in the whole image's coordinates."""
        return self.depth[rows - self.window[0], cols - self.window[2]]


@dataclass(frozen=True)
class CameraMotion:
    """How the camera and the goal move during a frame's exposure (the environment's truth:
    the blur is made from it)."""

    velocity: tuple[float, float]  # the base's, in the world [m/s]
    yaw_rate: float  # the base's [rad/s]
    pan_rate: float  # the pan head's [rad/s]
    tilt_rate: float  # the tilt head's, downward positive [rad/s]
    goal: tuple[float, float, float, float]  # the goal's x, y [m] and velocity [m/s]

    def blur(self, position: np.ndarray, fx: float, exposure: float) -> float:
        """How far the image moves during the exposure [px], at most: the camera's turn,
        and the goal's motion across the view."""
        gx, gy, gvx, gvy = self.goal
        distance = max(math.hypot(gx - position[0], gy - position[1]), 0.3)
        relative = math.hypot(gvx - self.velocity[0], gvy - self.velocity[1])
        turn = abs(self.yaw_rate + self.pan_rate) + abs(self.tilt_rate)
        return fx * exposure * (turn + relative / distance)


@dataclass(frozen=True)
class CapturedView:
    """A frame captured earlier and delivered now (a camera with latency): the scene as it
    was when the frame was taken (the camera's pose, the robot's base and pan head, the
    goal), put back for the render and then undone."""

    tick: int  # the control tick of the capture
    pose: tuple[np.ndarray, np.ndarray]  # the camera's
    base: tuple[tuple[float, ...], tuple[float, ...]]  # the robot base's position, orientation
    pan: float  # [rad]
    goal: tuple[float, float]  # [m]
    motion: CameraMotion | None = None  # during its exposure
    tilt: float = MOUNT_TILT  # [rad, down]
    odometry: BaseState | None = None  # the odometry then (None: the odometry is the truth)
