"""The scenario schema. SI units throughout: metres, seconds, radians.

Every model forbids unknown keys and is frozen once validated. Angles may be written as a
number of radians, as degrees (``"30deg"``), or as a multiple of π (``"pi/3"``, ``"-3*pi/4"``);
the resolved scenario stores radians.

Every number is finite and bounded by what can physically work (the ``MAX_*`` constants
below): a value outside is a mistake found when the scenario is loaded, not mid-run.
"""

from __future__ import annotations

import itertools
import math
import re
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    StrictBool,
    Tag,
    ValidationError,
    ValidationInfo,
    ValidatorFunctionWrapHandler,
    WithJsonSchema,
    field_validator,
    model_validator,
)

MAX_DURATION = 86_400.0
"""Longest duration of anything in a scenario [s] (a day)."""
MAX_TICKS = 2_000_000
"""Most control ticks in a run (one trajectory row each): ``duration × control_hz``."""
MAX_SPEED = 20.0
"""Fastest robot or goal [m/s]."""
MAX_ACCEL = 100.0
"""Largest acceleration limit [m/s²]."""
MAX_TURN_RATE = 100.0
"""Largest angular rate [rad/s] (and angular acceleration [rad/s²])."""
MAX_COORDINATE = 10_000.0
"""Farthest position from the origin along x or y [m]."""
MAX_LENGTH = 10_000.0
"""Longest length: ranges, radii, sizes [m]."""
MAX_ANGLE = 1_000.0
"""Largest angle magnitude [rad]."""
NAME_LENGTH = 100
"""Longest scenario name [characters]; it names the default output folder."""
TEXT_LENGTH = 10_000
"""Longest description or title [characters]."""
NAME_PATTERN = r"^[\w.+/ -]*$"
"""A scenario name: letters, digits, ``_ . + / -`` and spaces (no control characters)."""

_PI_FORM = re.compile(r"^\s*([-+]?\d*\.?\d*)\s*\*?\s*pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$")
ANGLE_PATTERN = (
    r"^\s*([-+]?\d*\.?\d*\s*\*?\s*pi\s*(/\s*\d+(\.\d*)?)?"
    r"|[-+]?\d+(\.\d*)?([eE][-+]?\d+)?\s*deg)\s*$"
)
"""The text forms of an angle, for the JSON Schema."""
_DEG_FORM = re.compile(r"^\s*([-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)\s*deg\s*$")


def _parse_angle(value: object) -> object:
    if not isinstance(value, str):
        return value
    if match := _DEG_FORM.match(value):
        return math.radians(float(match.group(1)))
    if match := _PI_FORM.match(value):
        text = match.group(1)
        try:
            factor = {"": 1.0, "+": 1.0, "-": -1.0}.get(text) or float(text)
        except ValueError:
            raise ValueError(_NOT_AN_ANGLE) from None
        divisor = float(match.group(2)) if match.group(2) else 1.0
        if divisor == 0.0:
            raise ValueError("not an angle: it divides by zero")
        return factor * math.pi / divisor
    raise ValueError(_NOT_AN_ANGLE)


_NOT_AN_ANGLE = "not an angle (write radians, '30deg' or 'pi/3')"


class KeyedError(ValueError):
    """A cross-section check's error, naming the dotted key it is about."""

    def __init__(self, key: str, problem: str) -> None:
        super().__init__(f"{key}: {problem}")
        self.key = key
        self.problem = problem


def angle(**bounds: float) -> object:
    """An angle type [rad] within ``bounds`` (pydantic's gt/ge/lt/le); accepts ``"30deg"``
    and ``"pi/3"`` forms too. The JSON Schema says so, for editors."""
    bounds = bounds or {"ge": -MAX_ANGLE, "le": MAX_ANGLE}
    names = {"gt": "exclusiveMinimum", "ge": "minimum", "lt": "exclusiveMaximum", "le": "maximum"}
    number = {"type": "number"} | {names[k]: v for k, v in bounds.items()}
    return Annotated[
        float,
        Field(strict=True, allow_inf_nan=False, **bounds),
        BeforeValidator(_parse_angle),
        WithJsonSchema({"anyOf": [number, {"type": "string", "pattern": ANGLE_PATTERN}]}),
    ]


def _real(**bounds: float) -> object:
    return Annotated[float, Field(strict=True, allow_inf_nan=False, **bounds)]


Angle = angle()
"""An angle [rad]; accepts ``"30deg"`` and ``"pi/3"`` forms too."""

# Numbers are strict: a quoted "3" or a bare `yes` is a wrong type, not a number.
PositiveFloat = _real(gt=0.0, le=MAX_LENGTH)
NonNegativeFloat = _real(ge=0.0, le=MAX_LENGTH)
Finite = _real(ge=-MAX_COORDINATE, le=MAX_COORDINATE)
UnitFloat = _real(ge=0.0, le=1.0)
Coordinate = Finite
"""A position along x or y [m]."""
Length = PositiveFloat
"""A positive length [m]."""
Duration = _real(gt=0.0, le=MAX_DURATION)
"""A positive time [s]."""
Speed = _real(gt=0.0, le=MAX_SPEED)
"""A positive speed [m/s]."""
TurnRate = _real(gt=0.0, le=MAX_TURN_RATE)
"""A positive angular rate [rad/s] or angular acceleration [rad/s²]."""
Point = tuple[Coordinate, Coordinate]
Color = tuple[UnitFloat, UnitFloat, UnitFloat]


class Section(BaseModel):
    """Base of every scenario section: unknown keys rejected, frozen once validated."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)


GROUND_COLOR = (0.55, 0.57, 0.52)
"""The ground's RGB as ``urdf/plane.urdf`` draws it."""
TINY_LIGHT_DIRECTION = (-50.0, 30.0, 100.0)
"""TinyRenderer's light when it is given none: toward (−50, 30, 100), 59.7° up."""


def _ordered(bounds: tuple[float, float]) -> tuple[float, float]:
    if bounds[0] > bounds[1]:
        raise ValueError("must be [min, max] with min ≤ max")
    return bounds


class LightingConfig(Section):
    """The renderer's one directional light. TinyRenderer shades a surface of colour c as
    ambient·c + (diffuse·max(0, n·l) + specular·max(0, r_z)²)·c·color, clipped at 255, with n
    the surface's normal, l the unit direction toward the light and r that direction
    mirrored about n; the defaults are TinyRenderer's own, so ``{}`` renders as no section."""

    direction: tuple[Finite, Finite, Finite] = TINY_LIGHT_DIRECTION
    """Toward the light, in the world frame (z up), any length but zero."""
    ambient: _real(ge=0.0, le=1.0) = 0.6
    """Share of a surface's colour that it shows unlit (facing away from the light)."""
    diffuse: _real(ge=0.0, le=1.0) = 0.35
    """Share added where the light falls square on, times the cosine of its incidence."""
    specular: _real(ge=0.0, le=1.0) = 0.05
    """Share added as a highlight, times r_z² (TinyRenderer's: it ignores where the camera
    is, and brightens every upward face under a high light)."""
    color: Color = (1.0, 1.0, 1.0)
    """RGB of the light; it tints the diffuse and specular terms, not the ambient one."""
    shadows: StrictBool = False
    """Cast shadows (TinyRenderer's shadow map, a second pass over every body per frame; see
    docs/user-guide.md for its cost and its limits)."""

    @field_validator("direction")
    @classmethod
    def _direction_not_zero(cls, direction: tuple[float, float, float]) -> tuple[float, ...]:
        if math.hypot(*direction) < 1e-6:
            raise ValueError("must not be zero: it points toward the light")
        return direction


class GroundConfig(Section):
    color: Color = GROUND_COLOR
    """RGB in [0, 1]; a texture multiplies it."""
    texture: Literal["none", "checker", "noise"] = "none"
    """``checker``: squares of two intensities (1 and 0.7 of ``color``); ``noise``: smooth
    seeded value noise (0.7–1 of ``color``); ``none``: plain."""
    scale: _real(ge=0.05, le=100.0) = 1.0
    """Size of one texture tile [m]: a checker square, or a noise cell."""


class DistractorsConfig(Section):
    """Upright cylinders of the goal's colour (or another), drawn from the seed: real
    obstacles that the robot can hit and the lidar sees."""

    count: Annotated[int, Field(strict=True, ge=1, le=100)]
    """Cylinders to place."""
    x: Point
    """[min, max] of their centres along x [m]."""
    y: Point
    """[min, max] along y [m]."""
    radius: tuple[_real(gt=0.0, le=5.0), _real(gt=0.0, le=5.0)] = (0.15, 0.35)
    """[min, max] of their radii [m]."""
    height: tuple[_real(gt=0.0, le=20.0), _real(gt=0.0, le=20.0)] = (0.5, 1.2)
    """[min, max] of their heights [m] (the lidar scans 0.38 m above the ground)."""
    color: Literal["goal"] | Color = "goal"
    """``goal``: the goal's colour (a same-hue distractor); or an RGB in [0, 1]."""
    keep_clear: Length = 3.0
    """No distractor comes nearer than this to the segment from the robot's start to the
    goal's (none stands on either start, or hides the goal at the start) [m]; none overlaps
    another obstacle."""

    @field_validator("x", "y", "radius", "height")
    @classmethod
    def _range_ordered(cls, bounds: tuple[float, float]) -> tuple[float, float]:
        return _ordered(bounds)

    @field_validator("color", mode="wrap")
    @classmethod
    def _color_named(cls, color: object, handler: ValidatorFunctionWrapHandler) -> object:
        try:
            return handler(color)
        except ValidationError:
            raise ValueError("must be 'goal' or an RGB [r, g, b], each in [0, 1]") from None


class WorldConfig(Section):
    physics_hz: Annotated[int, Field(strict=True, gt=0, le=10_000)] = 240
    """Physics step rate [Hz] (dynamic actuation)."""
    control_hz: Annotated[int, Field(strict=True, gt=0, le=1_000)] = 60
    """Control (guidance) rate [Hz]; must divide physics_hz."""
    duration: Duration = 120.0
    """Longest run [s]; the run ends as ``timeout`` there."""
    capture_radius: Length = 0.5
    """The goal counts as caught when the range falls to this [m]."""
    escape_range: Length = 200.0
    """The run ends as ``escaped`` when the range exceeds this [m]."""
    lighting: LightingConfig | None = None
    """The camera renderer's one directional light (its defaults are TinyRenderer's own);
    none: nothing is passed to the renderer."""
    ground: GroundConfig = GroundConfig()
    """The ground's colour and texture."""
    distractors: DistractorsConfig | None = None
    """Cylinders drawn from the seed (stream ``[seed, 9]``), of the goal's colour by default,
    added to the obstacles."""
    appearance: Literal["fixed", "randomize"] = "fixed"
    """``randomize``: every appearance key the scenario does not write (the light, the
    ground, obstacle colours, distractors) is drawn from the seed (stream ``[seed, 10]``) and
    written into the resolved scenario; see docs/user-guide.md for the ranges."""

    @field_validator("control_hz")
    @classmethod
    def _rates_divide(cls, control_hz: int, info: ValidationInfo) -> int:
        physics_hz = info.data.get("physics_hz")
        if physics_hz is not None and physics_hz % control_hz:
            raise ValueError(f"must divide physics_hz ({physics_hz})")
        return control_hz

    @model_validator(mode="after")
    def _ticks_bounded(self) -> WorldConfig:
        if self.duration * self.control_hz > MAX_TICKS:
            raise KeyedError(
                "world.duration",
                f"× control_hz ({self.control_hz}) must be ≤ {MAX_TICKS} control ticks "
                f"(got {self.duration!r} s)",
            )
        return self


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


class StationaryMotion(Section):
    type: Literal["stationary"]
    """The goal stays at its start."""


class LineMotion(Section):
    type: Literal["line"]
    """A straight line from the start."""
    heading: Angle
    """Direction of travel [rad]."""
    speed: Speed
    """[m/s]"""


class CircleMotion(Section):
    type: Literal["circle"]
    """A circle through the start."""
    center: Point
    """Centre [m]; the radius is the distance from it to the goal's start (not zero)."""
    speed: Speed
    """Speed along the circle [m/s]."""
    clockwise: StrictBool = False
    """Go round clockwise (counter-clockwise by default)."""


class WeaveMotion(Section):
    type: Literal["sinusoid", "zigzag"]
    """Weave sideways while advancing: smoothly (``sinusoid``) or in straight legs (``zigzag``)."""
    heading: Angle
    """Mean direction of travel [rad]."""
    speed: Speed
    """Speed along the mean direction [m/s]."""
    amplitude: Length
    """Lateral amplitude [m]."""
    period: Duration
    """[s]"""


class RandomMotion(Section):
    type: Literal["random"]
    """Arcs of random turn rate and duration, drawn from the seed."""
    heading: Angle = 0.0
    """Initial heading [rad]."""
    speed: Speed
    """[m/s]"""
    min_turn_radius: Length = 5.0
    """Smallest turning radius [m] (assumption A2: larger than the robot's)."""
    mean_segment: _real(ge=0.01, le=MAX_DURATION) = 4.0
    """Mean duration of one manoeuvre [s]."""


class WaypointsMotion(Section):
    type: Literal["waypoints"]
    """A polyline from the start through the points."""
    points: Annotated[list[Point], Field(min_length=1, max_length=10_000)]
    """Points visited after the start [m]; no point repeats the one before it."""
    speed: Speed
    """[m/s]"""
    loop: StrictBool = False
    """After the last point, go back to the start and round again."""


PLUGIN = Annotated[str, Field(pattern=r"^[A-Za-z_][\w.]*(:[\w.]+)?$", max_length=200)]
"""A plug-in: a name registered with ``pbtrack.register`` or by an installed package, or
``module:attribute`` naming a factory (checked when the scenario is resolved)."""
PLUGIN_TAG = "module:attribute"
"""The tag of a user's section in a tagged union."""


_USER_MOTION_JSON = {
    "type": "string",
    "maxLength": 200,
    "pattern": r"^(?!(stationary|line|circle|sinusoid|zigzag|random|waypoints)$)"
    r"[A-Za-z_][\w.]*(:[\w.]+)?$",
}
"""A user's motion type for the JSON Schema: any plug-in name but pbtrack's own motions'."""


class UserMotion(Section):
    """A user's goal motion; its other keys are the factory's keyword arguments."""

    model_config = ConfigDict(extra="allow")
    type: Annotated[PLUGIN, WithJsonSchema(_USER_MOTION_JSON)]
    """A motion registered by name (``pbtrack.register("motion", name, factory)`` or an
    installed package's ``pbtrack.motions`` entry point) or ``module:attribute`` naming a
    factory, called as ``factory(start=(x, y), rng=rng,
    **other_keys)`` with the goal's start [m] and the episode's seeded
    ``numpy.random.Generator``; what it returns has ``state(t) -> (x, y, heading, speed)``
    (SI units; see docs/user-guide.md)."""

    @property
    def options(self) -> dict[str, Any]:
        """The factory's keyword arguments: the section's keys other than ``type``."""
        return dict(self.model_extra or {})


def _motion_tag(value: object) -> str | None:
    """The member of :data:`Motion` that ``value`` is: its ``type``, or a user's."""
    kind = value.get("type") if isinstance(value, dict) else getattr(value, "type", None)
    if kind is None:
        return None
    if not isinstance(kind, str):
        return repr(kind)  # an unknown type
    if ":" in kind or kind not in MOTION_TYPES:  # a user's, or unknown: resolving says which
        return PLUGIN_TAG
    return "sinusoid" if kind == "zigzag" else kind


Motion = Annotated[
    Annotated[StationaryMotion, Tag("stationary")]
    | Annotated[LineMotion, Tag("line")]
    | Annotated[CircleMotion, Tag("circle")]
    | Annotated[WeaveMotion, Tag("sinusoid")]
    | Annotated[RandomMotion, Tag("random")]
    | Annotated[WaypointsMotion, Tag("waypoints")]
    | Annotated[UserMotion, Tag(PLUGIN_TAG)],
    Discriminator(_motion_tag),
]
MOTION_TYPES = ("stationary", "line", "circle", "sinusoid", "zigzag", "random", "waypoints")


class GoalConfig(Section):
    x: Coordinate = 20.0
    """Start position along x [m]."""
    y: Coordinate = 20.0
    """Start position along y [m]."""
    radius: _real(gt=0.0, le=5.0) = 0.25
    """Ball radius [m] (the model is scaled to it)."""
    color: Color = (1.0, 0.0, 0.0)
    """RGB in [0, 1]."""
    motion: Motion = StationaryMotion(type="stationary")
    """How the goal moves; ``type`` picks the motion and its keys."""

    @model_validator(mode="after")
    def _motion_fits_start(self) -> GoalConfig:
        motion = self.motion
        start = (self.x, self.y)
        if isinstance(motion, CircleMotion):
            if math.dist(start, motion.center) < 1e-6:
                raise KeyedError(
                    "goal.motion.center",
                    f"is the goal's start ({self.x}, {self.y}): the circle has no radius",
                )
        elif isinstance(motion, WaypointsMotion):
            route = [start, *motion.points] + ([start] if motion.loop else [])
            for index, (a, b) in enumerate(itertools.pairwise(route)):
                if math.dist(a, b) < 1e-9:
                    where = "the goal's start" if index == 0 else f"point {index - 1}"
                    if index == len(motion.points):
                        raise KeyedError(
                            "goal.motion.loop",
                            "the last point is the goal's start: the loop closes itself "
                            "(drop the last point)",
                        )
                    raise KeyedError(
                        f"goal.motion.points.{index}",
                        f"repeats {where} {list(a)} (a leg of length 0)",
                    )
        return self


PURSUIT_LAWS = ("pure_pursuit", "deviated_pursuit")
"""Laws that steer with N = 1 and a fixed c: the heading follows the LOS (plus a lead)."""


LAWS = ("pn", "pn_rate", "apn", "pure_pursuit", "deviated_pursuit")
"""The built-in guidance laws."""


class GuidanceConfig(Section):
    law: Literal["pn", "pn_rate", "apn", "pure_pursuit", "deviated_pursuit"] | PLUGIN = "pn"
    """``pn``: integrated form θR = Nσ + c (24) with a heading loop; ``pn_rate``: ωR = Nσ̇
    (21); ``apn``: augmented PN, ωR = Nσ̇ + (N/2) a⊥/vR with a⊥ the goal's estimated
    acceleration across the LOS; ``pure_pursuit``: θR = σ (N = 1, c = 0);
    ``deviated_pursuit``: θR = σ + δ (N = 1, c = ``lead``), both with the heading loop; or a
    user's law: a registered name (``pbtrack.register("law", ...)``, a ``pbtrack.laws``
    entry point) or ``module:attribute`` (see ``law_options`` and docs/user-guide.md)."""
    law_options: dict[str, Any] = {}
    """Keyword arguments of a user's law factory."""
    N: _real(ge=1.0, le=100.0) = 3.0
    """Navigation constant (N = 1 is pure pursuit)."""
    c: Angle | None = None
    """Wanted c [rad]; reached by heading regulation (32) first. None: c = θR(t0) − Nσ(t0)."""
    heading_gain: _real(gt=0.0, le=1000.0) = 5.0
    """Heading-loop gain [1/s]."""
    regulation_tolerance: _real(gt=0.0, le=0.5) = math.radians(0.2)
    """Heading regulation ends when |θR − (Nσ + c)| is below this [rad], or when it has
    stopped shrinking for 0.5 s within ten times this (a steady error, e.g. a gyro's bias)."""
    through_point: Point | None = None
    """Choose N in advance, by (33), so that PN to a stationary goal passes this point [m]
    (the paper's special case of an obstacle on the LOS); replaces ``N``."""
    lead: angle(gt=-math.pi / 2, lt=math.pi / 2) = 0.0
    """The lead angle δ of ``deviated_pursuit`` [rad]: the heading is σ + δ. Against a goal
    on a straight line, δ = asin(vG sin(θG − σ) / vR) is the collision course."""

    @field_validator("law", mode="wrap")
    @classmethod
    def _law_named(cls, law: object, handler: ValidatorFunctionWrapHandler) -> object:
        try:
            return handler(law)
        except ValidationError:
            raise ValueError(
                f"unknown law: one of {', '.join(map(repr, LAWS))}, or "
                "'module:attribute' naming your factory"
            ) from None

    @model_validator(mode="before")
    @classmethod
    def _pursuit_defaults(cls, data: object) -> object:
        """A pursuit law's N is 1 and its c 0 (or the lead), unless written otherwise."""
        if isinstance(data, dict) and data.get("law") in PURSUIT_LAWS:
            data = {"N": 1.0, **data}
            lead = data.get("lead", 0.0) if data["law"] == "deviated_pursuit" else 0.0
            data.setdefault("c", lead)
        return data

    @model_validator(mode="after")
    def _law_keys(self) -> GuidanceConfig:
        if self.law in PURSUIT_LAWS:
            lead = self.lead if self.law == "deviated_pursuit" else 0.0
            wanted = {"N": (self.N, 1.0), "c": (self.c, lead)}
            for key, (value, fixed) in wanted.items():
                if value != fixed:
                    raise KeyedError(
                        f"guidance.{key}",
                        f"must be {fixed!r} under law {self.law!r}, which steers with N = 1 "
                        f"and c = {'lead' if self.law == 'deviated_pursuit' else '0'}; leave "
                        f"it out (got {value!r})",
                    )
            if self.through_point is not None:
                raise KeyedError("guidance.through_point", f"is for PN, not {self.law!r}")
        elif self.lead != 0.0:
            raise KeyedError(
                "guidance.lead", f"is for law 'deviated_pursuit' (law is {self.law!r})"
            )
        if self.law in LAWS and self.law_options:
            raise KeyedError("guidance.law_options", f"are for a user's law, not {self.law!r}")
        return self


class CameraNoise(Section):
    shot: _real(ge=0.0, le=1.0) = 0.0
    """Shot noise: σ at full intensity, in linear intensity (σ² grows with the signal)."""
    read: _real(ge=0.0, le=1.0) = 0.0
    """Read noise: σ at every intensity, in linear intensity."""


MOUNT_TILT = 0.2617994
"""The camera's pitch down on its mount [rad] (15°, urdf/husky.urdf's ``camera_joint``): the
tilt of a fixed head, and where a pan-tilt head's tilt is measured from."""

REALISTIC_CAMERA: dict[str, Any] = {
    "noise": {"shot": 0.02, "read": 0.005},
    "jpeg_quality": 85,
    "distortion": [-0.1, 0.02, 0.0, 0.0, 0.0],
    "latency": 0.06,
    "jitter": 0.01,
    "drop_rate": 0.02,
    "depth_noise": 0.0015,
    "exposure": 0.01,
}
"""``camera.preset: realistic``: a small USB or RGB-D camera on a robot. Sensor noise of a
small CMOS sensor, a JPEG stream at 85, a mild wide-angle barrel, 60 ms from exposure to
the tracker with 10 ms of jitter, 2 % of frames lost, depth σ = 1.5 mm · d² [m] (6 mm at
2 m, 2.4 cm at 4 m, as a structured-light sensor), and a 10 ms exposure (motion blur)."""


class CameraConfig(Section):
    preset: Literal["ideal", "realistic"] = "ideal"
    """``realistic`` sets every defect key not written to :data:`REALISTIC_CAMERA`'s value
    (see docs/user-guide.md); ``ideal`` leaves them at their defaults (none)."""
    width: Annotated[int, Field(strict=True, ge=16, le=4096)] = 320
    """Image width [px]."""
    height: Annotated[int, Field(strict=True, ge=16, le=4096)] = 240
    """Image height [px]."""
    hfov: angle(gt=0.05, lt=3.0) = math.radians(60.0)
    """*Horizontal* field of view [rad]; the vertical one follows from the aspect ratio."""
    near: Length = 0.05
    """Near clipping distance [m]; less than ``far``."""
    far: Length = 60.0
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
    pan_rate: TurnRate = 3.0
    """Fastest pan-joint rate [rad/s]."""
    tilt_rate: _real(ge=0.0, le=MAX_TURN_RATE) = 0.0
    """Fastest tilt rate of the pan-tilt head [rad/s]; the tracker tilts the camera to keep
    the goal centred vertically. 0: the tilt is fixed at the mount's 15° down."""
    tilt_limits: Annotated[
        tuple[angle(ge=-1.5, le=1.5), angle(ge=-1.5, le=1.5)], Field(strict=False)
    ] = (-0.35, 0.8)
    """The tilt head's range as pitch down [rad], (highest, lowest): −20° to 46°; it holds
    the mount's 15°."""
    exposure: _real(ge=0.0, le=0.1) = 0.0
    """Exposure time [s]: each frame integrates the scene over the exposure, centred on the
    frame's time (motion blur from the camera's own motion and the goal's). 0: instantaneous."""
    latency: _real(ge=0.0, le=2.0) = 0.0
    """Time from a frame's capture to its delivery to the tracker [s], rounded to control
    ticks; the tracker fuses it at its capture time (``perception.latency_compensation``)."""
    jitter: _real(ge=0.0, le=1.0) = 0.0
    """Extra delivery delay, uniform in [0, jitter] per frame [s], seeded; a frame that
    arrives after a later one is dropped."""
    drop_rate: _real(ge=0.0, lt=1.0) = 0.0
    """Share of frames that never arrive, drawn per frame from the seed."""
    distortion: (
        Annotated[tuple[Finite, Finite, Finite, Finite, Finite], Field(strict=False)] | None
    ) = None
    """Lens distortion, OpenCV's (k1, k2, p1, p2, k3), applied to the image; the tracker
    undistorts with it (its calibration). None: an ideal pinhole."""
    gain: _real(gt=0.0, le=100.0) = 1.0
    """Exposure times gain: scales the linear intensity before the noise (saturating at 1)."""
    auto_exposure: StrictBool = False
    """Adjust the gain frame by frame (on top of ``gain``) so that the middle of the image
    (its central half each way, below a white sky) reads mid-grey (0.18 linear): metered on
    each whole image rendered, applied from the next frame, at most ×2 or ÷2 a frame and
    within 1/16–16."""
    jpeg_quality: Annotated[int, Field(strict=True, ge=1, le=100)] | None = None
    """JPEG-compress each image at this quality (1–100), as a compressed stream; None: raw."""
    depth_noise: _real(ge=0.0, le=1.0) = 0.0
    """Depth noise of an RGB-D camera: σ = depth_noise · d² [1/m] (structured light), seeded
    per frame."""
    noise: CameraNoise | None = None
    """The image sensor's noise, in linear intensity [0, 1], seeded per frame from ``seed``;
    none by default (an ideal image). E.g. ``{shot: 0.02, read: 0.005}``."""
    initial_pan: Angle | Literal["goal"] = "goal"
    """Pan angle at the start [rad], or ``goal``: pointed at the goal, as a tracker is
    started with its target in view. Otherwise the robot searches for it first."""

    @model_validator(mode="before")
    @classmethod
    def _preset(cls, data: object) -> object:
        if isinstance(data, dict) and data.get("preset") == "realistic":
            return {**REALISTIC_CAMERA, **data}
        return data

    @model_validator(mode="after")
    def _exposure_within_a_frame(self) -> CameraConfig:
        if self.exposure > 1.0 / self.rate_hz:
            raise KeyedError(
                "camera.exposure",
                f"{self.exposure:g} s is longer than a frame at camera.rate_hz {self.rate_hz} "
                f"({1.0 / self.rate_hz:.4g} s)",
            )
        return self

    @model_validator(mode="after")
    def _tilt_range_holds_the_mount(self) -> CameraConfig:
        low, high = self.tilt_limits
        if not low < MOUNT_TILT < high:
            raise KeyedError(
                "camera.tilt_limits",
                f"must be (highest, lowest) pitch down around the mount's {MOUNT_TILT:.4g} rad "
                f"(15°), got ({low:.4g}, {high:.4g})",
            )
        return self

    @model_validator(mode="after")
    def _lens_does_not_fold(self) -> CameraConfig:
        """The radial map r ↦ r(1 + k1 r² + k2 r⁴ + k3 r⁶) must grow over the whole view, or
        the image folds onto itself and nothing can undo it."""
        if self.distortion is None:
            return self
        k1, k2, _, _, k3 = self.distortion
        across = math.tan(0.5 * self.hfov)
        corner = across * math.hypot(1.0, self.height / self.width)
        for step in range(1, 201):
            r2 = (corner * step / 200) ** 2
            if 1.0 + 3.0 * k1 * r2 + 5.0 * k2 * r2**2 + 7.0 * k3 * r2**3 <= 0.0:
                raise KeyedError(
                    "camera.distortion",
                    f"folds the image: the radial map stops growing at {math.sqrt(r2):.3g} "
                    f"of the focal length, inside the view's corner at {corner:.3g}",
                )
        return self


class PerceptionConfig(Section):
    mode: Literal["oracle", "vision"] = "oracle"
    """``oracle``: σ, σ̇ and range from ground truth (assumption A4); ``vision``: the camera."""
    detector: Annotated[str, Field(min_length=1, max_length=200)] = "hsv_blob"
    """The goal detector of ``vision``: ``hsv_blob`` (pbtrack's own), a registered name
    (``pbtrack.register("detector", ...)``, a ``pbtrack.detectors`` entry point), or
    ``module:attribute`` naming a factory that ``detector_options`` are passed to; see
    docs/user-guide.md."""
    detector_options: dict[str, Any] = {}
    """Keyword arguments of the detector's factory (``hsv_blob`` takes its own from this
    section and the goal's colour)."""

    hue_tolerance: _real(gt=0.0, le=90.0) = 10.0
    """Half-width of the accepted hue band around the goal's hue [OpenCV hue units, 0–180]."""
    min_saturation: Annotated[int, Field(strict=True, ge=0, le=255)] = 120
    """Least saturation of a goal pixel [0–255]."""
    min_value: Annotated[int, Field(strict=True, ge=0, le=255)] = 60
    """Least brightness of a goal pixel [0–255]."""
    min_area: Annotated[int, Field(strict=True, ge=1)] = 4
    """Smallest blob kept [px]; at most the image's pixel count."""
    los_noise: _real(gt=0.0, le=math.pi) = math.radians(0.1)
    """Standard deviation of one LOS measurement, for the filter [rad]."""
    los_accel_noise: _real(gt=0.0, le=1000.0) = 0.2
    """Process noise of the LOS filter: white LOS acceleration density [rad/s²/√Hz]."""
    range: Literal["depth", "size"] = "depth"
    """Where the range comes from: ``depth``, the camera's depth image (RGB-D); ``size``,
    the blob's apparent size against the goal's known radius (monocular: no depth is read,
    detectors get None)."""
    depth_from: Literal["blob", "interior"] = "blob"
    """Which of the blob's pixels give its nearest depth: ``blob``, all of them; ``interior``,
    those off its rim (the rim's anti-aliased pixels can show the ground in front of the
    ball, which biased the range short by up to 0.26 m within 1.5 m of the goal)."""
    consistency_gate: StrictBool = False
    """Take only blobs that could be the goal's ball: not elongated, not filling their box
    (a disc fills π/4 of it), of the size a ball of its radius has at the blob's depth (the
    range estimate when monocular), and at a range the range filter admits; on a first
    sighting or a reacquisition, prefer the blob nearest where the goal should be."""
    undistort: StrictBool = True
    """Undo the lens with ``camera.distortion`` (a calibrated camera); false: take the
    pixels as a pinhole's (an uncalibrated lens)."""
    latency_compensation: StrictBool = True
    """Fuse each frame's measurement at its capture time (the filter rewound and brought
    forward again); false: as if it were taken when it arrives."""
    detection_window: StrictBool = True
    """Look for the goal first in a window around its predicted pixel (4× its predicted
    radius each way, at least 24 px), and in the whole image only if it is not there."""
    search_after: Duration = 1.5
    """After this long without a detection the robot searches [s]."""
    lost_after: Duration = 30.0
    """After this long without a detection the run ends as ``lost`` [s]."""


class LidarConfig(Section):
    rays: Annotated[int, Field(strict=True, ge=8, le=20_000)] = 360
    """Rays per scan."""
    fov: angle(gt=0.0, le=2 * math.pi + 1e-9) = 2 * math.pi
    """Angular field of the scan, centred on the robot's heading [rad]."""
    range: Length = 8.0
    """Longest range, the paper's view range R_view [m]."""
    rate_hz: Annotated[int, Field(strict=True, gt=0, le=1000)] = 10
    """Scans per second [Hz]; must divide world.control_hz."""
    noise: NonNegativeFloat = 0.01
    """Standard deviation of the range noise [m]."""


class AvoidanceConfig(Section):
    enabled: StrictBool = True
    """Run the paper's obstacle-avoidance mode (40)–(43)."""
    governor: StrictBool = True
    """Hold back, in every mode, the parts of the twist that would close on an obstacle (the
    safety governor); off, a guidance law's own collisions show."""
    activation_range: Length = 4.0
    """The paper's R_act: an obstacle this close on a collision course starts avoidance [m]."""
    margin: NonNegativeFloat = 0.25
    """Added to the robot's radius when circles B_i are grown into C_i [m]."""
    deviation: angle(ge=0.0, lt=1.5) = math.radians(5.0)
    """The paper's η: how far outside the tangent line the detour heads [rad]."""
    side: Literal["auto", "left", "right"] = "auto"
    """Detour side; ``auto`` takes the free side of the histogram, then the one nearer the goal."""
    n_left: _real(ge=1.0, le=100.0) | None = None
    """N during a left detour; None: N/2 or 2N, whichever turns left."""
    n_right: _real(ge=1.0, le=100.0) | None = None
    """N during a right detour; None: N/2 or 2N, whichever turns right."""
    heading_rate: TurnRate = 1.0
    """Fastest change of the heading command while avoiding [rad/s]."""
    resolution: angle(gt=0.0, le=0.2) = math.radians(1.0)
    """Angular resolution of the polar histogram H(γ) [rad]."""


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
    """Centre [m]."""
    y: Coordinate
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
    """Centre [m]."""
    y: Coordinate
    size: tuple[_real(gt=0.0, le=200.0), _real(gt=0.0, le=200.0), _real(gt=0.0, le=200.0)]
    """Edge lengths along x, y, z before the yaw [m]."""
    yaw: Angle = 0.0
    """Rotation about the vertical [rad]."""
    color: Color = (0.5, 0.42, 0.38)
    """RGB in [0, 1]."""


Obstacle = Annotated[CylinderObstacle | BoxObstacle, Field(discriminator="type")]


class Variant(Section):
    label: Annotated[
        str, Field(min_length=1, max_length=NAME_LENGTH, pattern=r"^[^\x00-\x1f\x7f]*$")
    ]
    """Names the run in reports and its folder (labels differ within an experiment)."""
    set: dict[str, object]
    """Overrides by dotted key, as with ``--set``; checked against the scenario when it is
    loaded."""


class ExperimentConfig(Section):
    title: Annotated[str, Field(max_length=TEXT_LENGTH)]
    """The experiment's heading in ``paper.md``."""
    variants: Annotated[list[Variant], Field(min_length=1, max_length=200)]
    """The runs of the experiment; ``pbtrack paper`` runs each on top of this scenario."""

    @field_validator("variants")
    @classmethod
    def _labels_differ(cls, variants: list[Variant]) -> list[Variant]:
        labels = [variant.label for variant in variants]
        repeated = sorted({label for label in labels if labels.count(label) > 1})
        if repeated:
            raise ValueError(f"labels must differ (repeated: {repeated})")
        return variants


def footprint_radius(obstacle: CylinderObstacle | BoxObstacle) -> float:
    """Radius of the circle about an obstacle's centre that holds its footprint [m]."""
    if isinstance(obstacle, CylinderObstacle):
        return obstacle.radius
    return math.hypot(obstacle.size[0], obstacle.size[1]) / 2


def _inside(obstacle: CylinderObstacle | BoxObstacle, x: float, y: float) -> bool:
    """Whether the point (x, y) [m] is inside the obstacle's footprint."""
    dx, dy = x - obstacle.x, y - obstacle.y
    if isinstance(obstacle, CylinderObstacle):
        return math.hypot(dx, dy) < obstacle.radius
    cos, sin = math.cos(obstacle.yaw), math.sin(obstacle.yaw)
    along, across = cos * dx + sin * dy, -sin * dx + cos * dy
    return abs(along) < obstacle.size[0] / 2 and abs(across) < obstacle.size[1] / 2


class Scenario(Section):
    @property
    def draws_obstacles(self) -> bool:
        """Some of its obstacles are drawn from the seed: a random field, distractors."""
        return self.obstacle_field is not None or self.world.distractors is not None

    @property
    def has_obstacles(self) -> bool:
        """Its episodes hold obstacles: listed ones or drawn ones."""
        return bool(self.obstacles) or self.draws_obstacles

    @model_validator(mode="after")
    def _camera_rate_divides(self) -> Scenario:
        if self.world.control_hz % self.lidar.rate_hz:
            raise KeyedError(
                "lidar.rate_hz",
                f"must divide world.control_hz ({self.world.control_hz}) "
                f"(got {self.lidar.rate_hz})",
            )
        if self.world.control_hz % self.camera.rate_hz:
            raise KeyedError(
                "camera.rate_hz",
                f"must divide world.control_hz ({self.world.control_hz}) "
                f"(got {self.camera.rate_hz})",
            )
        if self.camera.render_window and not self.perception.detection_window:
            raise KeyedError("camera.render_window", "needs perception.detection_window: true")
        if self.camera.near >= self.camera.far:
            raise KeyedError(
                "camera.near",
                f"must be less than camera.far ({self.camera.far}) (got {self.camera.near})",
            )
        pixels = self.camera.width * self.camera.height
        if self.perception.min_area > pixels:
            raise KeyedError(
                "perception.min_area",
                f"must be ≤ the image's {pixels} pixels (camera.width × camera.height) "
                f"(got {self.perception.min_area})",
            )
        self._starts_clear()
        return self

    def _starts_clear(self) -> None:
        """Neither the robot nor the goal may start inside a fixed obstacle."""
        starts = {"robot": (self.robot.x, self.robot.y), "goal": (self.goal.x, self.goal.y)}
        for index, obstacle in enumerate(self.obstacles):
            for who, (x, y) in starts.items():
                if _inside(obstacle, x, y):
                    raise KeyedError(
                        f"obstacles.{index}",
                        f"contains the {who}'s start ({x}, {y}); move one of them",
                    )

    name: Annotated[str, Field(max_length=NAME_LENGTH, pattern=NAME_PATTERN)] = ""
    """Names the run and its default output folder: letters, digits, ``_ . + / -`` and
    spaces, at most 100 characters."""
    description: Annotated[str, Field(max_length=TEXT_LENGTH)] = ""
    """One line (or a paragraph) on what the scenario shows; `pbtrack scenarios` lists it."""
    seed: Annotated[int, Field(strict=True, ge=0, lt=2**63)] = 0
    """Seeds every random draw of the run (goal manoeuvres, obstacle field, noise)."""
    world: WorldConfig = WorldConfig()
    robot: RobotConfig = RobotConfig()
    goal: GoalConfig = GoalConfig()
    guidance: GuidanceConfig = GuidanceConfig()
    perception: PerceptionConfig = PerceptionConfig()
    camera: CameraConfig = CameraConfig()
    obstacles: Annotated[list[Obstacle], Field(max_length=1000)] = []
    """Fixed obstacles; ``type`` picks ``cylinder`` or ``box``."""
    obstacle_field: ObstacleFieldConfig | None = None
    """A random field of obstacles drawn from the seed, added to ``obstacles``."""
    lidar: LidarConfig = LidarConfig()
    avoidance: AvoidanceConfig = AvoidanceConfig()
    experiment: ExperimentConfig | None = None
    """Variants of this scenario that ``pbtrack paper`` runs (and suites may use as levels)."""
