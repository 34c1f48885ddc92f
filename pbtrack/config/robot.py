"""The ``robot`` section: its start, speeds, base and odometry."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import (
    Field,
    ValidationInfo,
    field_validator,
)

from pbtrack.config.primitives import MAX_ACCEL, Angle, Coordinate, Section, Speed, TurnRate, _real


class OdometryNoise(Section):
    """The odometry's errors: wheel encoders for the forward speed, a gyro for the yaw rate,
    dead-reckoned from the true start pose (see ``pbtrack/sensors/odometry.py``), all drawn
    from the seed's own stream."""

    speed: _real(ge=0.0, le=1.0) = 0.0
    """Encoder speed noise: σ of the measured forward speed over one control tick, white, as
    a fraction of the true speed [1] (0.02: 2 %)."""
    speed_scale: _real(ge=0.0, le=0.5) = 0.0
    """σ of a scale error of the measured speed drawn once per episode (a wheel radius off),
    as a fraction [1]."""
    yaw_rate: _real(ge=0.0, le=1.0) = 0.0
    """Gyro white noise density [rad/s/√Hz] (an angle random walk [rad/√s]): the measured
    yaw rate over one control tick has σ = yaw_rate·√control_hz, and the heading's error
    grows as yaw_rate·√t."""
    yaw_rate_bias: _real(ge=0.0, le=1.0) = 0.0
    """σ of a constant yaw-rate bias drawn once per episode [rad/s]: the heading drifts by
    the drawn bias times t."""


class RobotConfig(Section):
    x: Coordinate = 0.0
    """Start position along x [m]."""
    y: Coordinate = 0.0
    """Start position along y [m]."""
    yaw: Angle | Literal["aligned"] = 0.0
    """Start heading [rad], or ``aligned``: θR(t0) = Nσ(t0) + c, so PN starts at once (32)."""
    speed: Speed = 1.0
    """Cruise speed vR [m/s]."""
    max_yaw_rate: TurnRate = 2.0
    """Yaw-rate limit [rad/s]."""
    actuation: Literal["kinematic", "dynamic"] = "kinematic"
    """``kinematic``: the base follows the unicycle (1) exactly; ``dynamic``: wheel motors."""
    max_speed: Annotated[Speed, Field(validate_default=True)] = 1.0
    """Speed limit of the dynamic base [m/s] (Husky: 1.0)."""
    max_accel: _real(gt=0.0, le=MAX_ACCEL) = 1.0
    """Acceleration limit of the dynamic base [m/s²]."""
    max_yaw_accel: TurnRate = 4.0
    """Yaw-acceleration limit of the dynamic base [rad/s²]."""
    wheel_friction: _real(gt=0.0, le=2.0) = 0.5
    """Wheel–ground friction coefficient along the wheel's rolling direction."""
    lateral_friction_ratio: _real(gt=0.0, le=1.0) = 0.3
    """Friction across the wheel (along its axle) as a fraction of ``wheel_friction``."""
    odometry_noise: OdometryNoise | None = None
    """The odometry's errors, e.g. ``{speed: 0.02, yaw_rate: 0.0005, yaw_rate_bias: 0.001}``:
    the tracker's pose (and its camera's and lidar's) is then dead-reckoned, not the truth.
    None: the odometry is the truth."""

    @field_validator("max_speed")
    @classmethod
    def _speed_within_limit(cls, max_speed: float, info: ValidationInfo) -> float:
        speed = info.data.get("speed")
        if speed is not None and speed > max_speed:
            raise ValueError(f"must be at least the cruise speed ({speed})")
        return max_speed
