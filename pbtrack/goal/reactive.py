"""Goals that react to the robot: ``state(t, pursuer)`` sees the pursuer as well as the time.

A reactive motion is stepped: each call moves it from the time of the call before to ``t``
at its ``speed`` along a heading it chose from the pursuer it saw at that call (a zero-order
hold, as the robot's own commands are: what it decides at a tick it does until the next).
Its heading turns by at most ``max_turn_rate`` × the step, at the start of the step; within
a step it runs straight. Calls go forward in time; a call at the same ``t`` moves nothing.
``pursuer`` None (nobody seen yet) keeps the heading it has.

With ``state`` taking the pursuer, a user's motion reacts the same way (see
docs/user-guide.md); ``set_obstacles(circles)``, where a motion has it, is given the
obstacles' footprints as circles (x, y, radius) [m] once the world is built.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from pbtrack.angles import wrap_to_pi
from pbtrack.goal.motion import GoalMotion, GoalState


class PursuerState(NamedTuple):
    """What an evader sees of the robot: its position [m], heading [rad] and speed [m/s]."""

    x: float
    y: float
    heading: float
    speed: float


def takes_pursuer(motion: Any) -> bool:
    """Whether ``motion.state`` takes the pursuer as well as the time (a second positional
    parameter, or one named ``pursuer``)."""
    state = getattr(motion, "state", None)
    if getattr(motion, "reactive", None) is not None:
        return bool(motion.reactive)
    try:
        parameters = inspect.signature(state).parameters.values()
    except (TypeError, ValueError):
        return False
    positional = [p for p in parameters if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    return len(positional) >= 2 or any(p.name == "pursuer" for p in parameters)


def pursuer_by_keyword(motion: Any) -> bool:
    """Whether ``motion.state`` takes the pursuer as the keyword ``pursuer`` only."""
    try:
        parameters = inspect.signature(motion.state).parameters
    except (AttributeError, TypeError, ValueError):
        return False
    found = parameters.get("pursuer")
    return found is not None and found.kind is inspect.Parameter.KEYWORD_ONLY


def away_from(pursuer: PursuerState, x: float, y: float) -> float:
    """The heading straight away from the pursuer at (x, y) [rad] (the line of sight)."""
    return math.atan2(y - pursuer.y, x - pursuer.x)


class Reactive:
    """A stepped motion: :meth:`want` chooses the heading and speed from what it sees."""

    reactive = True

    def __init__(
        self, x: float, y: float, heading: float | None, speed: float, max_turn_rate: float
    ) -> None:
        self.speed = speed  # [m/s]
        self.max_turn_rate = max_turn_rate  # [rad/s]
        self._x, self._y, self._t = x, y, 0.0
        self._heading = heading  # None: chosen from the first pursuer seen (away from it)
        self._speed_now = speed

    @property
    def top_speed(self) -> float:
        """The fastest it ever moves [m/s]."""
        return self.speed

    def want(self, t: float, pursuer: PursuerState) -> tuple[float, float]:
        """The heading [rad] and speed [m/s] wanted at ``t`` seeing ``pursuer``."""
        return away_from(pursuer, self._x, self._y), self.speed

    def state(self, t: float, pursuer: PursuerState | None = None) -> GoalState:
        step = t - self._t
        if step < -1e-12:
            raise ValueError(f"a reactive motion goes forward in time: {t:g} s after {self._t:g} s")
        if step > 0.0:
            heading, speed = self._heading or 0.0, self._speed_now
            self._x += speed * step * math.cos(heading)
            self._y += speed * step * math.sin(heading)
            self._t = t
        if pursuer is not None:
            heading, speed = self.want(t, pursuer)
            self._turn(heading, step if self._heading is not None else math.inf)
            self._speed_now = speed
        return GoalState(self._x, self._y, self._heading or 0.0, self._speed_now)

    def _turn(self, heading: float, step: float) -> None:
        """Turn towards ``heading`` [rad] by at most the turn rate over ``step`` [s] (the
        first heading, unset, is taken as wanted)."""
        if self._heading is None or math.isinf(step):
            self._heading = heading
            return
        most = self.max_turn_rate * max(step, 0.0)
        change = wrap_to_pi(heading - self._heading)
        self._heading = wrap_to_pi(self._heading + max(-most, min(most, change)))


class Flee(Reactive):
    """Straight away from the robot, at ``speed``."""


class FleeWhenClose(Reactive):
    """``base`` (a motion of fixed path) until the robot first comes within ``distance`` [m],
    then away from it at ``speed`` (the base's heading is where it turns from)."""

    def __init__(
        self, base: GoalMotion, distance: float, speed: float, max_turn_rate: float
    ) -> None:
        start = base.state(0.0)
        super().__init__(start.x, start.y, start.heading, speed, max_turn_rate)
        self._base, self.distance = base, distance
        self.fleeing = False
        self._speed_now = start.speed

    @property
    def top_speed(self) -> float:
        return max(self.speed, getattr(self._base, "top_speed", self.speed))

    def state(self, t: float, pursuer: PursuerState | None = None) -> GoalState:
        if not self.fleeing:
            here = self._base.state(t)
            self._x, self._y, self._t = here.x, here.y, t
            self._heading, self._speed_now = here.heading, here.speed
            if pursuer is None or math.hypot(here.x - pursuer.x, here.y - pursuer.y) > (
                self.distance
            ):
                return here
            self.fleeing = True
        return super().state(t, pursuer)


class Jink(Reactive):
    """Straight on (along ``heading``; none: away from the robot) until the robot closes
    within ``distance`` [m]; then a hard turn across the line of sight (to a side drawn from
    the seed) for ``duration`` [s], and straight on, on the heading it then has, for at
    least as long before the next jink."""

    def __init__(
        self,
        rng: np.random.Generator,
        x: float,
        y: float,
        heading: float | None,
        speed: float,
        max_turn_rate: float,
        distance: float,
        duration: float,
    ) -> None:
        super().__init__(x, y, heading, speed, max_turn_rate)
        self._rng, self.distance, self.duration = rng, distance, duration
        self._jink_until = -math.inf  # the current jink ends then [s]
        self._side = 1.0
        self.jinks = 0

    def want(self, t: float, pursuer: PursuerState) -> tuple[float, float]:
        los = away_from(pursuer, self._x, self._y)
        close = math.hypot(self._x - pursuer.x, self._y - pursuer.y) <= self.distance
        if close and t >= self._jink_until + self.duration:  # a new jink
            self._side = 1.0 if self._rng.random() < 0.5 else -1.0
            self._jink_until = t + self.duration
            self.jinks += 1
        if t < self._jink_until:
            return wrap_to_pi(los + self._side * math.pi / 2.0), self.speed
        return (los if self._heading is None else self._heading), self.speed  # straight on


class Hide(Reactive):
    """Run to the point behind an obstacle as the robot sees it (on the line from the robot
    through the obstacle's centre, ``margin`` [m] beyond its edge), round the obstacle
    rather than through it; stay hidden there for ``hold`` [s], then break cover for the
    obstacle nearest it after that one, and so on. It starts for the obstacle nearest it.
    With no obstacle, away from the robot."""

    def __init__(
        self, x: float, y: float, speed: float, max_turn_rate: float, margin: float, hold: float
    ) -> None:
        super().__init__(x, y, None, speed, max_turn_rate)
        self.margin, self.hold = margin, hold
        self._circles: tuple[tuple[float, float, float], ...] = ()
        self._cover: int | None = None  # the obstacle it hides behind (an index)
        self._hidden_since: float | None = None  # when it reached its spot [s]
        self.moves = 0  # times it broke cover for another obstacle

    def set_obstacles(self, circles: Sequence[tuple[float, float, float]]) -> None:
        """The obstacles' footprints as circles (x, y, radius) [m]."""
        self._circles = tuple((float(x), float(y), float(r)) for x, y, r in circles)
        self._cover = None

    def _nearest(self, other_than: int | None) -> int:
        here = [
            (math.hypot(c[0] - self._x, c[1] - self._y), i)
            for i, c in enumerate(self._circles)
            if i != other_than
        ]
        return min(here)[1]

    def spot(self, pursuer: PursuerState) -> tuple[float, float]:
        """The hiding spot behind the obstacle it is for, as ``pursuer`` sees it."""
        assert self._cover is not None
        cx, cy, r = self._circles[self._cover]
        away = math.atan2(cy - pursuer.y, cx - pursuer.x)
        reach = r + self.margin
        return cx + reach * math.cos(away), cy + reach * math.sin(away)

    def want(self, t: float, pursuer: PursuerState) -> tuple[float, float]:
        if not self._circles:
            return away_from(pursuer, self._x, self._y), self.speed
        if self._cover is None:
            self._cover = self._nearest(None)
        elif self._hidden_since is not None and t - self._hidden_since >= self.hold:
            if len(self._circles) > 1:
                self._cover, self.moves = self._nearest(self._cover), self.moves + 1
            self._hidden_since = None
        sx, sy = self.spot(pursuer)
        gap = math.hypot(sx - self._x, sy - self._y)
        if gap < 0.05 and self._hidden_since is None:
            self._hidden_since = t
        return self._round(sx, sy), 0.0 if gap < 0.02 else min(self.speed, gap / 0.5)

    def _round(self, sx: float, sy: float) -> float:
        """The heading to (sx, sy), or past the obstacle's side where the way runs into it."""
        assert self._cover is not None
        cx, cy, r = self._circles[self._cover]
        heading = math.atan2(sy - self._y, sx - self._x)
        to_centre = math.hypot(cx - self._x, cy - self._y)
        centre = math.atan2(cy - self._y, cx - self._x)
        bearing = wrap_to_pi(centre - heading)
        clear = r + 0.5 * self.margin
        passes = to_centre * abs(math.sin(bearing))  # how near the straight way passes it
        if abs(bearing) < math.pi / 2.0 and passes < clear < to_centre:
            side = -1.0 if bearing > 0.0 else 1.0  # round it on the side the spot lies
            heading = centre + side * math.asin(clear / to_centre)
        return heading
