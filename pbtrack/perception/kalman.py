"""A constant-rate Kalman filter for one coordinate (the LOS angle, or the range).

Why Kalman rather than α-β: frames arrive at the camera's rate while guidance runs faster,
detections drop out, and the measurement noise differs per frame (range noise grows with
range). The Kalman filter handles all three with one model: it predicts at every control
tick, coasts through gaps with a growing, honest uncertainty, and gates outliers on it.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import numpy as np


class ConstantRateKalman:
    """State [x, ẋ]; white acceleration of density ``accel_noise`` drives it.

    Args:
        accel_noise: process noise, the acceleration's spectral density [unit/s²/√Hz].
        rate_limit: the fastest the value can change [unit/s]: an update that would put
            the rate beyond it holds it there (None: unbounded).
    """

    def __init__(self, accel_noise: float, rate_limit: float | None = None) -> None:
        self._q = accel_noise**2
        self._rate_limit = rate_limit
        self.x = np.zeros(2)
        self.p = np.eye(2)
        self.t: float | None = None
        self._step: tuple[float, float] = (math.nan, math.nan)  # (dt, density) of _f, _qm
        self._f = self._ft = self._qm = np.eye(2)

    @property
    def initialised(self) -> bool:
        return self.t is not None

    def reset(
        self, t: float, value: float, value_std: float, rate: float = 0.0, rate_std: float = 1.0
    ) -> None:
        """Start from one measurement."""
        self.t = t
        self.x = np.array([value, rate])
        self.p = np.diag([value_std**2, rate_std**2])

    def predict(self, t: float, accel_noise: float | None = None) -> None:
        """Propagate the state to time ``t`` [s], with this step's process noise when given
        (else the filter's own)."""
        if self.t is None or t <= self.t:
            return
        dt = t - self.t
        density = self._q if accel_noise is None else accel_noise**2
        if (dt, density) != self._step:  # the control tick's step: the same almost always
            f = np.array([[1.0, dt], [0.0, 1.0]])
            q = density * np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]])
            self._step, self._f, self._ft, self._qm = (dt, density), f, f.T, q
        f = self._f
        self.x = f @ self.x
        self.p = f @ self.p @ self._ft + self._qm
        self.t = t

    def innovation_sigmas(self, value: float, value_std: float) -> float:
        """How many standard deviations a measurement lies from the prediction."""
        s = self.p[0, 0] + value_std**2
        return abs(value - self.x[0]) / math.sqrt(s)

    def update(self, value: float, value_std: float) -> None:
        """Fold in a measurement of the value with standard deviation ``value_std``."""
        s = self.p[0, 0] + value_std**2
        gain = self.p[:, 0] / s
        self.x = self.x + gain * (value - self.x[0])
        self.p = self.p - np.outer(gain, self.p[0, :])
        limit = self._rate_limit
        if limit is not None and abs(self.x[1]) > limit:  # a projection onto what can be
            self.x[1] = math.copysign(limit, self.x[1])

    @property
    def value(self) -> float:
        return float(self.x[0])

    @property
    def rate(self) -> float:
        return float(self.x[1])

    @property
    def value_std(self) -> float:
        return math.sqrt(float(self.p[0, 0]))


class FilterHistory:
    """What a filter was at each of the last control ticks, so that a late measurement is
    fused at the tick it was taken: the filter is put back as it was then, updated, and
    brought forward again tick by tick with the process noise each tick had.

    Args:
        kalman: the filter to keep.
        ticks: how many ticks to keep (the longest delay, and some).
    """

    def __init__(self, kalman: ConstantRateKalman, ticks: int) -> None:
        self._kalman = kalman
        self._entries: deque[list[Any]] = deque(maxlen=ticks)  # [t, noise, x, p, filter t]
        self._rewound: int | None = None

    def record(self, t: float, accel_noise: float | None = None) -> None:
        """After this tick's prediction."""
        k = self._kalman
        self._entries.append([t, accel_noise, k.x.copy(), k.p.copy(), k.t])

    def rewind(self, t: float) -> bool:
        """Put the filter back as it was at tick time ``t`` [s]; False if that is too long
        ago (the filter is left as it is)."""
        for index in range(len(self._entries) - 1, -1, -1):
            entry = self._entries[index]
            if entry[0] == t:
                k = self._kalman
                k.x, k.p, k.t = entry[2].copy(), entry[3].copy(), entry[4]
                self._rewound = index
                return True
        return False

    def replay(self) -> None:
        """After the update at the rewound tick: bring the filter forward to the newest tick,
        rewriting what the history holds from there."""
        index, k = self._rewound, self._kalman
        if index is None:
            return
        for position in range(index, len(self._entries)):
            entry = self._entries[position]
            if position > index:
                k.predict(entry[0], entry[1])
            entry[2], entry[3], entry[4] = k.x.copy(), k.p.copy(), k.t
        self._rewound = None
