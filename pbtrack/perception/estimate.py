"""What perception hands to guidance each tick."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class LosEstimate:
    """The goal as perceived at one control tick."""

    los: float  # σ̂ [rad], unwrapped
    los_rate: float  # σ̂̇ [rad/s]
    range: float  # [m]
    detected: bool  # sensed this tick (False: coasting on a prediction)
    range_std: float = 0.0  # the range's standard deviation as the filter has it [m]
