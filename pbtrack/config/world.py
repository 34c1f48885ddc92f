"""The ``world`` section: rates, duration, ends, the light, the ground, distractors and
decoys."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import (
    Field,
    StrictBool,
    TypeAdapter,
    ValidationError,
    ValidationInfo,
    ValidatorFunctionWrapHandler,
    field_validator,
    model_validator,
)

from pbtrack.config.goal import MOTION_TYPES, Motion
from pbtrack.config.primitives import (
    MAX_TICKS,
    Angle,
    Color,
    Duration,
    Finite,
    KeyedError,
    Length,
    Point,
    Section,
    _ordered,
    _real,
)

GROUND_COLOR = (0.55, 0.57, 0.52)
"""The ground's RGB as ``urdf/plane.urdf`` draws it."""
TINY_LIGHT_DIRECTION = (-50.0, 30.0, 100.0)
"""TinyRenderer's light when it is given none: toward (−50, 30, 100), 59.7° up."""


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


def _goal_or_rgb(color: object, handler: ValidatorFunctionWrapHandler) -> object:
    """A look-alike's ``color``: ``goal`` or an RGB, said as one problem."""
    try:
        return handler(color)
    except ValidationError:
        raise ValueError("must be 'goal' or an RGB [r, g, b], each in [0, 1]") from None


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

    _range_ordered = field_validator("x", "y", "radius", "height")(_ordered)
    _color_named = field_validator("color", mode="wrap")(_goal_or_rgb)


DEFAULT_DECOY_MOTION = {"type": "random", "speed": 0.5}
"""A decoy's motion when none is written: the goal's random manoeuvres at 0.5 m/s."""
_MOTION = TypeAdapter(Motion)
_HEADED = ("line", "sinusoid", "zigzag", "random")
"""Motions that start along a heading (drawn for each decoy unless written)."""


class DecoysConfig(Section):
    """Moving look-alikes: balls of the goal's colour and size (by default), each starting
    at a point drawn from the seed and moving by ``motion`` (its random draws its own). They
    are solid, seen by the lidar, to be avoided, and never caught; a detection on one is a
    wrong target."""

    count: Annotated[int, Field(strict=True, ge=1, le=20)]
    """Decoys to place."""
    x: Point
    """[min, max] of their starts along x [m] (from ``around``)."""
    y: Point
    """[min, max] along y [m] (from ``around``)."""
    around: Literal["origin", "goal"] = "origin"
    """Where ``x`` and ``y`` are measured from: the world's origin, or the goal's start (a
    look-alike beside the goal from t = 0)."""
    motion: Motion = _MOTION.validate_python(DEFAULT_DECOY_MOTION)
    """How each moves: any ``goal.motion`` (its ``type`` and keys); a ``heading`` not
    written is drawn for each decoy, uniform in [−π, π)."""
    heading: Literal["drawn"] | Angle = "drawn"
    """Their start heading [rad] where ``motion`` has one: ``drawn`` (each its own, from the
    seed) unless ``motion.heading`` is written (then every decoy's)."""
    color: Literal["goal"] | Color = "goal"
    """``goal``: the goal's colour; or an RGB in [0, 1]."""
    radius: Literal["goal"] | _real(gt=0.0, le=5.0) = "goal"
    """``goal``: the goal's radius; or a radius [m]."""
    keep_clear: Length = 2.0
    """No decoy starts nearer than this to the segment from the robot's start to the goal's
    (nor on an obstacle) [m]; the goal is the one in front at t = 0."""

    @model_validator(mode="before")
    @classmethod
    def _heading_of_motion(cls, data: object) -> object:
        """A written ``motion.heading`` is every decoy's heading; a motion that needs one
        and has none gets a placeholder that the draw replaces."""
        if not isinstance(data, dict) or not isinstance(data.get("motion"), dict):
            return data
        motion = dict(data["motion"])
        if motion.get("type") in _HEADED:
            if "heading" in motion and "heading" not in data:
                data = {**data, "heading": motion["heading"]}
            motion["heading"] = 0.0
        return {**data, "motion": motion}

    @field_validator("motion")
    @classmethod
    def _pbtrack_motion(cls, motion: object) -> object:
        if getattr(motion, "type", None) not in MOTION_TYPES:
            raise ValueError(f"must be one of pbtrack's motions: {', '.join(MOTION_TYPES)}")
        return motion

    _range_ordered = field_validator("x", "y")(_ordered)
    _color_named = field_validator("color", mode="wrap")(_goal_or_rgb)

    @property
    def heads(self) -> bool:
        """The motion starts along a heading."""
        return self.motion.type in _HEADED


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
    decoys: DecoysConfig | None = None
    """Moving look-alikes of the goal, drawn from the seed (stream ``[seed, 12]``)."""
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
