"""The scenario schema's building blocks: bounds, number and angle types, the base of
every section, and the error a cross-section check raises. SI units throughout: metres,
seconds, radians.

Every number is finite and bounded by what can physically work (the ``MAX_*`` constants):
a value outside is a mistake found when the scenario is loaded, not mid-run. Angles may be
written as a number of radians, as degrees (``"30deg"``), or as a multiple of π
(``"pi/3"``, ``"-3*pi/4"``); the resolved scenario stores radians.
"""

from __future__ import annotations

import math
import re
from typing import Annotated

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    WithJsonSchema,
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
    """Base of every scenario section: unknown keys rejected, frozen once validated. Each
    key's docstring (the string under it) is its description in the JSON Schema, read from
    the source only when the schema is made (:mod:`pbtrack.config.reference`): pydantic's
    ``use_attribute_docstrings`` would parse every section's source at each import."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def _ordered(bounds: tuple[float, float]) -> tuple[float, float]:
    if bounds[0] > bounds[1]:
        raise ValueError("must be [min, max] with min ≤ max")
    return bounds
