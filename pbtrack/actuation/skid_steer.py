"""The Husky-like base under PyBullet physics: four wheel motors, skid-steer turning.

A commanded (v, ω) is rate-limited and saturated, corrected by two PI loops that close on
the *measured* forward speed and yaw rate (the commanded yaw rate is never assumed to be
achieved: a skid-steer base slips when it turns), and mapped to left and right wheel
speeds with an effective track width identified from the model by simulation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pbtrack.actuation.base import BaseState
from pbtrack.angles import unwrap_next
from pbtrack.config.schema import RobotConfig, Scenario
from pbtrack.world import World
from pbtrack.world.bullet import pb

LEFT_WHEELS = ("front_left_wheel_joint", "rear_left_wheel_joint")
RIGHT_WHEELS = ("front_right_wheel_joint", "rear_right_wheel_joint")

SPEED_KP = 0.8
"""Speed loop, proportional gain [1]."""
SPEED_KI = 3.0
"""Speed loop, integral gain [1/s]."""
YAW_RATE_KP = 0.8
"""Yaw-rate loop, proportional gain [1]."""
YAW_RATE_KI = 4.0
"""Yaw-rate loop, integral gain [1/s]."""
INTEGRAL_LIMIT = 0.5
"""Anti-windup bound on each loop's integral [m/s·s] or [rad/s·s]."""


@dataclass(frozen=True)
class WheelGeometry:
    """What the drive needs of the model, read from the loaded URDF."""

    left: tuple[int, ...]  # joint indices
    right: tuple[int, ...]
    radius: float  # [m]
    track: float  # geometric track, wheel centre to wheel centre [m]
    max_force: float  # motor torque limit per wheel [N·m]
    max_wheel_speed: float  # [rad/s]

    @classmethod
    def of(cls, world: World) -> WheelGeometry:
        cid, robot = world.client, world.robot_id
        left = tuple(world.joints[name] for name in LEFT_WHEELS)
        right = tuple(world.joints[name] for name in RIGHT_WHEELS)
        info = pb.getJointInfo(robot, left[0], physicsClientId=cid)
        shape = pb.getCollisionShapeData(robot, left[0], physicsClientId=cid)[0]
        y_left = info[14][1]
        y_right = pb.getJointInfo(robot, right[0], physicsClientId=cid)[14][1]
        return cls(left, right, shape[3][1], y_left - y_right, info[10], info[11])


def configure_contacts(world: World, robot: RobotConfig) -> None:
    """Wheel friction for repeatable turning at every heading.

    Measured on this model: with PyBullet's cone friction and isotropic wheels, the yaw rate
    produced by the same wheel speeds varied by a factor of two between headings 0° and 45°
    and chattered. The pyramid (axis-aligned) friction model with the friction across each
    wheel reduced to ``lateral_friction_ratio`` of that along it (anisotropic friction, in the
    wheel's own frame) gives the same yaw rate within a few per cent at every heading.
    """
    cid = world.client
    pb.setPhysicsEngineParameter(enableConeFriction=0, physicsClientId=cid)
    for joint in (
        *(world.joints[n] for n in LEFT_WHEELS),
        *(world.joints[n] for n in RIGHT_WHEELS),
    ):
        pb.changeDynamics(
            world.robot_id,
            joint,
            lateralFriction=robot.wheel_friction,
            anisotropicFriction=(1.0, robot.lateral_friction_ratio, 1.0),
            rollingFriction=0.0,
            spinningFriction=0.0,
            physicsClientId=cid,
        )


IDENTIFIED_TRACKS: dict[tuple[float, float, int], float] = {
    (0.5, 0.3, 240): 0.5823911772618242,
}
"""The effective track [m] by (wheel friction, lateral friction ratio, physics rate), as
:func:`identify_effective_track` gives it: the default robot's, identified once here (a
test identifies it again), and each other one the first time a process needs it."""


def effective_track(robot: RobotConfig, physics_hz: int) -> float:
    """The effective track of ``robot`` at ``physics_hz``: identified at most once a
    process (0.17 s of physics), the default robot's not at all."""
    key = (robot.wheel_friction, robot.lateral_friction_ratio, physics_hz)
    if key not in IDENTIFIED_TRACKS:
        IDENTIFIED_TRACKS[key] = identify_effective_track(robot, physics_hz)
    return IDENTIFIED_TRACKS[key]


def identify_effective_track(robot: RobotConfig, physics_hz: int) -> float:
    """The track width [m] that maps wheel-speed difference to the yaw rate really achieved.

    Runs the model open loop in a scratch world: both sides at speeds v ∓ Δ/2 for several
    (v, Δ) and headings; each gives ``Δ / ω_measured``; the result is their mean. Skid makes
    it wider than the geometric track.
    """
    scenario = Scenario(robot=robot.model_copy(update={"actuation": "dynamic"}))
    estimates = []
    with World() as scratch:
        for speed, difference, heading in (
            (0.6, 0.3, 0.0),
            (0.6, 0.3, math.pi / 4),
            (0.0, 0.4, 0.0),
        ):
            scratch.build(scenario, physics_hz)
            configure_contacts(scratch, robot)
            wheels = WheelGeometry.of(scratch)
            scratch.set_robot_pose(0.0, 0.0, heading)
            left = (speed - difference / 2) / wheels.radius
            right = (speed + difference / 2) / wheels.radius
            _command_wheels(scratch, wheels, left, right)
            rates = []
            for step in range(3 * physics_hz):
                pb.stepSimulation(physicsClientId=scratch.client)
                if step >= 2 * physics_hz:
                    rates.append(scratch.robot_velocity()[1])
            estimates.append(difference / (sum(rates) / len(rates)))
    return sum(estimates) / len(estimates)


def _command_wheels(world: World, wheels: WheelGeometry, left: float, right: float) -> None:
    joints = (*wheels.left, *wheels.right)
    targets = (left,) * len(wheels.left) + (right,) * len(wheels.right)
    pb.setJointMotorControlArray(
        world.robot_id,
        joints,
        pb.VELOCITY_CONTROL,
        targetVelocities=targets,
        forces=(wheels.max_force,) * len(joints),
        physicsClientId=world.client,
    )


class _RateLimiter:
    def __init__(self, max_rate: float, dt: float) -> None:
        self._step = max_rate * dt
        self.value = 0.0

    def __call__(self, target: float) -> float:
        self.value += max(-self._step, min(self._step, target - self.value))
        return self.value


class _PI:
    def __init__(self, kp: float, ki: float, dt: float) -> None:
        self._kp, self._ki, self._dt = kp, ki, dt
        self.integral = 0.0

    def __call__(self, error: float) -> float:
        self.integral = max(-INTEGRAL_LIMIT, min(INTEGRAL_LIMIT, self.integral + error * self._dt))
        return self._kp * error + self._ki * self.integral


class SkidSteerBase:
    """The dynamic base: wheel velocity motors, physics stepped at ``physics_hz``.

    Args:
        world: a built world (its robot is driven).
        robot: the scenario's ``robot`` section (limits, friction).
        control_hz, physics_hz: rates [Hz]; the control rate divides the physics rate.
        effective_track: the identified track [m] (see :func:`identify_effective_track`).
    """

    def __init__(
        self,
        world: World,
        robot: RobotConfig,
        control_hz: int,
        physics_hz: int,
        effective_track: float,
    ) -> None:
        self._world = world
        self._robot = robot
        self._substeps = physics_hz // control_hz
        dt = 1.0 / control_hz
        configure_contacts(world, robot)
        self.wheels = WheelGeometry.of(world)
        self.effective_track = effective_track
        self._speed_ref = _RateLimiter(robot.max_accel, dt)
        self._yaw_rate_ref = _RateLimiter(robot.max_yaw_accel, dt)
        self._speed_loop = _PI(SPEED_KP, SPEED_KI, dt)
        self._yaw_rate_loop = _PI(YAW_RATE_KP, YAW_RATE_KI, dt)
        self._yaw = 0.0
        self._state = BaseState(0.0, 0.0, 0.0, 0.0, 0.0)

    def reset(self, x: float, y: float, yaw: float, speed: float) -> None:
        world, cid = self._world, self._world.client
        world.set_robot_pose(x, y, yaw)
        pb.resetBaseVelocity(
            world.robot_id,
            (speed * math.cos(yaw), speed * math.sin(yaw), 0.0),
            (0.0, 0.0, 0.0),
            physicsClientId=cid,
        )
        for joint in (*self.wheels.left, *self.wheels.right):
            pb.resetJointState(
                world.robot_id, joint, 0.0, speed / self.wheels.radius, physicsClientId=cid
            )
        self._speed_ref.value = speed
        self._yaw = yaw
        self._state = BaseState(x, y, yaw, speed, 0.0)

    def state(self) -> BaseState:
        return self._state

    def advance(self, speed: float, yaw_rate: float) -> None:
        robot = self._robot
        speed_ref = self._speed_ref(max(-robot.max_speed, min(robot.max_speed, speed)))
        yaw_rate_ref = self._yaw_rate_ref(
            max(-robot.max_yaw_rate, min(robot.max_yaw_rate, yaw_rate))
        )
        s = self._state
        speed_out = speed_ref + self._speed_loop(speed_ref - s.speed)
        yaw_rate_out = yaw_rate_ref + self._yaw_rate_loop(yaw_rate_ref - s.yaw_rate)
        half_track = 0.5 * self.effective_track
        left = (speed_out - yaw_rate_out * half_track) / self.wheels.radius
        right = (speed_out + yaw_rate_out * half_track) / self.wheels.radius
        fastest = max(abs(left), abs(right))
        if fastest > self.wheels.max_wheel_speed:  # keep the curvature, lose speed
            scale = self.wheels.max_wheel_speed / fastest
            left, right = left * scale, right * scale
        _command_wheels(self._world, self.wheels, left, right)
        speed_sum = yaw_rate_sum = 0.0
        for _ in range(self._substeps):
            pb.stepSimulation(physicsClientId=self._world.client)
            forward, turn = self._world.robot_velocity()
            speed_sum += forward
            yaw_rate_sum += turn
        x, y, yaw = self._world.robot_pose()
        self._yaw = unwrap_next(self._yaw, yaw)
        # Speed and yaw rate as an IMU and wheel odometry would give them: averaged over
        # the control period rather than sampled at one physics step.
        self._state = BaseState(
            x, y, self._yaw, speed_sum / self._substeps, yaw_rate_sum / self._substeps
        )
