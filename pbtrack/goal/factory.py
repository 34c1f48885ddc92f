"""Goal motions by name: pbtrack's own (registered in :mod:`pbtrack.plugins` under the
scenario's ``goal.motion.type`` names) and a user's, checked as it runs."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from pbtrack import plugins
from pbtrack.config.schema import MAX_COORDINATE, MAX_SPEED, GoalConfig, Motion, UserMotion
from pbtrack.errors import PluginError
from pbtrack.goal.motion import (
    Circle,
    GoalMotion,
    GoalState,
    Line,
    RandomManoeuvres,
    Stationary,
    Waypoints,
    Weave,
)
from pbtrack.goal.reactive import (
    Flee,
    FleeWhenClose,
    Hide,
    Jink,
    PursuerState,
    pursuer_by_keyword,
    takes_pursuer,
)

Start = tuple[float, float]


def make_goal_motion(goal: GoalConfig, rng: np.random.Generator, horizon: float) -> GoalMotion:
    """The goal's motion; random manoeuvres are drawn from ``rng`` up to ``horizon`` [s]."""
    return make_motion(goal.motion, (goal.x, goal.y), rng, horizon)


def make_motion(
    motion: Motion, start: Start, rng: np.random.Generator, horizon: float
) -> GoalMotion:
    """A ``goal.motion`` section's motion from ``start`` [m] (a goal's, or a decoy's)."""
    if isinstance(motion, UserMotion):
        return build_motion(motion.type, start, motion.options, rng)
    options = {key: getattr(motion, key) for key in type(motion).model_fields if key != "type"}
    return plugins.resolve("motion", motion.type)(start, rng, horizon, **options)


# pbtrack's own motions: factory(start, rng, horizon, **the section's keys)


def stationary(start: Start, rng: np.random.Generator, horizon: float) -> GoalMotion:
    return Stationary(*start)


def line(start: Start, rng: np.random.Generator, horizon: float, **o: Any) -> GoalMotion:
    return Line(*start, o["heading"], o["speed"])


def circle(start: Start, rng: np.random.Generator, horizon: float, **o: Any) -> GoalMotion:
    return Circle(*start, *o["center"], o["speed"], o["clockwise"])


def sinusoid(start: Start, rng: np.random.Generator, horizon: float, **o: Any) -> GoalMotion:
    return Weave(*start, o["heading"], o["speed"], o["amplitude"], o["period"], "sinusoid")


def zigzag(start: Start, rng: np.random.Generator, horizon: float, **o: Any) -> GoalMotion:
    return Weave(*start, o["heading"], o["speed"], o["amplitude"], o["period"], "zigzag")


def random_manoeuvres(
    start: Start, rng: np.random.Generator, horizon: float, **o: Any
) -> GoalMotion:
    return RandomManoeuvres(
        rng, *start, o["heading"], o["speed"], o["min_turn_radius"], o["mean_segment"], horizon
    )


def waypoints(start: Start, rng: np.random.Generator, horizon: float, **o: Any) -> GoalMotion:
    return Waypoints((start, *o["points"]), o["speed"], o["loop"])


def flee(start: Start, rng: np.random.Generator, horizon: float, **o: Any) -> GoalMotion:
    return Flee(*start, o["heading"], o["speed"], o["max_turn_rate"])


def flee_when_close(start: Start, rng: np.random.Generator, horizon: float, **o: Any) -> GoalMotion:
    base = make_motion(o["base"], start, rng, horizon)
    return FleeWhenClose(base, o["distance"], o["speed"], o["max_turn_rate"])


def jink(start: Start, rng: np.random.Generator, horizon: float, **o: Any) -> GoalMotion:
    return Jink(
        rng, *start, o["heading"], o["speed"], o["max_turn_rate"], o["distance"], o["duration"]
    )


def hide(start: Start, rng: np.random.Generator, horizon: float, **o: Any) -> GoalMotion:
    return Hide(*start, o["speed"], o["max_turn_rate"], o["margin"], o["hold"])


def build_motion(
    spec: str,
    start: tuple[float, float],
    options: Mapping[str, Any],
    rng: np.random.Generator | None = None,
) -> PluggedMotion:
    """A user's goal motion: ``factory(start=start, rng=rng, **options)``, checked to give a
    finite state at t = 0 (``rng`` seeded 0 when none is given, as at loading).

    Raises:
        ValueError: a one-line reason.
    """
    factory = plugins.resolve("motion", spec)
    rng = np.random.default_rng(0) if rng is None else rng
    try:
        made = plugins.call(factory, start=start, rng=rng, **options)
    except Exception as exc:
        raise ValueError(
            f"{spec!r}(start=…, rng=…, **options) failed ({type(exc).__name__}: {exc})"
        ) from None
    if not callable(getattr(made, "state", None)):
        raise ValueError(
            f"{spec!r} made {plugins.article(type(made).__name__)} without a state() method"
        )
    motion = PluggedMotion(made, spec)
    try:
        motion.state(0.0)
    except PluginError as exc:
        raise ValueError(f"{spec!r}: {exc.problem}") from None
    return motion


class PluggedMotion:
    """A user's goal motion, whose ``state(t)`` is checked to be four finite numbers."""

    def __init__(self, motion: Any, spec: str) -> None:
        self._motion, self._spec = motion, spec
        self._bounds = (MAX_COORDINATE, MAX_SPEED)  # the scenario's bounds
        self.reactive = takes_pursuer(motion)
        """Its ``state`` takes the pursuer (``state(t, pursuer)``)."""
        self._by_keyword = self.reactive and pursuer_by_keyword(motion)
        self.top_speed = getattr(motion, "top_speed", None)

    @property
    def inner(self) -> Any:
        """What the user's factory made."""
        return self._motion

    def set_obstacles(self, circles: Any) -> None:
        """Passed on where the user's motion takes the obstacles."""
        if callable(getattr(self._motion, "set_obstacles", None)):
            plugins.call(self._motion.set_obstacles, circles)

    def state(self, t: float, pursuer: PursuerState | None = None) -> GoalState:
        args = (t, pursuer) if self.reactive and not self._by_keyword else (t,)
        keywords = {"pursuer": pursuer} if self._by_keyword else {}
        try:
            x, y, heading, speed = (
                plugins.real(v) for v in plugins.call(self._motion.state, *args, **keywords)
            )
        except Exception as exc:
            call = f"state({t:g}, pursuer={pursuer})" if self.reactive else f"state({t:g})"
            before = " (None: the robot is not placed yet)" if self.reactive and not pursuer else ""
            raise PluginError(
                "goal.motion.type",
                self._spec,
                f"{call}{before} did not give (x, y, heading, speed) ({type(exc).__name__}: {exc})",
            ) from exc
        if not all(math.isfinite(v) for v in (x, y, heading, speed)):
            raise PluginError("goal.motion.type", self._spec, f"state({t:g}) is not finite")
        reach, fastest = self._bounds
        if max(abs(x), abs(y)) > reach or not 0.0 <= speed <= fastest:
            raise PluginError(
                "goal.motion.type",
                self._spec,
                f"state({t:g}) = ({x:g}, {y:g}, {heading:g}, {speed:g}) is out of bounds: "
                f"|x|, |y| ≤ {reach:g} m and 0 ≤ speed ≤ {fastest:g} m/s",
            )
        return GoalState(x, y, heading, speed)
