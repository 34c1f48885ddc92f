"""The Gymnasium environment's rewards: pure functions of one step's outcome, in the truth.

``capture`` (close the range, be paid on capture, pay for time and collisions)::

    r = CLOSING · (ρ_before − ρ_after) − TIME · dt + CAPTURE_BONUS · [captured]
        − COLLISION · (new collisions)

``follow`` (the active-tracking task: hold the range d with the goal centred)::

    r = dt · (1 − min(1, |ρ_after − d| / d) − min(1, |β| / (π/2))) − COLLISION · (new collisions)

where ρ is the true range to the goal [m] and β the true bearing of the goal off the robot's
heading (off the camera's axis when the policy points the head, ``control_head=True``).
``follow`` pays per second: 1 a second at the range d with the goal dead ahead, down to
−1 a second far off or abeam, so that returns do not depend on the control rate. No import of
Gymnasium or PyBullet: the terms are tested on constructed outcomes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

CLOSING = 1.0
"""``capture``: per metre of range closed (negative when it opens) [1/m]."""
TIME = 0.1
"""``capture``: per second of the episode [1/s]."""
CAPTURE_BONUS = 10.0
"""``capture``: on the step that ends the episode caught."""
COLLISION = 10.0
"""Both rewards: per new contact with an obstacle."""
FOLLOW_DISTANCE = 2.0
"""``follow``'s default range d to hold [m]."""


@dataclass(frozen=True, slots=True)
class StepOutcome:
    """What a reward is computed on: one step of the environment, in the truth."""

    range_before: float  # true range to the goal when the step began [m]
    range_after: float  # ... when it ended [m]
    bearing: float  # the goal's true bearing off the heading (or the camera axis) [rad]
    dt: float  # simulated time of the step [s] (0 on a step that only ends the episode)
    captured: bool  # the step ended the episode caught
    new_collisions: int  # contacts that began during the step


Reward = Callable[[StepOutcome], float]
"""A reward: a step's outcome to a number (``reward=`` also takes such a callable)."""


def capture_terms(o: StepOutcome) -> dict[str, float]:
    """The ``capture`` reward's terms; the reward is their sum."""
    return {
        "closing": CLOSING * (o.range_before - o.range_after),
        "time": -TIME * o.dt,
        "capture": CAPTURE_BONUS if o.captured else 0.0,
        "collision": -COLLISION * o.new_collisions,
    }


def follow_terms(o: StepOutcome, distance: float = FOLLOW_DISTANCE) -> dict[str, float]:
    """The ``follow`` reward's terms for holding ``distance`` [m]; the reward is their sum."""
    return {
        "hold": o.dt,
        "distance": -o.dt * min(1.0, abs(o.range_after - distance) / distance),
        "centring": -o.dt * min(1.0, abs(o.bearing) / (0.5 * math.pi)),
        "collision": -COLLISION * o.new_collisions,
    }


def capture_reward(o: StepOutcome) -> float:
    return math.fsum(capture_terms(o).values())


def follow_reward(o: StepOutcome, distance: float = FOLLOW_DISTANCE) -> float:
    return math.fsum(follow_terms(o, distance).values())
