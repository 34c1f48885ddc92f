"""The interface both bases offer to the run loop."""

from __future__ import annotations

from typing import NamedTuple, Protocol


class BaseState(NamedTuple):
    """The base as measured at the start of a control tick."""

    x: float  # [m]
    y: float  # [m]
    yaw: float  # [rad], unwrapped
    speed: float  # forward speed [m/s]
    yaw_rate: float  # [rad/s]


class Base(Protocol):
    """A robot base that takes a speed and yaw-rate command once per control tick."""

    def reset(self, x: float, y: float, yaw: float, speed: float) -> None:
        """Place the base at a pose [m, rad], moving forward at ``speed`` [m/s]."""

    def state(self) -> BaseState:
        """The measured state now."""

    def advance(self, speed: float, yaw_rate: float) -> None:
        """Apply the command [m/s, rad/s] for one control period and move time on."""
