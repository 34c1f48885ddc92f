"""Wheel odometry and a gyro, dead-reckoned (``robot.odometry_noise``): where the robot
believes it is, and where it believes its camera and lidar are.

The model. At each control tick k the wheel encoders give the forward speed and the gyro the
yaw rate over the control period that has just ended (the base's measured rates, which
:class:`~pbtrack.actuation.base.BaseState` holds), with errors::

    v̂_k = v_k · (1 + s + σ_v · n_k)       s ~ N(0, speed_scale²), once per episode
    ω̂_k = ω_k + b + σ_ω · √f · m_k        b ~ N(0, yaw_rate_bias²), once per episode

with n_k, m_k independent standard normals, σ_v = ``speed`` (a fraction, per tick), σ_ω =
``yaw_rate`` (a density [rad/s/√Hz]) and f the control rate [Hz]. A wheel that does not turn
reads no speed; a gyro reads its bias and noise at rest. The pose starts at the true start
pose and is integrated over each period as the unicycle (1) at constant (v̂_k, ω̂_k), the
exact arc, as the kinematic base moves: with no error, a kinematic base's odometry is its
truth, and a dynamic base's differs by what a period's mean rates miss (slip across the
wheels, rates changing within the period). So the heading errs by b·t plus a random walk of
σ_ω·√t, and the position by the speed errors and by the heading's error carried along.

Odometry knows x, y and yaw. A sensor's believed pose is its true pose relative to the true
base (the mount and the pan encoder's angle), put on the odometry's base pose standing level
on flat ground at its axle height, as a robot without attitude sensing assumes.
"""

from __future__ import annotations

import math

import numpy as np

from pbtrack import streams
from pbtrack.actuation.base import BaseState
from pbtrack.angles import rotation_from_quaternion
from pbtrack.config.schema import OdometryNoise
from pbtrack.kinematics import unicycle_step
from pbtrack.world.world import ROBOT_AXLE_HEIGHT

STREAM = streams.ODOMETRY
"""The odometry's random stream: ``np.random.default_rng([seed, STREAM])``."""

Pose = tuple[np.ndarray, np.ndarray]
"""A position [m] and a world-from-frame rotation (3 × 3)."""
BasePose = tuple[tuple[float, ...], tuple[float, ...]]
"""The robot base's position [m] and orientation (quaternion x, y, z, w), as PyBullet holds
them."""


class DeadReckoning:
    """The odometry of one episode: noisy encoder speed and gyro yaw rate, integrated.

    Args:
        noise: the scenario's ``robot.odometry_noise``.
        seed: the scenario's seed (the stream is ``[seed, STREAM]``).
        control_hz: the control rate [Hz]: one reading per tick.
    """

    def __init__(self, noise: OdometryNoise, seed: int, control_hz: int) -> None:
        self._noise = noise
        self._rng = np.random.default_rng([seed, STREAM])
        self._dt = 1.0 / control_hz  # [s]
        self._rate_sigma = noise.yaw_rate * math.sqrt(control_hz)  # per tick [rad/s]
        self.speed_scale = 0.0
        """The episode's drawn speed scale error s [1]."""
        self.yaw_rate_bias = 0.0
        """The episode's drawn yaw-rate bias b [rad/s]."""
        self.state = BaseState(0.0, 0.0, 0.0, 0.0, 0.0)
        """The odometry now: the believed pose and the measured rates."""

    def start(self, true: BaseState) -> BaseState:
        """Draw the episode's scale error and bias; the pose starts at the true start pose."""
        self.speed_scale, self.yaw_rate_bias = self._rng.standard_normal(2) * (
            self._noise.speed_scale,
            self._noise.yaw_rate_bias,
        )
        speed, yaw_rate = self._measure(true)
        self.state = BaseState(true.x, true.y, true.yaw, speed, yaw_rate)
        return self.state

    def advance(self, true: BaseState) -> BaseState:
        """One control period on: read the rates over it and integrate them (1)."""
        speed, yaw_rate = self._measure(true)
        s = self.state
        x, y, yaw = unicycle_step(s.x, s.y, s.yaw, speed, yaw_rate, self._dt)  # (1)
        self.state = BaseState(x, y, yaw, speed, yaw_rate)
        return self.state

    def _measure(self, true: BaseState) -> tuple[float, float]:
        """The encoders' speed [m/s] and the gyro's yaw rate [rad/s] over the last period."""
        n_speed, n_rate = self._rng.standard_normal(2)
        speed = true.speed * (1.0 + self.speed_scale + self._noise.speed * float(n_speed))
        yaw_rate = true.yaw_rate + self.yaw_rate_bias + self._rate_sigma * float(n_rate)
        return speed, yaw_rate


def believed_pose(pose: Pose, base: BasePose, odometry: BaseState) -> Pose:
    """A sensor's pose as the robot believes it: its true ``pose`` re-expressed relative to
    the true ``base``, put on the odometry's (x, y, yaw) at the axle height, level."""
    position, rotation = pose
    base_rotation = rotation_from_quaternion(*base[1])
    believed_rotation = _believed_rotation(odometry)
    mount_rotation = base_rotation.T @ rotation
    return (
        _believed_position(position, base, base_rotation, believed_rotation, odometry),
        believed_rotation @ mount_rotation,
    )


def believed_position(position: np.ndarray, base: BasePose, odometry: BaseState) -> np.ndarray:
    """The position part of :func:`believed_pose` alone (the same numbers)."""
    base_rotation = rotation_from_quaternion(*base[1])
    believed = _believed_rotation(odometry)
    return _believed_position(position, base, base_rotation, believed, odometry)


def _believed_rotation(odometry: BaseState) -> np.ndarray:
    cos, sin = math.cos(odometry.yaw), math.sin(odometry.yaw)
    return np.array([[cos, -sin, 0.0], [sin, cos, 0.0], [0.0, 0.0, 1.0]])


def _believed_position(
    position: np.ndarray,
    base: BasePose,
    base_rotation: np.ndarray,
    believed_rotation: np.ndarray,
    odometry: BaseState,
) -> np.ndarray:
    mount_position = base_rotation.T @ (position - np.array(base[0]))  # in the base's frame
    believed_base = np.array([odometry.x, odometry.y, ROBOT_AXLE_HEIGHT])
    return believed_base + believed_rotation @ mount_position
