"""The pan-tilt head's tilt: where to point it, and how far it moves in a tick."""

from __future__ import annotations

import math

import numpy as np


def tilt_toward(camera: np.ndarray, target: tuple[float, float], radius: float) -> float:
    """The tilt [rad, pitch down] that points a camera at ``camera`` [m] at the centre of a
    ball of ``radius`` [m] on the ground at ``target`` [m]."""
    return math.atan2(
        float(camera[2]) - radius, math.hypot(target[0] - camera[0], target[1] - camera[1])
    )


def tilt_step(tilt: float, wanted: float, limits: tuple[float, float], step: float) -> float:
    """The tilt servo after one control tick toward ``wanted`` [rad]: within ``limits``,
    moving at most ``step``."""
    low, high = limits
    return tilt + max(-step, min(step, min(high, max(low, wanted)) - tilt))
