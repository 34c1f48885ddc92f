"""The tracker: perception, the obstacle model and one mode arbiter, from observations to
commands. It never sees the truth, only what an :class:`~pbtrack.env.types.Observation`
holds (under ``oracle``, that includes what assumption A4 grants)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from pbtrack.actuation.base import BaseState
from pbtrack.config.schema import Scenario
from pbtrack.env.types import Claim, Command, Observation
from pbtrack.goal.motion import GoalState
from pbtrack.guidance.avoidance import Avoidance, detour_speed_factor
from pbtrack.guidance.controller import Mode, PNGuidance, clamp, navigation_config
from pbtrack.guidance.goal_accel import GoalAcceleration
from pbtrack.guidance.laws import heading_loop
from pbtrack.guidance.safety import TwistGovernor
from pbtrack.guidance.search import arrived, search_command
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.oracle import OraclePerception
from pbtrack.stopwatch import Stopwatch
from pbtrack.tracker.identity import StaticObjects
from pbtrack.tracker.obstacle_model import ObstacleModel
from pbtrack.tracker.vision import VisionPerception

CLAIM_SIGMAS = 2.0
"""A capture is claimed when the range estimate this many standard deviations over is still
within ``CLAIM_FRACTION`` of the capture radius ..."""
CLAIM_FRACTION = 0.5
"""... : the truth ends the run as caught at the radius itself, so a claim matters only where
the estimate runs short of the truth, and then it is a false capture; it is made only deep
inside the radius (near the goal a noisy image's depth ran 0.07–0.16 m short)."""


@dataclass(frozen=True, slots=True)
class Decision:
    """What the tracker decided at one tick, and on what (for the record)."""

    mode: Mode
    estimate: LosEstimate | None
    sensed: bool  # the goal was looked for this tick (every tick under oracle; frames)
    heading: float  # commanded heading [rad]; NaN while searching
    nav_constant: float  # N in force
    c: float  # c in force [rad]
    command: Command


class Tracker:
    """Perception → estimate → mode arbiter (regulate, navigate, avoid, search) → governor.

    Args:
        scenario: a validated scenario (its perception, guidance and avoidance sections).
        stopwatch: where the time goes, stage by stage (shared with the environment).
    """

    def __init__(self, scenario: Scenario, stopwatch: Stopwatch | None = None) -> None:
        self.scenario = scenario
        self.watch = stopwatch or Stopwatch()
        robot, goal = scenario.robot, scenario.goal
        start = OraclePerception().observe(
            robot.x, robot.y, 0.0, 0.0, GoalState(goal.x, goal.y, 0.0, 0.0)
        )  # told where the goal starts, as the scenario says
        self.guidance = PNGuidance(navigation_config(scenario, start.range, start.los), robot.speed)
        vision = scenario.perception.mode == "vision"
        self.vision = VisionPerception(scenario, self.watch) if vision else None
        if self.vision is not None:
            self.vision.cue = (goal.x, goal.y)  # searched for there until first seen
        static = None
        if vision and scenario.perception.association and scenario.perception.consistency_gate:
            static = StaticObjects(goal.radius)
        if self.vision is not None:
            self.vision.static = static
        self.obstacles = ObstacleModel(scenario, self.watch, static)
        self._has_obstacles = scenario.has_obstacles
        dt = 1.0 / scenario.world.control_hz
        self.avoidance = (
            Avoidance(scenario.avoidance, self.guidance.nav_constant, dt, robot.speed)
            if scenario.avoidance.enabled and self._has_obstacles
            else None
        )
        self.governor = (
            TwistGovernor(scenario.avoidance.margin, robot.speed, dt)
            if scenario.avoidance.governor
            else None
        )
        self._goal_accel = GoalAcceleration() if scenario.guidance.law == "apn" else None
        self._started = False
        self._was_searching = False
        self._decided: tuple[Mode, float, float, float] = (Mode.NAVIGATE, math.nan, 0.0, 0.0)
        self._search_target: tuple[float, float] | None = None
        self.last: Decision | None = None

    def act(self, observation: Observation) -> Command:
        """The command for this tick."""
        if observation.tick == 0 and self.vision is not None:
            self.vision.pan = observation.pan  # where the head was pointed at the start
            self.vision.tilt = observation.tilt
        estimate = self._estimate(observation)
        self.watch.lap("perception")
        vision, state, t = self.vision, observation.odometry, observation.t
        search_after = self.scenario.perception.search_after
        searching = vision is not None and (
            estimate is None or vision.time_since_detection(t) > search_after
        )
        if self._has_obstacles:  # in every mode: the governor acts on these circles
            self.obstacles.update(observation, None if searching else estimate)
        if searching:
            decision = self._search(observation)
        else:
            assert estimate is not None
            decision = self._navigate(observation, estimate)
        speed, yaw_rate = decision
        if self.governor is not None and self.obstacles.circles:
            speed, yaw_rate = self.governor(
                speed, yaw_rate, state.x, state.y, state.yaw, self.obstacles.circles
            )
        self._was_searching = searching
        self.watch.lap("guidance")
        if vision is not None:
            if searching:  # look where the goal should be; sweep once there
                target = self._search_target
                vision.point(state, arrived(state.x, state.y, target), target)
            else:
                vision.point(state, sweep=False)
        tilts = vision is not None and self.scenario.camera.tilt_rate > 0.0
        command = Command(
            speed,
            yaw_rate,
            vision.pan if vision else 0.0,
            self._claim(estimate, searching, t),
            vision.tilt if tilts and vision else None,
        )
        mode, heading, n_now, c_now = self._decided
        sensed = vision is None or observation.frame_due
        self.last = Decision(mode, estimate, sensed, heading, n_now, c_now, command)
        return command

    def _estimate(self, observation: Observation) -> LosEstimate | None:
        if self.vision is not None:
            return self.vision.observe(observation)
        assert observation.oracle is not None
        return observation.oracle.target

    def _search(self, observation: Observation) -> tuple[float, float]:
        """Drive clear of obstacles toward where the goal should be, or turn and sweep."""
        assert self.vision is not None
        state, robot = observation.odometry, self.scenario.robot
        if self.avoidance is not None:
            self.avoidance.cancel()
        self._search_target = self.vision.predicted_goal(observation.t)
        speed, yaw_rate = search_command(
            state.x,
            state.y,
            state.yaw,
            self._search_target,
            robot.speed,
            self.scenario.guidance.heading_gain,
            self.obstacles.views,
            self.scenario.avoidance.deviation,
        )
        self._decided = (Mode.SEARCH, math.nan, self.guidance.nav_constant, self.guidance.c)
        return speed, clamp(yaw_rate, robot.max_yaw_rate)

    def _navigate(self, observation: Observation, estimate: LosEstimate) -> tuple[float, float]:
        """Regulate, then PN; around an obstacle, the avoidance mode's detour (40)–(43)."""
        guidance, state, t = self.guidance, observation.odometry, observation.t
        if not self._started:  # first seen after a search: c from (23), as on a resume
            assert self.vision is None or self.vision.frames  # this sighting's frame
            missed = self.vision is not None and len(self.vision.frames) > 1
            guidance.start(t, estimate.los, state.yaw, c_from_start=self._was_searching and missed)
            self._started = True
        elif self._was_searching:
            guidance.resume(estimate.los, state.yaw)
        accel_across = self._accel_across(t, state, estimate)
        command = guidance.step(
            t, estimate.los, estimate.los_rate, state.yaw, accel_across, estimate.range
        )
        speed, yaw_rate = command.speed, command.yaw_rate
        mode, heading, n_now, c_now = command.mode, command.heading, command.nav_constant, command.c
        avoidance = self.avoidance
        if avoidance is not None and command.mode is Mode.NAVIGATE:
            model = self.obstacles
            override = avoidance.step(
                t,
                estimate.los,
                estimate.los_rate,
                state.yaw,
                n_now,
                c_now,
                model.views,
                model.gammas,
                model.histogram,
                (state.x, state.y),
            )
            if override is not None:
                heading, n_now, c_now = override
                gain = self.scenario.guidance.heading_gain
                yaw_rate = avoidance.command_rate + heading_loop(gain, heading, state.yaw)
                if avoidance.active:
                    mode = Mode.AVOID
                    speed = command.speed * detour_speed_factor(avoidance.lag)
                else:  # passed: navigation resumes with (42)'s c
                    guidance.set_constants(n_now, c_now)
        self._decided = (mode, heading, n_now, c_now)
        return speed, clamp(yaw_rate, self.scenario.robot.max_yaw_rate)

    def _accel_across(self, t: float, state: BaseState, estimate: LosEstimate) -> float:
        """The goal's acceleration across the LOS, for ``apn`` [m/s²]; 0 for other laws."""
        if self._goal_accel is None:
            return 0.0
        x = state.x + estimate.range * math.cos(estimate.los)
        y = state.y + estimate.range * math.sin(estimate.los)
        self._goal_accel.update(t, x, y)
        return self._goal_accel.across(estimate.los)

    def _claim(self, estimate: LosEstimate | None, searching: bool, t: float) -> Claim | None:
        """Caught when the range, ``CLAIM_SIGMAS`` of its standard deviation added, is within
        ``CLAIM_FRACTION`` of the capture radius and the last frame saw the goal (a
        prediction alone claims nothing); lost when nothing has been seen for
        ``perception.lost_after``. The episode judges a claim by the truth: with the goal
        farther than the radius, it is a false capture."""
        vision, lost_after = self.vision, self.scenario.perception.lost_after
        if (
            estimate is not None
            and not searching
            and estimate.range + CLAIM_SIGMAS * estimate.range_std
            <= CLAIM_FRACTION * self.scenario.world.capture_radius
            and (vision is None or (bool(vision.frames) and vision.frames[-1].accepted))
        ):
            return "captured"
        if vision is not None and vision.time_since_detection(t) > lost_after:
            return "lost"
        return None
