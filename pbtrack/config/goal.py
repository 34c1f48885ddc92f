"""The ``goal`` section: its start, look and motion (pbtrack's own or a plug-in)."""

from __future__ import annotations

import itertools
import math
from typing import Annotated, Any, Literal

from pydantic import (
    ConfigDict,
    Discriminator,
    Field,
    StrictBool,
    Tag,
    WithJsonSchema,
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
