"""The scenario schema. SI units throughout: metres, seconds, radians.

Every model forbids unknown keys and is frozen once validated. Angles may be written as a
number of radians, as degrees (``"30deg"``), or as a multiple of π (``"pi/3"``, ``"-3*pi/4"``);
the resolved scenario stores radians.
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StrictBool,
    ValidationInfo,
    field_validator,
    model_validator,
)

_PI_FORM = re.compile(r"^\s*([-+]?\d*\.?\d*)\s*\*?\s*pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$")
_DEG_FORM = re.compile(r"^\s*([-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)\s*deg\s*$")


def _parse_angle(value: object) -> object:
    if not isinstance(value, str):
        return value
    if match := _DEG_FORM.match(value):
        return math.radians(float(match.group(1)))
    if match := _PI_FORM.match(value):
        factor = match.group(1)
        factor = {"": 1.0, "+": 1.0, "-": -1.0}.get(factor) or float(factor)
        divisor = float(match.group(2)) if match.group(2) else 1.0
        return factor * math.pi / divisor
    raise ValueError(f"not an angle: {value!r} (write radians, '30deg' or 'pi/3')")


class _KeyedError(ValueError):
    """A cross-section check's error, naming the dotted key it is about."""

    def __init__(self, key: str, problem: str) -> None:
        super().__init__(f"{key}: {problem}")


Angle = Annotated[float, Field(strict=True, allow_inf_nan=False), BeforeValidator(_parse_angle)]
"""An angle [rad]; accepts ``"30deg"`` and ``"pi/3"`` forms too."""

# Numbers are strict: a quoted "3" or a bare `yes` is a wrong type, not a number.
PositiveFloat = Annotated[float, Field(strict=True, gt=0.0, allow_inf_nan=False)]
NonNegativeFloat = Annotated[float, Field(strict=True, ge=0.0, allow_inf_nan=False)]
Finite = Annotated[float, Field(strict=True, allow_inf_nan=False)]
UnitFloat = Annotated[float, Field(strict=True, ge=0.0, le=1.0)]
Point = tuple[Finite, Finite]


class Section(BaseModel):
    """Base of every scenario section: unknown keys rejected, frozen once validated."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class WorldConfig(Section):
    physics_hz: Annotated[int, Field(strict=True, gt=0, le=10_000)] = 240
    """Physics step rate [Hz] (dynamic actuation)."""
    control_hz: Annotated[int, Field(strict=True, gt=0, le=1_000)] = 60
    """Control (guidance) rate [Hz]; must divide physics_hz."""
    duration: PositiveFloat = 120.0
    """Longest run [s]; the run ends as ``timeout`` there."""
    capture_radius: PositiveFloat = 0.5
    """The goal counts as caught when the range falls to this [m]."""
    escape_range: PositiveFloat = 200.0
    """The run ends as ``escaped`` when the range exceeds this [m]."""

    @field_validator("control_hz")
    @classmethod
    def _rates_divide(cls, control_hz: int, info: ValidationInfo) -> int:
        physics_hz = info.data.get("physics_hz")
        if physics_hz is not None and physics_hz % control_hz:
            raise ValueError(f"must divide physics_hz ({physics_hz})")
        return control_hz


class RobotConfig(Section):
    x: Finite = 0.0
    """Start position [m]."""
    y: Finite = 0.0
    yaw: Angle | Literal["aligned"] = 0.0
    """Start heading [rad], or ``aligned``: θR(t0) = Nσ(t0) + c, so PN starts at once (32)."""
    speed: PositiveFloat = 1.0
    """Cruise speed vR [m/s]."""
    max_yaw_rate: PositiveFloat = 2.0
    """Yaw-rate limit [rad/s]."""
    actuation: Literal["kinematic", "dynamic"] = "kinematic"
    """``kinematic``: the base follows the unicycle (1) exactly; ``dynamic``: wheel motors."""
    max_speed: Annotated[PositiveFloat, Field(validate_default=True)] = 1.0
    """Speed limit of the dynamic base [m/s] (Husky: 1.0)."""
    max_accel: PositiveFloat = 1.0
    """Acceleration limit of the dynamic base [m/s²]."""
    max_yaw_accel: PositiveFloat = 4.0
    """Yaw-acceleration limit of the dynamic base [rad/s²]."""
    wheel_friction: Annotated[float, Field(strict=True, gt=0.0, le=2.0)] = 0.5
    """Wheel–ground friction coefficient along the wheel's rolling direction."""
    lateral_friction_ratio: Annotated[float, Field(strict=True, gt=0.0, le=1.0)] = 0.3
    """Friction across the wheel (along its axle) as a fraction of ``wheel_friction``."""

    @field_validator("max_speed")
    @classmethod
    def _speed_within_limit(cls, max_speed: float, info: ValidationInfo) -> float:
        speed = info.data.get("speed")
        if speed is not None and speed > max_speed:
            raise ValueError(f"must be at least the cruise speed ({speed})")
        return max_speed


class StationaryMotion(Section):
    type: Literal["stationary"]


class LineMotion(Section):
    type: Literal["line"]
    heading: Angle
    """Direction of travel [rad]."""
    speed: PositiveFloat
    """[m/s]"""


class CircleMotion(Section):
    type: Literal["circle"]
    center: Point
    """Centre [m]; the radius is the distance from it to the goal's start."""
    speed: PositiveFloat
    clockwise: StrictBool = False


class WeaveMotion(Section):
    type: Literal["sinusoid", "zigzag"]
    heading: Angle
    """Mean direction of travel [rad]."""
    speed: PositiveFloat
    """Speed along the mean direction [m/s]."""
    amplitude: PositiveFloat
    """Lateral amplitude [m]."""
    period: PositiveFloat
    """[s]"""


class RandomMotion(Section):
    type: Literal["random"]
    heading: Angle = 0.0
    """Initial heading [rad]."""
    speed: PositiveFloat
    min_turn_radius: PositiveFloat = 5.0
    """Smallest turning radius [m] (assumption A2: larger than the robot's)."""
    mean_segment: PositiveFloat = 4.0
    """Mean duration of one manoeuvre [s]."""


class WaypointsMotion(Section):
    type: Literal["waypoints"]
    points: Annotated[list[Point], Field(min_length=1)]
    """Points visited after the start [m]."""
    speed: PositiveFloat
    loop: StrictBool = False


Motion = Annotated[
    StationaryMotion | LineMotion | CircleMotion | WeaveMotion | RandomMotion | WaypointsMotion,
    Field(discriminator="type"),
]
MOTION_TYPES = ("stationary", "line", "circle", "sinusoid", "zigzag", "random", "waypoints")


class GoalConfig(Section):
    x: Finite = 20.0
    """Start position [m]."""
    y: Finite = 20.0
    radius: Annotated[float, Field(strict=True, gt=0.0, le=5.0)] = 0.25
    """Ball radius [m] (the model is scaled to it)."""
    color: tuple[UnitFloat, UnitFloat, UnitFloat] = (1.0, 0.0, 0.0)
    """RGB in [0, 1]."""
    motion: Motion = StationaryMotion(type="stationary")


class GuidanceConfig(Section):
    law: Literal["pn", "pn_rate"] = "pn"
    """``pn``: integrated form θR = Nσ + c (24) with a heading loop; ``pn_rate``: ωR = Nσ̇ (21)."""
    N: Annotated[float, Field(strict=True, ge=1.0, le=100.0)] = 3.0
    """Navigation constant (N = 1 is pure pursuit)."""
    c: Angle | None = None
    """Wanted c [rad]; reached by heading regulation (32) first. None: c = θR(t0) − Nσ(t0)."""
    heading_gain: PositiveFloat = 5.0
    """Heading-loop gain [1/s]."""
    regulation_tolerance: Annotated[float, Field(strict=True, gt=0.0, le=0.5)] = math.radians(0.2)
    """Heading regulation ends when |θR − (Nσ + c)| is below this [rad]."""
    through_point: Point | None = None
    """Choose N in advance, by (33), so that PN to a stationary goal passes this point [m]
    (the paper's special case of an obstacle on the LOS); replaces ``N``."""


class CameraConfig(Section):
    width: Annotated[int, Field(strict=True, ge=16, le=4096)] = 320
    """Image width [px]."""
    height: Annotated[int, Field(strict=True, ge=16, le=4096)] = 240
    """Image height [px]."""
    hfov: Annotated[float, Field(strict=True, gt=0.05, lt=3.0), BeforeValidator(_parse_angle)] = (
        math.radians(60.0)
    )
    """*Horizontal* field of view [rad]; the vertical one follows from the aspect ratio."""
    near: PositiveFloat = 0.05
    """Near clipping distance [m]."""
    far: PositiveFloat = 60.0
    """Far clipping distance [m]: nothing farther is seen."""
    rate_hz: Annotated[int, Field(strict=True, gt=0, le=1000)] = 15
    """Frame rate [Hz]; must divide world.control_hz."""
    renderer: Literal["tiny", "egl"] = "tiny"
    """``tiny``: PyBullet's CPU TinyRenderer; ``egl``: its EGL plugin (GPU), where available."""
    render_window: StrictBool = True
    """While tracking, render only the detection window around the predicted blob (see
    ``perception.detection_window``), and the whole image only when the goal is not found
    there. TinyRenderer's cost falls with the pixel count; the window's pixels are the whole
    image's. Needs ``perception.detection_window``."""
    pan_rate: PositiveFloat = 3.0
    """Fastest pan-joint rate [rad/s]."""
    initial_pan: Angle | Literal["goal"] = "goal"
    """Pan angle at the start [rad], or ``goal``: pointed at the goal, as a tracker is
    started with its target in view. Otherwise the robot searches for it first."""


class PerceptionConfig(Section):
    mode: Literal["oracle", "vision"] = "oracle"
    """``oracle``: σ, σ̇ and range from ground truth (assumption A4); ``vision``: the camera."""
    hue_tolerance: Annotated[float, Field(strict=True, gt=0.0, le=90.0)] = 10.0
    """Half-width of the accepted hue band around the goal's hue [OpenCV hue units, 0–180]."""
    min_saturation: Annotated[int, Field(strict=True, ge=0, le=255)] = 120
    """Least saturation of a goal pixel [0–255]."""
    min_value: Annotated[int, Field(strict=True, ge=0, le=255)] = 60
    """Least brightness of a goal pixel [0–255]."""
    min_area: Annotated[int, Field(strict=True, ge=1)] = 4
    """Smallest blob kept [px]."""
    los_noise: Annotated[float, Field(strict=True, gt=0.0)] = math.radians(0.1)
    """Standard deviation of one LOS measurement, for the filter [rad]."""
    los_accel_noise: Annotated[float, Field(strict=True, gt=0.0)] = 0.2
    """Process noise of the LOS filter: white LOS acceleration density [rad/s²/√Hz]."""
    detection_window: StrictBool = True
    """Look for the goal first in a window around its predicted pixel (4× its predicted
    radius each way, at least 24 px), and in the whole image only if it is not there."""
    search_after: Annotated[float, Field(strict=True, gt=0.0)] = 1.5
    """After this long without a detection the robot searches [s]."""
    lost_after: Annotated[float, Field(strict=True, gt=0.0)] = 30.0
    """After this long without a detection the run ends as ``lost`` [s]."""


class LidarConfig(Section):
    rays: Annotated[int, Field(strict=True, ge=8, le=20_000)] = 360
    """Rays per scan."""
    fov: Annotated[
        float, Field(strict=True, gt=0.0, le=2 * math.pi + 1e-9), BeforeValidator(_parse_angle)
    ] = 2 * math.pi
    """Angular field of the scan, centred on the robot's heading [rad]."""
    range: PositiveFloat = 8.0
    """Longest range, the paper's view range R_view [m]."""
    rate_hz: Annotated[int, Field(strict=True, gt=0, le=1000)] = 10
    """Scans per second [Hz]; must divide world.control_hz."""
    noise: NonNegativeFloat = 0.01
    """Standard deviation of the range noise [m]."""


class AvoidanceConfig(Section):
    enabled: StrictBool = True
    """Run the paper's obstacle-avoidance mode (40)–(43)."""
    activation_range: PositiveFloat = 4.0
    """The paper's R_act: an obstacle this close on a collision course starts avoidance [m]."""
    margin: NonNegativeFloat = 0.25
    """Added to the robot's radius when circles B_i are grown into C_i [m]."""
    deviation: Annotated[
        float, Field(strict=True, ge=0.0, lt=1.5), BeforeValidator(_parse_angle)
    ] = math.radians(5.0)
    """The paper's η: how far outside the tangent line the detour heads [rad]."""
    side: Literal["auto", "left", "right"] = "auto"
    """Detour side; ``auto`` takes the free side of the histogram, then the one nearer the goal."""
    n_left: Annotated[float, Field(strict=True, ge=1.0)] | None = None
    """N during a left detour; None: N/2 or 2N, whichever turns left."""
    n_right: Annotated[float, Field(strict=True, ge=1.0)] | None = None
    """N during a right detour; None: N/2 or 2N, whichever turns right."""
    heading_rate: PositiveFloat = 1.0
    """Fastest change of the heading command while avoiding [rad/s]."""
    resolution: Annotated[
        float, Field(strict=True, gt=0.0, le=0.2), BeforeValidator(_parse_angle)
    ] = math.radians(1.0)
    """Angular resolution of the polar histogram H(γ) [rad]."""


class ObstacleFieldConfig(Section):
    count: Annotated[int, Field(strict=True, ge=1, le=500)]
    """Obstacles to place."""
    x: Point
    """[min, max] of the obstacles' centres along x [m]."""
    y: Point
    """[min, max] along y [m]."""
    min_size: PositiveFloat = 0.3
    """Smallest radius (cylinders) or half-side (boxes) [m]."""
    max_size: PositiveFloat = 1.0
    """Largest [m]."""
    keep_clear: PositiveFloat = 3.0
    """No obstacle comes nearer than this to the robot's or the goal's start [m]."""
    spacing: NonNegativeFloat = 2.0
    """Least free gap between two obstacles [m]."""


class CylinderObstacle(Section):
    type: Literal["cylinder"]
    x: Finite
    y: Finite
    radius: PositiveFloat
    height: PositiveFloat = 1.0
    color: tuple[UnitFloat, UnitFloat, UnitFloat] = (0.45, 0.45, 0.5)
    """RGB in [0, 1]."""


class BoxObstacle(Section):
    type: Literal["box"]
    x: Finite
    y: Finite
    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat]
    """Edge lengths along x, y, z before the yaw [m]."""
    yaw: Angle = 0.0
    color: tuple[UnitFloat, UnitFloat, UnitFloat] = (0.5, 0.42, 0.38)
    """RGB in [0, 1]."""


Obstacle = Annotated[CylinderObstacle | BoxObstacle, Field(discriminator="type")]
OBSTACLE_TYPES = ("cylinder", "box")


class Variant(Section):
    label: str
    set: dict[str, object]
    """Overrides by dotted key, as with ``--set``."""


class ExperimentConfig(Section):
    title: str
    variants: Annotated[list[Variant], Field(min_length=1)]
    """The runs of the experiment; ``pbtrack paper`` runs each on top of this scenario."""


class Scenario(Section):
    @model_validator(mode="after")
    def _camera_rate_divides(self) -> Scenario:
        if self.world.control_hz % self.lidar.rate_hz:
            raise _KeyedError(
                "lidar.rate_hz",
                f"must divide world.control_hz ({self.world.control_hz}) "
                f"(got {self.lidar.rate_hz})",
            )
        if self.world.control_hz % self.camera.rate_hz:
            raise _KeyedError(
                "camera.rate_hz",
                f"must divide world.control_hz ({self.world.control_hz}) "
                f"(got {self.camera.rate_hz})",
            )
        if self.camera.render_window and not self.perception.detection_window:
            raise _KeyedError("camera.render_window", "needs perception.detection_window: true")
        return self

    name: str = ""
    description: str = ""
    seed: Annotated[int, Field(strict=True, ge=0, lt=2**63)] = 0
    world: WorldConfig = WorldConfig()
    robot: RobotConfig = RobotConfig()
    goal: GoalConfig = GoalConfig()
    guidance: GuidanceConfig = GuidanceConfig()
    perception: PerceptionConfig = PerceptionConfig()
    camera: CameraConfig = CameraConfig()
    obstacles: list[Obstacle] = []
    obstacle_field: ObstacleFieldConfig | None = None
    """A random field of obstacles drawn from the seed, added to ``obstacles``."""
    lidar: LidarConfig = LidarConfig()
    avoidance: AvoidanceConfig = AvoidanceConfig()
    experiment: ExperimentConfig | None = None
