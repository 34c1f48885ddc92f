"""Goal motions. Each is a function of time; the random one is drawn from the seed as it goes.

Every motion returns a :class:`GoalState`: position [m], heading θG [rad] and speed vG [m/s],
the quantities of the goal's kinematics (2).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple, Protocol

import numpy as np

from pbtrack.kinematics import unicycle_step


class GoalState(NamedTuple):
    """The goal's state at one instant."""

    x: float  # [m]
    y: float  # [m]
    heading: float  # θG [rad]
    speed: float  # vG [m/s]


class GoalMotion(Protocol):
    """A goal trajectory: ``state(t)`` for any time ``t ≥ 0`` [s]."""

    def state(self, t: float) -> GoalState: ...


@dataclass(frozen=True)
class Stationary:
    x: float
    y: float

    def state(self, t: float) -> GoalState:
        return GoalState(self.x, self.y, 0.0, 0.0)


@dataclass(frozen=True)
class Line:
    """Straight line from (x, y) along ``heading`` [rad] at ``speed`` [m/s]."""

    x: float
    y: float
    heading: float
    speed: float

    def state(self, t: float) -> GoalState:
        distance = self.speed * t
        return GoalState(
            self.x + distance * math.cos(self.heading),
            self.y + distance * math.sin(self.heading),
            self.heading,
            self.speed,
        )


@dataclass(frozen=True)
class Circle:
    """Circle about ``center`` through the start point (x, y), at ``speed`` [m/s]."""

    x: float
    y: float
    center_x: float
    center_y: float
    speed: float
    clockwise: bool = False

    def __post_init__(self) -> None:
        if self.radius <= 0.0:
            raise ValueError("the goal's start point lies on the circle's centre")

    @property
    def radius(self) -> float:  # [m]
        return math.hypot(self.x - self.center_x, self.y - self.center_y)

    def state(self, t: float) -> GoalState:
        sign = -1.0 if self.clockwise else 1.0
        phase0 = math.atan2(self.y - self.center_y, self.x - self.center_x)
        phase = phase0 + sign * self.speed / self.radius * t
        return GoalState(
            self.center_x + self.radius * math.cos(phase),
            self.center_y + self.radius * math.sin(phase),
            phase + sign * math.pi / 2.0,
            self.speed,
        )


@dataclass(frozen=True)
class Weave:
    """Advance along ``heading`` at ``speed`` [m/s] while weaving sideways.

    ``shape`` is ``"sinusoid"`` (lateral offset A sin(2πt/T)) or ``"zigzag"`` (a triangle wave
    of the same amplitude A [m] and period T [s]: straight legs, sharp turns).
    """

    x: float
    y: float
    heading: float
    speed: float
    amplitude: float
    period: float
    shape: str = "sinusoid"

    def state(self, t: float) -> GoalState:
        phase = 2.0 * math.pi * t / self.period
        if self.shape == "sinusoid":
            lateral = self.amplitude * math.sin(phase)
            lateral_rate = self.amplitude * 2.0 * math.pi / self.period * math.cos(phase)
        else:
            lateral = self.amplitude * 2.0 / math.pi * math.asin(math.sin(phase))
            lateral_rate = math.copysign(4.0 * self.amplitude / self.period, math.cos(phase))
        cos_h, sin_h = math.cos(self.heading), math.sin(self.heading)
        along = self.speed * t
        vx = self.speed * cos_h - lateral_rate * sin_h
        vy = self.speed * sin_h + lateral_rate * cos_h
        return GoalState(
            self.x + along * cos_h - lateral * sin_h,
            self.y + along * sin_h + lateral * cos_h,
            math.atan2(vy, vx),
            math.hypot(vx, vy),
        )


@dataclass(frozen=True)
class Waypoints:
    """Along a polyline at constant ``speed`` [m/s]; stops at the last point unless ``loop``."""

    points: tuple[tuple[float, float], ...]
    speed: float
    loop: bool = False

    @cached_property
    def _legs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        pts = np.asarray(self.points, dtype=float)
        if self.loop:
            pts = np.vstack([pts, pts[:1]])
        legs = np.diff(pts, axis=0)
        lengths = np.hypot(legs[:, 0], legs[:, 1])
        return pts, legs, lengths, np.concatenate([[0.0], np.cumsum(lengths)])

    def state(self, t: float) -> GoalState:
        pts, legs, lengths, cumulative = self._legs
        total = float(cumulative[-1])
        s = self.speed * t
        moving = True
        if self.loop:
            s = s % total
        elif s >= total:
            s, moving = total, False
        i = min(int(np.searchsorted(cumulative, s, side="right")) - 1, len(legs) - 1)
        fraction = (s - cumulative[i]) / lengths[i]
        x, y = pts[i] + fraction * legs[i]
        heading = math.atan2(legs[i, 1], legs[i, 0])
        return GoalState(float(x), float(y), heading, self.speed if moving else 0.0)


class RandomManoeuvres:
    """Unpredictable turns: arcs of random turn rate and duration, drawn from the seed.

    Turn rates are uniform within ``±speed / min_turn_radius`` (so the goal's turning radius
    never falls below ``min_turn_radius``, assumption A2) and segment durations exponential
    with mean ``mean_segment`` [s], clipped to [0.5, 4] × the mean. The speed is constant and
    positive and the path smooth (A3). Segments are drawn up to ``horizon`` [s]; past it the
    last arc continues.

    Segments are drawn lazily, as ``state`` reaches them, so a long horizon costs only the
    time the goal actually travels; the draws come from ``rng`` in the same order as drawing
    them all at once, so the path is the same to the bit. The motion owns ``rng``.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        x: float,
        y: float,
        heading: float,
        speed: float,
        min_turn_radius: float,
        mean_segment: float,
        horizon: float,
    ) -> None:
        self._rng = rng
        self.speed = speed  # [m/s]
        self._max_rate = speed / min_turn_radius  # [rad/s]
        self._mean_segment = mean_segment  # [s]
        self._horizon = horizon  # [s]
        self._starts = [0.0]  # segment start times [s]
        self._xs = [x]  # segment start positions [m]
        self._ys = [y]
        self._headings = [heading]  # segment start headings [rad]
        self._rates: list[float] = []  # [rad/s]; the last segment's is drawn before its end
        self._complete = False  # the last segment drawn runs past the horizon
        self._draw_segment()

    def _draw_segment(self) -> None:
        """Draw the turn rate and duration of the segment that starts last."""
        mean = self._mean_segment
        rate = float(self._rng.uniform(-self._max_rate, self._max_rate))
        duration = float(np.clip(self._rng.exponential(mean), 0.5 * mean, 4.0 * mean))
        self._rates.append(rate)
        end = self._starts[-1] + duration
        if end > self._horizon:
            self._complete = True
            return
        x, y, heading = unicycle_step(
            self._xs[-1], self._ys[-1], self._headings[-1], self.speed, rate, duration
        )
        self._starts.append(end)
        self._xs.append(x)
        self._ys.append(y)
        self._headings.append(heading)

    def _draw_until(self, t: float) -> None:
        while not self._complete and self._starts[-1] <= t:
            self._draw_segment()

    def _all(self) -> None:
        self._draw_until(math.inf)

    @property
    def starts(self) -> np.ndarray:
        """Every segment's start time up to the horizon [s] (draws them all)."""
        self._all()
        return np.array(self._starts)

    @property
    def turn_rates(self) -> np.ndarray:
        """Every segment's turn rate up to the horizon [rad/s] (draws them all)."""
        self._all()
        return np.array(self._rates)

    def state(self, t: float) -> GoalState:
        self._draw_until(t)
        i = max(bisect.bisect_right(self._starts, t) - 1, 0)
        x, y, heading = unicycle_step(
            self._xs[i],
            self._ys[i],
            self._headings[i],
            self.speed,
            self._rates[i],
            t - self._starts[i],
        )
        return GoalState(x, y, heading, self.speed)
