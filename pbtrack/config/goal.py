"""The ``goal`` section: its start, look and motion (pbtrack's own or a plug-in)."""

from __future__ import annotations

import itertools
import math
from typing import Annotated, Any, Literal, Union

from pydantic import (
    ConfigDict,
    Discriminator,
    Field,
    StrictBool,
    Tag,
    WithJsonSchema,
    field_validator,
    model_validator,
)

from pbtrack.config.primitives import (
    MAX_DURATION,
    Angle,
    Color,
    Coordinate,
    Duration,
    KeyedError,
    Length,
    Point,
    Section,
    Speed,
    _real,
)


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
    "pattern": r"^(?!(stationary|line|circle|sinusoid|zigzag|random|waypoints|flee|"
    r"flee_when_close|jink|hide)$)"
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


_TURN_RATE = _real(gt=0.0, le=100.0)


class FleeMotion(Section):
    type: Literal["flee"]
    """Straight away from the robot (it reacts to the robot's position)."""
    speed: Speed
    """[m/s]"""
    max_turn_rate: _TURN_RATE = 2.0
    """Fastest turn [rad/s]."""
    heading: Angle | None = None
    """Initial heading [rad]; none: away from the robot."""


class JinkMotion(Section):
    type: Literal["jink"]
    """Straight on, turning hard across the line of sight (to a side drawn from the seed)
    for ``duration`` each time the robot closes within ``distance``."""
    speed: Speed
    """[m/s]"""
    distance: Length = 4.0
    """The robot this near [m] sets off a jink."""
    duration: Duration = 1.5
    """How long a jink lasts [s]; the next comes no sooner than as long again."""
    max_turn_rate: _TURN_RATE = 3.0
    """Fastest turn [rad/s]."""
    heading: Angle | None = None
    """Heading [rad] until the first jink; none: away from the robot."""


class HideMotion(Section):
    type: Literal["hide"]
    """To the point behind the obstacle nearest it, as the robot sees it, round the obstacle;
    hidden there for ``hold``, then on to the obstacle nearest it after that one; away from
    the robot where there is none."""
    speed: Speed
    """[m/s]"""
    margin: Length = 0.8
    """How far beyond the obstacle's edge it hides [m]."""
    hold: Duration = 6.0
    """How long it stays behind one obstacle [s]."""
    max_turn_rate: _TURN_RATE = 3.0
    """Fastest turn [rad/s]."""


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


_PATHS = (
    Annotated[StationaryMotion, Tag("stationary")],
    Annotated[LineMotion, Tag("line")],
    Annotated[CircleMotion, Tag("circle")],
    Annotated[WeaveMotion, Tag("sinusoid")],
    Annotated[RandomMotion, Tag("random")],
    Annotated[WaypointsMotion, Tag("waypoints")],
)
_USERS = Annotated[UserMotion, Tag(PLUGIN_TAG)]
PathMotion = Annotated[Union[(*_PATHS, _USERS)], Discriminator(_motion_tag)]
"""A motion of pbtrack's own that follows a path fixed in advance, or a user's."""


class FleeWhenCloseMotion(Section):
    type: Literal["flee_when_close"]
    """``base`` until the robot first comes within ``distance``, then straight away from it."""
    base: PathMotion
    """The motion until then: any motion of a fixed path (``type`` and its keys)."""
    distance: Length = 5.0
    """The robot this near [m] sets it fleeing."""
    speed: Speed
    """Its speed once fleeing [m/s]."""
    max_turn_rate: _TURN_RATE = 2.0
    """Fastest turn [rad/s]."""

    @field_validator("base", mode="before")
    @classmethod
    def _base_has_a_path(cls, base: object) -> object:
        kind = base.get("type") if isinstance(base, dict) else None
        if kind in REACTIVE_TYPES:
            raise ValueError(f"must follow a fixed path ({', '.join(PATH_TYPES)}), not {kind}")
        return base


Motion = Annotated[
    Union[  # the fixed paths, the reactive motions, a user's
        (
            *_PATHS,
            Annotated[FleeMotion, Tag("flee")],
            Annotated[FleeWhenCloseMotion, Tag("flee_when_close")],
            Annotated[JinkMotion, Tag("jink")],
            Annotated[HideMotion, Tag("hide")],
            _USERS,
        )
    ],
    Discriminator(_motion_tag),
]
PATH_TYPES = ("stationary", "line", "circle", "sinusoid", "zigzag", "random", "waypoints")
REACTIVE_TYPES = ("flee", "flee_when_close", "jink", "hide")
"""pbtrack's own motions that react to the robot."""
MOTION_TYPES = PATH_TYPES + REACTIVE_TYPES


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
