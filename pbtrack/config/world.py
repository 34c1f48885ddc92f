"""The ``world`` section: rates, duration, ends, the light, the ground, distractors."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import (
    Field,
    StrictBool,
    ValidationError,
    ValidationInfo,
    ValidatorFunctionWrapHandler,
    field_validator,
    model_validator,
)

from pbtrack.config.primitives import (
    MAX_TICKS,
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
