"""The guidance mode machine: heading regulation (32), then PN navigation.

It turns the estimated LOS angle σ̂ [rad, unwrapped] and rate σ̂̇ [rad/s], and the robot's
measured heading θR [rad], into a speed and yaw-rate command. Pure: no PyBullet.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from enum import StrEnum

from pbtrack import plugins
from pbtrack.angles import wrap_to_pi
from pbtrack.config.schema import GuidanceConfig, Scenario
from pbtrack.errors import PluginError, ScenarioError
from pbtrack.guidance.closed_form import through_point_n
from pbtrack.guidance.laws import (
    LawInput,
    c_from_initial_state,
    heading_loop,
    pn_heading,
    pn_yaw_rate,
)

__all__ = ["GuidanceCommand", "LawInput", "Mode", "PNGuidance"]


class Mode(StrEnum):
    """What the guidance is doing; logged every tick."""

    REGULATE = "regulate"  # turning in place until θR = Nσ + c (32)
    NAVIGATE = "navigate"  # PN
    SEARCH = "search"  # the goal is not in sight: stop, sweep the camera, then turn
    AVOID = "avoid"  # detouring around an obstacle (40)–(43)
    POLICY = "policy"  # a tracker of the user's own steers (pbtrack.run(..., tracker=...))


@dataclass(frozen=True, slots=True)
class GuidanceCommand:
    """The guidance's output for one control tick (the tracker turns it into the robot's
    :class:`~pbtrack.env.types.Command`)."""

    speed: float  # [m/s]
    yaw_rate: float  # [rad/s], before the robot's yaw-rate limit
    heading: float  # θ commanded by (24) [rad]
    mode: Mode
    nav_constant: float  # N in force
    c: float  # c in force [rad]


SETTLED_TIME = 0.5
"""Heading regulation ends when its error has stood still this long [s] ..."""
SETTLED_BOUND = 10.0
"""... within this many regulation tolerances."""


class PNGuidance:
    """PN guidance with optional heading regulation, for one run.

    Args:
        config: the scenario's ``guidance`` section.
        cruise_speed: vR during navigation [m/s].
    """

    def __init__(self, config: GuidanceConfig, cruise_speed: float) -> None:
        self._config = config
        self._cruise_speed = cruise_speed
        built_in = plugins.is_built_in("law", config.law)
        options = {"heading_gain": config.heading_gain} if built_in else config.law_options
        self._law = plugins.build("law", config.law, options, "yaw_rate")
        self._user_law = None if built_in else self._law  # its errors are the user's
        self.nav_constant = config.N
        self.c = 0.0 if config.c is None else config.c
        self.mode = Mode.NAVIGATE
        self.pn_start_time: float | None = None
        """When PN took over [s]."""
        self.c_at_pn_start: float | None = None
        """θR − Nσ when PN took over [rad]: the c that regulation achieved."""
        self._regulated: deque[tuple[float, float]] = deque()  # (t, error) while regulating

    def set_constants(self, nav_constant: float, c: float) -> None:
        """Change N and c (a switch of the obstacle-avoidance mode, made smooth by (42))."""
        self.nav_constant, self.c = nav_constant, c

    def resume(self, los: float, heading: float) -> None:
        """Go on after a search: c = θR − Nσ̂ (23), so the heading command starts where the
        robot points rather than where the old c, from before the goal was lost, would."""
        self.c = c_from_initial_state(heading, self.nav_constant, los)

    def start(self, t: float, los: float, heading: float, c_from_start: bool = False) -> None:
        """Begin at time ``t`` [s] with LOS angle σ(t0) and heading θR(t0) [rad]; with
        ``c_from_start`` (the goal first seen late, after a search) c is taken from (23)
        even where the scenario asks for one: that c was meant for the start's geometry."""
        if self._config.c is None or c_from_start:
            self.c = c_from_initial_state(heading, self.nav_constant, los)  # (23)
        error = wrap_to_pi(pn_heading(self.nav_constant, los, self.c) - heading)
        if abs(error) <= self._config.regulation_tolerance:
            self._begin_pn(t, los, heading)
        else:
            self.mode = Mode.REGULATE

    def _settled(self, t: float, error: float) -> bool:
        """Regulation has settled short of its tolerance: the heading error, within
        ``SETTLED_BOUND`` tolerances, has shrunk by less than a tenth of one over the last
        ``SETTLED_TIME`` (its mean size over the second half of that time against the first).
        A heading loop without integral action holds a steady error, e.g. the bias of a gyro
        over its gain, which it would never get under the tolerance."""
        tolerance = self._config.regulation_tolerance
        history = self._regulated
        history.append((t, error))
        while t - history[0][0] > SETTLED_TIME:
            history.popleft()
        if abs(error) > SETTLED_BOUND * tolerance or t - history[0][0] < 0.99 * SETTLED_TIME:
            return False
        middle = history[0][0] + 0.5 * SETTLED_TIME
        first = [abs(e) for when, e in history if when < middle]
        second = [abs(e) for when, e in history if when >= middle]
        if not first or not second:
            return False
        shrink = sum(first) / len(first) - sum(second) / len(second)
        return shrink < 0.1 * tolerance

    def _begin_pn(self, t: float, los: float, heading: float) -> None:
        self.mode = Mode.NAVIGATE
        self.pn_start_time = t
        achieved = heading - self.nav_constant * los
        self.c_at_pn_start = self.c + wrap_to_pi(achieved - self.c)  # same turn as the wanted c

    def step(
        self,
        t: float,
        los: float,
        los_rate: float,
        heading: float,
        accel_across: float = 0.0,
        range_: float = math.nan,
    ) -> GuidanceCommand:
        """The command for this tick from σ̂, σ̂̇, the measured heading θR, (for ``apn``)
        the goal's acceleration across the LOS [m/s²] and (for a user's law) the range [m]."""
        n, c = self.nav_constant, self.c
        heading_cmd = pn_heading(n, los, c)  # (24)
        if self.mode is Mode.REGULATE:
            error = wrap_to_pi(heading_cmd - heading)
            if abs(error) <= self._config.regulation_tolerance or self._settled(t, error):
                self._begin_pn(t, los, heading)
            else:
                # Turn in place toward Nσ + c; v = 0 keeps σ still for a stationary goal.
                yaw_rate = pn_yaw_rate(n, los_rate) + heading_loop(  # (21) and the loop
                    self._config.heading_gain, heading_cmd, heading
                )
                return GuidanceCommand(0.0, yaw_rate, heading_cmd, Mode.REGULATE, n, c)
        law_input = LawInput(
            t, los, los_rate, range_, heading, self._cruise_speed, n, c, accel_across
        )
        yaw_rate = (
            self._law.yaw_rate(law_input) if self._user_law is None else self._users(law_input)
        )
        return GuidanceCommand(self._cruise_speed, yaw_rate, heading_cmd, Mode.NAVIGATE, n, c)

    def _users(self, law_input: LawInput) -> float:
        """A user's law's yaw rate [rad/s]; what goes wrong in it, or a rate that is not a
        finite number, is a PluginError naming the law."""
        assert self._user_law is not None
        try:
            yaw_rate = plugins.real(plugins.call(self._user_law.yaw_rate, law_input))
        except Exception as exc:
            raise PluginError.of("guidance.law", self._config.law, exc) from exc
        if not math.isfinite(yaw_rate):
            raise PluginError("guidance.law", self._config.law, f"yaw_rate() gave {yaw_rate}")
        return yaw_rate


def navigation_config(scenario: Scenario, range0: float, los0: float) -> GuidanceConfig:
    """The guidance section, with N solved by (33) when a through point is asked for, from
    the start's range r0 [m] and LOS angle σ0 [rad]."""
    config = scenario.guidance
    if config.through_point is None:
        return config
    goal = (scenario.goal.x, scenario.goal.y)
    n = through_point_n(range0, los0, config.through_point, goal, config.c or 0.0)
    if n is None:
        raise ScenarioError(
            "scenario", "guidance.through_point", "no N ≥ 1 takes PN through that point (33)"
        )
    return config.model_copy(update={"N": n})


def starts_navigating(config: GuidanceConfig, los0: float, heading0: float) -> bool:
    """Whether PN takes over at t0 without heading regulation: the start heading θR(t0)
    satisfies (32) for the wanted c, or c is taken from the start (23)."""
    guidance = PNGuidance(config, 0.0)
    guidance.start(0.0, los0, heading0)
    return guidance.mode is Mode.NAVIGATE


def clamp(value: float, limit: float) -> float:
    """``value`` limited to ±limit."""
    return math.copysign(min(abs(value), limit), value)
