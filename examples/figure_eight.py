"""A user's goal motion for pbtrack: a figure eight (Gerono's lemniscate) through the
goal's start. Use it with ``--set 'goal.motion={type: figure_eight:make, size: 6}'`` (this
folder on ``PYTHONPATH``)."""

import math


class FigureEight:
    """x = x0 + a sin ωt, y = y0 + (a/2) sin 2ωt: ``size`` a [m], one loop in ``period`` [s]."""

    def __init__(self, start, size: float, period: float) -> None:
        self.x0, self.y0 = start
        self.size, self.omega = size, 2.0 * math.pi / period

    def state(self, t):
        a, w = self.size, self.omega
        vx, vy = a * w * math.cos(w * t), a * w * math.cos(2.0 * w * t)
        x, y = self.x0 + a * math.sin(w * t), self.y0 + 0.5 * a * math.sin(2.0 * w * t)
        return x, y, math.atan2(vy, vx), math.hypot(vx, vy)  # [m], [m], θG [rad], vG [m/s]


def make(start, rng, size: float = 6.0, period: float = 40.0) -> FigureEight:
    """pbtrack calls this with the goal's start (x, y) [m], a seeded numpy Generator, and
    the motion section's other keys."""
    return FigureEight(start, size, period)
