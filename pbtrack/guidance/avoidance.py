"""The obstacle-avoidance mode (40)–(43), which takes precedence over navigation.

Rules where the paper leaves the choice open (documented in docs/architecture.md):

- **Engage** when an obstacle's C_i lies within R_act and the heading command Nσ + c is
  inside its tangent cone [β_i1, β_i2] (43), (37), or the robot's own heading is: a
  dynamic base lags its command, and the paper's test assumes it does not.
- **Side**: first, a side that the heading can reach in time. Turning to the far tangent
  sweeps the heading across the obstacle's centre; that side is ruled out when the turn,
  at ``heading_rate``, would not be done before the robot reaches C_i at cruise speed.
  Then the free side of the polar histogram (38) (the heading just outside the cone,
  η beyond the tangent, where H is 0), then the one nearer the goal's direction σ.
- **New N**: ``avoidance.n_left`` / ``n_right`` when given (Ex. 6 uses 1.5 and 6 from 3);
  otherwise N/2 or 2N, whichever makes Nσ + c turn toward the chosen side at the present
  sign of σ̇. The new c keeps the heading continuous, (42): c2 = c1 + (N1 − N2)σ.
- **Detour heading**: N2σ + c2, but never inside the cone of an obstacle in view: there it
  is held η outside the tangent line on the chosen side, (40)/(41), past any cones that
  overlap it (a wall's circles form one block). The command moves at most
  ``heading_rate``, so it never jumps; while it lags the clear heading by an angle λ, the
  speed is cut to cos 2λ (at least a quarter), so that the turn is made in less room.
- **Passed**: the obstacle is abeam or behind (|σ_i − θR| ≥ 90°), the robot is outside
  its C_i (so its corners clear it when it turns back) and the heading command is on no
  near obstacle's collision course. Navigation resumes with the nominal N and the
  c that keeps the heading continuous, (42) again.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pbtrack.angles import wrap_to_pi
from pbtrack.config.schema import AvoidanceConfig
from pbtrack.guidance.histogram import on_collision_course, value_at
from pbtrack.guidance.laws import smooth_switch_c
from pbtrack.perception.obstacles import ObstacleView


@dataclass(frozen=True)
class Switch:
    """One change of navigation constant, with what (42) made of c."""

    t: float  # [s]
    kind: str  # "avoid" (entering avoidance) or "navigate" (returning)
    los: float  # σ at the switch [rad]
    n_before: float
    c_before: float  # [rad]
    n_after: float
    c_after: float  # [rad]
    side: str  # "left" or "right"


@dataclass(frozen=True)
class Engagement:
    """The polar histogram at the moment avoidance first engaged (the paper's Fig. 5)."""

    t: float
    gammas: np.ndarray
    histogram: np.ndarray
    heading: float
    los: float
    views: tuple[ObstacleView, ...]
    robot: tuple[float, float]


def clear_heading(
    desired: float, views: Sequence[ObstacleView], side: str, deviation: float
) -> float:
    """``desired`` [rad], or, if it points into an obstacle's cone, the heading η outside
    its tangent on ``side`` ("left" or "right"), past every cone that this one overlaps (a
    wall's circles block as one). (40)/(41)"""
    for _ in range(len(views)):
        cones = [v for v in views if on_collision_course(desired, v)]
        if not cones:
            break
        if side == "left":
            edge = max(v.los + v.half_width for v in cones) + deviation
        else:
            edge = min(v.los - v.half_width for v in cones) - deviation
        desired = desired + wrap_to_pi(edge - desired)
    return desired


def detour_speed_factor(lag: float) -> float:
    """The share of cruise speed while the detour's command lags its clear heading by
    ``lag`` [rad]: cos 2λ, and at least a quarter."""
    return max(0.25, math.cos(min(2.0 * lag, math.pi / 2)))


class Avoidance:
    """Decides, tick by tick, whether the robot navigates or avoids, and with which N and c."""

    def __init__(
        self,
        config: AvoidanceConfig,
        nominal_n: float,
        control_dt: float,
        cruise_speed: float = 1.0,
    ) -> None:
        self._config = config
        self._cruise_speed = cruise_speed
        self._nominal_n = nominal_n
        self._dt = control_dt
        self.active = False
        self.side = ""
        self.n = nominal_n
        self.c = 0.0
        self._target: ObstacleView | None = None
        self._heading = 0.0
        self.command_rate = 0.0
        self.lag = 0.0
        """How far the rate-limited command is behind the clear heading it turns to [rad]."""
        """How fast the detour's heading command moved this tick [rad/s]: the yaw-rate
        feed-forward, so that the robot does not lag the command it follows."""
        self.switches: list[Switch] = []
        self.first: Engagement | None = None

    def cancel(self) -> None:
        """Drop a detour in progress (the goal was lost: the search takes over)."""
        self.active, self.n, self._target = False, self._nominal_n, None

    def _choose_side(
        self,
        near: Sequence[ObstacleView],
        gammas: np.ndarray,
        histogram: np.ndarray,
        los: float,
        command: float,
    ) -> str:
        if self._config.side != "auto":
            return self._config.side
        eta = self._config.deviation
        left = max(v.los + v.half_width for v in near) + eta
        right = min(v.los - v.half_width for v in near) - eta
        nearest = min(near, key=lambda v: v.range - v.radius)
        offset = wrap_to_pi(command - nearest.los)  # > 0: the command is left of centre
        if offset != 0.0:
            far_side, far_edge = ("right", right) if offset > 0.0 else ("left", left)
            turn_time = abs(wrap_to_pi(far_edge - command)) / self._config.heading_rate
            room = nearest.range - nearest.radius  # to C_i
            if turn_time * self._cruise_speed > room:
                return "left" if far_side == "right" else "right"
        free = {
            "left": value_at(gammas, histogram, left) == 0.0,
            "right": value_at(gammas, histogram, right) == 0.0,
        }
        if free["left"] != free["right"]:
            return "left" if free["left"] else "right"
        return "left" if abs(wrap_to_pi(left - los)) <= abs(wrap_to_pi(right - los)) else "right"

    def _detour_n(self, side: str, los_rate: float) -> float:
        given = self._config.n_left if side == "left" else self._config.n_right
        if given is not None:
            return given
        n = self._nominal_n
        turns_left_with_larger = los_rate >= 0.0
        larger = (side == "left") == turns_left_with_larger
        return 2.0 * n if larger else max(1.0, 0.5 * n)

    def step(
        self,
        t: float,
        los: float,
        los_rate: float,
        heading: float,
        nav_constant: float,
        c: float,
        views: Sequence[ObstacleView],
        gammas: np.ndarray,
        histogram: np.ndarray,
        robot: tuple[float, float],
    ) -> tuple[float, float, float] | None:
        """The (heading command, N, c) in force, or None to let navigation run as it is.

        ``nav_constant``, ``c``: navigation's present pair; ``heading`` the robot's yaw.
        """
        config = self._config
        near = [v for v in views if v.range - v.radius <= config.activation_range]
        if not self.active:
            command = nav_constant * los + c
            blocking = [
                v
                for v in near
                if on_collision_course(command, v) or on_collision_course(heading, v)
            ]
            if not blocking:
                return None
            self.side = self._choose_side(blocking, gammas, histogram, los, command)
            n_new = self._detour_n(self.side, los_rate)
            c_new = smooth_switch_c(nav_constant, c, n_new, los)  # (42)
            self.switches.append(Switch(t, "avoid", los, nav_constant, c, n_new, c_new, self.side))
            self.active, self.n, self.c = True, n_new, c_new
            self._target = min(blocking, key=lambda v: v.range)
            self._heading = command
            self.command_rate = nav_constant * los_rate
            if self.first is None:
                self.first = Engagement(t, gammas, histogram, command, los, tuple(views), robot)
            return command, n_new, c_new  # the switch itself leaves the heading where it is
        # (24) with the detour's N and c, held clear of the cones in view, (40)/(41)
        desired = clear_heading(self.n * los + self.c, views, self.side, config.deviation)
        step = config.heading_rate * self._dt
        change = max(-step, min(step, wrap_to_pi(desired - self._heading)))
        self._heading += change
        self.command_rate = change / self._dt
        self.lag = abs(wrap_to_pi(desired - self._heading))
        if self._passed(near, heading, robot):
            return self._back_to_navigation(t, los)
        return self._heading, self.n, self._heading - self.n * los

    def _back_to_navigation(self, t: float, los: float) -> tuple[float, float, float]:
        """The detour is over: the nominal N returns, with the c that keeps the heading
        command where it is, (42): N2σ + c2 = N1σ + c1'."""
        c_back = self._heading - self._nominal_n * los
        self.switches.append(
            Switch(
                t,
                "navigate",
                los,
                self.n,
                self._heading - self.n * los,
                self._nominal_n,
                c_back,
                self.side,
            )
        )
        self.active, self.n, self.c = False, self._nominal_n, c_back
        return self._heading, self._nominal_n, c_back

    def _passed(
        self, near: Sequence[ObstacleView], heading: float, robot: tuple[float, float]
    ) -> bool:
        target = self._target
        if target is None:
            return True
        centre = target.circle
        bearing = math.atan2(centre.y - robot[1], centre.x - robot[0])
        abeam = abs(wrap_to_pi(bearing - heading)) >= math.pi / 2
        # out of C_i: the robot's swept corners clear the obstacle when it turns back
        outside = math.hypot(centre.x - robot[0], centre.y - robot[1]) > centre.radius
        clear = not any(on_collision_course(self._heading, v) for v in near)
        return abeam and outside and clear
