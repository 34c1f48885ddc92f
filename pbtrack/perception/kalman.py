"""A constant-rate Kalman filter for one coordinate (the LOS angle, or the range).

Why Kalman rather than α-β: frames arrive at the camera's rate while guidance runs faster,
detections drop out, and the measurement noise differs per frame (range noise grows with
range). The Kalman filter handles all three with one model: it predicts at every control
tick, coasts through gaps with a growing, honest uncertainty, and gates outliers on it.
"""

from __future__ import annotations

import math

import numpy as np


class ConstantRateKalman:
    """State [x, ẋ]; white acceleration of density ``accel_noise`` drives it.

    Args:
        accel_noise: process noise, the acceleration's spectral density [unit/s²/√Hz].
    """

    def __init__(self, accel_noise: float) -> None:
        self._q = accel_noise**2
        self.x = np.zeros(2)
        self.p = np.eye(2)
        self.t: float | None = None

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
        f = np.array([[1.0, dt], [0.0, 1.0]])
        density = self._q if accel_noise is None else accel_noise**2
        q = density * np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]])
        self.x = f @ self.x
        self.p = f @ self.p @ f.T + q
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

    @property
    def value(self) -> float:
        return float(self.x[0])

    @property
    def rate(self) -> float:
        return float(self.x[1])

    @property
    def value_std(self) -> float:
        return math.sqrt(float(self.p[0, 0]))
