"""The ``guidance`` and ``avoidance`` sections."""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import (
    StrictBool,
    ValidationError,
    ValidatorFunctionWrapHandler,
    field_validator,
    model_validator,
)

from pbtrack.config.goal import PLUGIN
from pbtrack.config.primitives import (
    Angle,
    KeyedError,
    Length,
    NonNegativeFloat,
    Point,
    Section,
    TurnRate,
    _real,
    angle,
)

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
