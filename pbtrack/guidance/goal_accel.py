"""The goal's acceleration, estimated from its estimated positions, for augmented PN."""

from __future__ import annotations

import math
from collections import deque

import numpy as np

WINDOW = 0.5
"""The positions fitted [s]: a quadratic in time over this long."""


class GoalAcceleration:
    """Fits x(t), y(t) of the goal's estimated positions with quadratics over ``WINDOW``; the
    acceleration is twice the leading coefficients."""

    def __init__(self, window: float = WINDOW) -> None:
        self._window = window
        self._samples: deque[tuple[float, float, float]] = deque()

    def update(self, t: float, x: float, y: float) -> None:
        """Add the goal's estimated position (x, y) [m] at time ``t`` [s]."""
        self._samples.append((t, x, y))
        while t - self._samples[0][0] > self._window:
            self._samples.popleft()

    def across(self, los: float) -> float:
        """The acceleration across the LOS σ [rad] (positive to the LOS's left) [m/s²]; 0
        until the window holds enough positions."""
        if len(self._samples) < 5:
            return 0.0
        ts, xs, ys = (np.array(column) for column in zip(*self._samples, strict=True))
        ts = ts - ts[-1]
        ax, ay = (2.0 * float(np.polyfit(ts, values, 2)[0]) for values in (xs, ys))
        return -ax * math.sin(los) + ay * math.cos(los)
