"""What crosses the boundary between the environment and the tracker, each control tick."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from pbtrack.actuation.base import BaseState
from pbtrack.config.schema import BoxObstacle, CylinderObstacle
from pbtrack.goal.motion import GoalState
from pbtrack.perception.estimate import LosEstimate
from pbtrack.sensors.camera import MOUNT_TILT, Camera
from pbtrack.sensors.lidar import Lidar

Claim = Literal["captured", "lost"]
"""What a tracker may declare to end the episode."""


@dataclass(frozen=True, slots=True)
class OracleView:
    """What the paper's assumption A4 grants a tracker under ``perception.mode: oracle``:
    the exact LOS and range to the goal, and the obstacles' true geometry."""

    target: LosEstimate
    obstacles: tuple[CylinderObstacle | BoxObstacle, ...]


@dataclass(frozen=True, slots=True)
class Observation:
    """What the robot's sensors give at one control tick; no truth of the goal.

    The camera and the lidar are handed over as sensors, ready to be read at this tick:
    a render and a ray cast cost time, so a tracker reads what it needs (a camera frame on
    ``frame_due`` ticks, a window of it or the whole image; a scan on ``scan_due`` ticks).
    The poses they give (a frame's, a scan's) are believed from the odometry.
    """

    tick: int
    t: float  # [s]
    odometry: BaseState  # the base's measured pose and rates (robot.odometry_noise: dead-reckoned)
    pan: float  # pan encoder [rad]
    camera: Camera | None  # vision mode only
    frame_due: bool  # a camera frame is due this tick
    lidar: Lidar | None  # vision mode with obstacles only
    scan_due: bool  # a lidar scan is due this tick
    oracle: OracleView | None  # oracle mode only
    frame_tick: int | None = None  # when the frame due now was captured (None: this tick)
    frame_t: float | None = None  # ... [s] (None: ``t``)
    frame_odometry: BaseState | None = None  # the odometry then (None: ``odometry``)
    frame_pan: float | None = None  # the pan encoder then (None: ``pan``)
    tilt: float = MOUNT_TILT  # tilt encoder: the camera's pitch down [rad]

    def capture(self) -> tuple[float, BaseState]:
        """When the frame due now was captured [s], and the odometry then: this tick's,
        unless the camera has latency."""
        if self.frame_t is None or self.frame_odometry is None:
            return self.t, self.odometry
        return self.frame_t, self.frame_odometry


@dataclass(frozen=True, slots=True)
class Command:
    """What a tracker asks of the robot for one control period."""

    speed: float  # forward speed [m/s]
    yaw_rate: float  # [rad/s]
    pan: float  # pan-head angle [rad], taken at the next camera frame
    claim: Claim | None = None  # "captured": ends it (false_capture unless truly within the
    # capture radius, where the truth has ended it already); "lost": gives the goal up
    tilt: float | None = None  # tilt-head angle, pitch down [rad] (None: held)


@dataclass(frozen=True, slots=True)
class Truth:
    """The world's state at one tick, for evaluation only (never for a tracker)."""

    goal: GoalState
    target: LosEstimate  # the true LOS, its rate and the range from the robot
    min_clearance: float  # to the nearest obstacle surface [m]; inf without obstacles
    base: BaseState  # the robot base's true state (the odometry, unless it has noise)
    decoys: tuple[GoalState, ...] = ()  # each decoy's state (``world.decoys``)
