"""One run of a scenario: the environment and the tracker in a loop, from the first tick to
capture, timeout, escape or loss, observed from outside by the recorder and the evaluation."""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Protocol

import numpy as np

from pbtrack.actuation.base import BaseState
from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
from pbtrack.env.episode import Episode
from pbtrack.env.types import Command, Observation
from pbtrack.errors import PluginError
from pbtrack.goal.factory import make_goal_motion
from pbtrack.goal.motion import GoalState
from pbtrack.guidance.avoidance import Engagement, Switch
from pbtrack.guidance.controller import Mode
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.obstacles import Circle
from pbtrack.sim.evaluation import (
    FitJudge,
    FrameJudge,
    FrameRecord,
    frame_columns,
    in_true_world,
)
from pbtrack.sim.metrics import compute_metrics
from pbtrack.sim.recorder import COLUMNS, ODOMETRY_COLUMNS, Recorder
from pbtrack.stopwatch import Stopwatch
from pbtrack.tracker.tracker import Decision, Tracker
from pbtrack.tracker.vision import VisionPerception
from pbtrack.world import World

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FrameContext:
    """What a frame sink is given at each camera frame: the frame (in ``vision``), what the
    tracker made of it, and the truth beside it."""

    t: float  # [s]
    vision: VisionPerception  # the frame in ``last_frame``, its blob and window
    state: BaseState  # the robot's true pose
    goal: GoalState  # the goal's true state
    estimate: LosEstimate | None  # the tracker's σ̂ and r̂ (None while it has none)
    mode: str  # the guidance mode
    record: FrameRecord  # the frame judged against the truth (u_true, v_true, ...)
    odometry: BaseState  # the robot's pose as it believes it (σ̂ is taken from it)
    circles: tuple[Circle, ...] = ()  # obstacle circles fitted to lidar, in the true world


class FrameSink(Protocol):
    """Receives each camera frame of a vision run (a video or PNG writer)."""

    def write(self, frame: FrameContext) -> None: ...


class RunLogger(Protocol):
    """Writes a run's log as it goes (``--log mcap``): called once a tick, after the tracker
    has acted, with the command the robot is given and the frame judged then (if one was)."""

    def tick(
        self, observation: Observation, command: Command, frame: FrameRecord | None
    ) -> None: ...

    def close(self) -> None: ...


LogFactory = Callable[[Episode, Tracker], RunLogger]
"""Makes a run's logger from its episode (reset) and tracker."""


class Policy(Protocol):
    """A tracker of one's own for :func:`run_scenario`: ``act(observation) -> Command``
    each tick, and ``reset()``, where it has one, before the first."""

    def act(self, observation: Observation) -> Command: ...


@dataclass(frozen=True)
class RunResult:
    """Everything a run produced."""

    scenario: Scenario
    trajectory: dict[str, np.ndarray]
    metrics: dict[str, Any]
    frames: dict[str, np.ndarray] | None = None
    """Per camera frame: what vision saw against the truth (vision mode only)."""
    obstacles: tuple[CylinderObstacle | BoxObstacle, ...] = ()
    """The obstacles of the run (a drawn field included)."""
    switches: tuple[Switch, ...] = ()
    """Each change of N by the avoidance mode, with (42)'s c."""
    engagement: Engagement | None = None
    """The polar histogram when avoidance first engaged."""


def run_scenario(
    scenario: Scenario,
    world: World | None = None,
    sinks: Sequence[FrameSink] = (),
    logs: Sequence[LogFactory] = (),
    tracker: Policy | None = None,
) -> RunResult:
    """Run ``scenario`` to its end: an :class:`Episode` and a tracker in a loop, observed
    by the recorder, the evaluation and the frame sinks.

    Args:
        scenario: a validated scenario.
        world: a world to reuse (one PyBullet client per process); a new one by default.
        sinks: receivers of every camera frame (video, PNG frames); vision mode only.
        logs: makers of the run's loggers (an MCAP file), each called once the episode is
            reset; every logger is closed when the run ends, however it ends.
        tracker: any object with ``act(observation) -> Command`` (:class:`Policy`); pbtrack's
            own :class:`Tracker` by default. The trajectory records its commands, with NaN
            where pbtrack's tracker records its estimate and guidance; the frame sinks and
            the logs need pbtrack's own.

    Raises:
        TypeError: ``tracker`` has no ``act``, or gives something other than a Command.
        ValueError: sinks or logs asked of a tracker of one's own.
    """
    wall_start = time.perf_counter()
    watch = Stopwatch()
    if tracker is not None and not callable(getattr(tracker, "act", None)):
        raise TypeError(f"the tracker, {type(tracker).__name__}, has no act(observation) method")
    if tracker is not None and not isinstance(tracker, Tracker) and (sinks or logs):
        raise ValueError("videos, frames and logs read pbtrack's own Tracker: run without them")
    with Episode(scenario, world, watch) as episode:
        if tracker is None:
            tracker = Tracker(scenario, watch)
        elif callable(getattr(tracker, "reset", None)):
            tracker.reset()
        own = tracker if isinstance(tracker, Tracker) else None
        if own is not None and own.vision is not None:
            own.vision.whole_frames = bool(sinks)  # a video shows the whole view
        loggers: list[RunLogger] = []
        try:
            observation = episode.reset()
            loggers += [make(episode, tracker) for make in logs]
            observer = RunObserver(episode, tracker, sinks, loggers)
            log.info(
                "%s: seed %d, %d obstacles", scenario.name, scenario.seed, len(episode.obstacles)
            )
            while not episode.done:
                command = tracker.act(observation)
                if own is None and not isinstance(command, Command):
                    raise TypeError(
                        f"{type(tracker).__name__}.act() gave {type(command).__name__}, "
                        "not a pbtrack.Command"
                    )
                observer.after_act(observation, command)
                observation = episode.step(command)
        except PluginError as exc:
            exc.source = scenario.name
            raise
        finally:
            for logger in loggers:
                logger.close()
        result = observer.result(wall_start)
        m = result.metrics
        log.info(
            "%s: %s at t = %.2f s after %d ticks, in %.2f s of wall time",
            scenario.name,
            m["end_reason"],
            m["sim_time"],
            episode.tick + 1,
            m["wall_time_s"],
        )
        return result


def fitted_circles(
    tracker: Tracker, odometry: BaseState, base: BaseState, dead_reckoned: bool
) -> tuple[Circle, ...]:
    """The tracker's obstacle circles where they lie in the true world: as it has them, or,
    when it dead-reckons, moved from its odometry's world around the robot's true pose."""
    circles = tracker.obstacles.circles
    return tuple(in_true_world(circles, odometry, base) if dead_reckoned else circles)


class RunObserver:
    """Watches a run from outside: one trajectory row per tick, frames against the truth,
    fitted circles against the true cylinders, and the frame sinks. ``after_act`` is called
    once a tick, after the tracker has acted and before the episode steps, with the command
    that the robot is given (the tracker's own, or a policy's in the Gymnasium env)."""

    def __init__(
        self,
        episode: Episode,
        tracker: Tracker | Policy,
        sinks: Sequence[FrameSink],
        loggers: Sequence[RunLogger] = (),
    ) -> None:
        self._episode, self._sinks = episode, sinks
        self._tracker = tracker if isinstance(tracker, Tracker) else _Blind()
        self._loggers = loggers
        self._dead_reckoned = episode.dead_reckoning is not None
        self._recorder = Recorder(COLUMNS + ODOMETRY_COLUMNS if self._dead_reckoned else COLUMNS)
        self._frames = FrameJudge(episode.world, episode.scenario)
        self._fits = FitJudge(episode.obstacles)  # the episode is reset: its obstacles drawn

    def after_act(self, observation: Observation, command: Command) -> None:
        episode, tracker, watch = self._episode, self._tracker, self._episode.watch
        truth, vision = episode.truth(), tracker.vision
        state = truth.base
        if tracker.obstacles.fitted:
            circles = fitted_circles(tracker, observation.odometry, state, self._dead_reckoned)
            self._fits.judge(circles, state.x, state.y)
            watch.lap("evaluation")
        frame = None
        if vision is not None and observation.frame_due:
            frame = self._frames.judge(vision.frames[-1], *episode.frame_truth())  # when taken
            watch.lap("evaluation")
            if vision.last_frame is not None and self._sinks:
                watch.lap("perception")
                circles = ()  # under the oracle the tracker's circles are the true geometry
                if tracker.obstacles.last_scan is not None:
                    circles = fitted_circles(
                        tracker, observation.odometry, state, self._dead_reckoned
                    )
                context = FrameContext(
                    observation.t,
                    vision,
                    state,
                    truth.goal,
                    self._decision.estimate,
                    self._decision.mode.value,
                    frame,
                    observation.odometry,
                    circles,
                )
                for sink in self._sinks:
                    sink.write(context)
        watch.lap("video")
        self._record(observation, command)
        if self._loggers:
            watch.lap("record")
            for logger in self._loggers:
                logger.tick(observation, command, frame)
            watch.lap("log")

    @property
    def _decision(self) -> Decision:
        assert self._tracker.last is not None
        return self._tracker.last

    def _record(self, observation: Observation, command: Command) -> None:
        truth, decision = self._episode.truth(), self._decision
        state, estimate, goal = truth.base, decision.estimate, truth.goal
        odometry = observation.odometry
        extra = (odometry.x, odometry.y, odometry.yaw) if self._dead_reckoned else ()
        self._recorder.append(
            observation.t,
            decision.mode.value,
            state.x,
            state.y,
            state.yaw,
            state.speed,
            state.yaw_rate,
            command.speed,
            command.yaw_rate,
            goal.x,
            goal.y,
            goal.heading,
            truth.target.range,
            math.nan if estimate is None else estimate.range,
            truth.target.los,
            math.nan if estimate is None else estimate.los,
            truth.target.los_rate,
            math.nan if estimate is None else estimate.los_rate,
            decision.heading,
            decision.nav_constant,
            decision.c,
            _detected(estimate, decision.sensed),
            truth.min_clearance,
            *extra,
        )

    def result(self, wall_start: float, end_reason: str | None = None) -> RunResult:
        """The run's result; ``end_reason`` when something other than the episode ended it
        (the episode's own reason by default)."""
        episode, tracker = self._episode, self._tracker
        trajectory = self._recorder.columns()
        frames = frame_columns(self._frames.records) if tracker.vision is not None else None
        metrics = compute_metrics(
            trajectory,
            end_reason=end_reason or episode.end_reason or "timeout",
            collisions=episode.collisions,
            wall_time=time.perf_counter() - wall_start,
            pn_start_time=tracker.guidance.pn_start_time,
            c_at_pn_start=tracker.guidance.c_at_pn_start,
            frames=frames,
        )
        episode.watch.lap("record")
        if episode.delays_frames:
            metrics["frames_dropped"] = episode.frames_dropped
        avoidance = tracker.avoidance
        if episode.obstacles:
            in_avoidance = trajectory["mode"] == "avoid"
            metrics["time_in_avoidance"] = float(np.sum(in_avoidance) * episode.dt)
            metrics["avoidance_switches"] = 0 if avoidance is None else len(avoidance.switches)
            metrics["scans"] = tracker.obstacles.scans
            governor = tracker.governor
            metrics["back_offs"] = 0 if governor is None else governor.back_offs
            metrics.update(self._fits.metrics())
        totals = episode.watch.totals
        metrics["stage_seconds"] = dict(sorted(totals.items(), key=lambda kv: -kv[1]))
        return RunResult(
            episode.scenario,
            trajectory,
            metrics,
            frames,
            obstacles=episode.obstacles,
            switches=tuple(avoidance.switches) if avoidance else (),
            engagement=avoidance.first if avoidance else None,
        )


class _Blind:
    """What the observer reads of pbtrack's own tracker, for a tracker of one's own: no
    vision, no obstacle model, no estimate or guidance to record (NaN in the trajectory)."""

    vision = None
    avoidance = None
    governor = None
    obstacles = SimpleNamespace(fitted=False, last_scan=None, scans=0, circles=())
    guidance = SimpleNamespace(pn_start_time=None, c_at_pn_start=None)
    last = Decision(Mode.POLICY, None, False, math.nan, math.nan, math.nan, None)  # type: ignore[arg-type]


def _detected(estimate: LosEstimate | None, sensed: bool) -> float:
    """``detected`` of a tick: 1 or 0 where the goal was looked for (every tick under the
    oracle, camera frames under vision), NaN between camera frames."""
    if not sensed:
        return math.nan
    return 1.0 if estimate is not None and estimate.detected else 0.0


run = run_scenario
"""``pbtrack.run(scenario)``: the public name of :func:`run_scenario`."""


def goal_path(scenario: Scenario, samples: int = 2000) -> np.ndarray:
    """The goal's positions over the scenario's duration (n × 2) [m], as the run will see them."""
    motion = make_goal_motion(
        scenario.goal, np.random.default_rng(scenario.seed), horizon=scenario.world.duration + 1.0
    )
    times = np.linspace(0.0, scenario.world.duration, samples)
    return np.array([motion.state(float(t))[:2] for t in times])
