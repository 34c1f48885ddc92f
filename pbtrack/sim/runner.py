"""One run of a scenario: the environment and a tracker in a loop, from the first tick to
capture, timeout, escape or loss, observed from outside.

:class:`Run` is the loop, a tick at a time: each tick it builds one :class:`Tick` record
(what the tracker saw and decided, the command, the truth beside it, judged) and hands it
to the run's observers: the trajectory recorder, the frame sinks (videos), the logs.
:func:`run_scenario` runs it to the end; ``pbtrack eval`` runs that in its workers, and the
Gymnasium env steps a :class:`Run` with a policy's commands.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from types import SimpleNamespace
from typing import Any, Protocol

import numpy as np

from pbtrack import interrupts
from pbtrack.actuation.base import BaseState
from pbtrack.closing import Closing
from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
from pbtrack.env.episode import Episode
from pbtrack.env.types import Command, Observation
from pbtrack.errors import PluginError
from pbtrack.goal.factory import make_goal_motion
from pbtrack.guidance.avoidance import Engagement, Switch
from pbtrack.guidance.controller import Mode
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.obstacles import Circle
from pbtrack.sim.judges import FitJudge, FrameJudge, frame_columns, in_true_world
from pbtrack.sim.metrics import compute_metrics
from pbtrack.sim.recorder import COLUMNS, ODOMETRY_COLUMNS, Recorder, decoy_columns
from pbtrack.sim.sinks import Ending, FrameSink, frame_context
from pbtrack.sim.tick import CameraView, Observer, ObstacleModelView, Tick
from pbtrack.stopwatch import Stopwatch
from pbtrack.tracker.frames import FrameSeen
from pbtrack.tracker.tracker import Decision, Tracker
from pbtrack.world import World

log = logging.getLogger(__name__)


LogFactory = Callable[[Episode], Observer]
"""Makes one of a run's observers (a log) from its episode, once it is reset."""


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
    by the recorder, the evaluation, the frame sinks and the logs.

    Args:
        scenario: a validated scenario.
        world: a world to reuse (one PyBullet client per process); a new one by default.
        sinks: receivers of every camera frame (video, PNG frames); vision mode only.
        logs: makers of the run's other observers (an MCAP file), each called once the
            episode is reset; every one is closed when the run ends, however it ends.
        tracker: any object with ``act(observation) -> Command`` (:class:`Policy`); pbtrack's
            own :class:`Tracker` by default. The trajectory records its commands, with NaN
            where pbtrack's tracker records its estimate and guidance; the frame sinks and
            the logs need pbtrack's own.

    Raises:
        TypeError: ``tracker`` has no ``act``, or gives something other than a Command.
        ValueError: sinks or logs asked of a tracker of one's own.
    """
    with Run(scenario, world, tracker=tracker, sinks=sinks, logs=logs) as run:
        try:
            observation = run.reset()
            while not run.done:
                observation = run.step(run.act(observation))
                interrupts.check()  # a Ctrl-C that Python swallowed stops the run too
        except PluginError as exc:
            exc.source = scenario.name
            raise
        return run.result()


class Run(Closing):
    """A run, a tick at a time: its episode, its tracker, and the observers of each tick.

    ``reset()`` starts the episode; each ``step(command)`` records the tick (the command
    is what the robot is given: the tracker's own, from ``act``, or another's) and moves
    the episode on; ``result()`` gives the :class:`RunResult` once it is ``done``.

    Args:
        scenario: a validated scenario.
        world: a world to reuse; a new one by default.
        tracker: a tracker of one's own (:class:`Policy`); pbtrack's :class:`Tracker` by
            default.
        sinks: receivers of every camera frame (pbtrack's tracker only).
        logs: makers of the run's other observers (pbtrack's tracker only).
        whole_frames: pbtrack's tracker keeps each frame's whole view, not only its window
            (as a video, a dataset or a rendering env needs).
        record: build the tick records and the result (False: the episode and the tracker
            alone, as fast as they go).
        end_on_collision: a new contact with an obstacle ends the episode (the task's rule:
            see :class:`Episode`).
    """

    def __init__(
        self,
        scenario: Scenario,
        world: World | None = None,
        *,
        tracker: Policy | None = None,
        sinks: Sequence[FrameSink] = (),
        logs: Sequence[LogFactory] = (),
        whole_frames: bool = False,
        record: bool = True,
        end_on_collision: bool = False,
    ) -> None:
        if tracker is not None and not callable(getattr(tracker, "act", None)):
            raise TypeError(
                f"the tracker, {type(tracker).__name__}, has no act(observation) method"
            )
        if tracker is not None and not isinstance(tracker, Tracker) and (sinks or logs):
            raise ValueError("videos, frames and logs read pbtrack's own Tracker: run without them")
        self.wall_start = time.perf_counter()
        self.watch = Stopwatch()
        self.episode = Episode(scenario, world, self.watch, end_on_collision)
        try:
            self.tracker: Policy = Tracker(scenario, self.watch) if tracker is None else tracker
        except BaseException:  # a user's law that cannot be built: the world goes too
            self.episode.close()
            raise
        self.own = self.tracker if isinstance(self.tracker, Tracker) else None
        """pbtrack's own tracker (None: a tracker of one's own)."""
        self._sinks, self._logs, self._record = tuple(sinks), tuple(logs), record
        self._whole_frames = whole_frames or bool(sinks)
        self.observers: list[Observer] = []
        self.observation: Observation | None = None
        self.last_tick: Tick | None = None
        """The tick recorded last."""

    # -- lifetime ----------------------------------------------------------------------------

    def close(self) -> None:
        """Close every observer, then the episode (its world, if its own)."""
        try:
            self._close_observers()
        finally:
            self.episode.close()

    def _close_observers(self) -> None:
        observers, self.observers = self.observers, []
        for observer in observers:
            observer.close()

    # -- the loop ----------------------------------------------------------------------------
    def reset(self) -> Observation:
        """Start the episode; observe its first tick."""
        own, scenario = self.own, self.episode.scenario
        if own is not None and own.vision is not None:
            own.vision.whole_frames = self._whole_frames
        self._close_observers()
        observation = self.episode.reset()
        if own is None and callable(getattr(self.tracker, "reset", None)):
            self.tracker.reset()  # type: ignore[attr-defined]
        self._judge = _TickJudge(self.episode, own) if self._record else None
        self._finished = False  # the frame sinks are told how the run ended once
        self.observers = [make(self.episode) for make in self._logs]
        if own is not None and own.vision is not None and self._wants_whole_frames():
            own.vision.whole_frames = True
        log.info(
            "%s: seed %d, %d obstacles", scenario.name, scenario.seed, len(self.episode.obstacles)
        )
        self.observation = observation
        return observation

    def _wants_whole_frames(self) -> bool:
        return any(getattr(observer, "whole_frames", False) for observer in self.observers)

    @property
    def done(self) -> bool:
        return self.episode.done

    def act(self, observation: Observation | None = None) -> Command:
        """The tracker's command for this tick's observation.

        Raises:
            TypeError: a tracker of one's own gave something other than a Command.
        """
        command = self.tracker.act(observation or self.observation)  # type: ignore[arg-type]
        if self.own is None and not isinstance(command, Command):
            raise TypeError(
                f"{type(self.tracker).__name__}.act() gave {type(command).__name__}, "
                "not a pbtrack.Command"
            )
        return command

    def step(self, command: Command) -> Observation:
        """Record this tick with ``command``, the robot's, then move the episode on."""
        self.record(command)
        self.observation = self.episode.step(command)
        return self.observation

    def record(self, command: Command) -> Tick | None:
        """Build this tick's record with ``command`` and hand it to the observers (without
        moving the episode: ``step`` does both)."""
        if self._judge is None or self.observation is None:
            return None
        tick = self._judge.tick(self.observation, command)
        watch = self.watch
        watch.lap("evaluation")  # the tick's truth, judged (a run with no video has no lap)
        if tick.camera is not None and tick.camera.image is not None and self._sinks:
            context = frame_context(tick)
            for sink in self._sinks:
                sink.write(context)
            watch.lap("video")
        self._judge.record_row(tick)
        if self.observers:
            watch.lap("record")
            for observer in self.observers:
                observer.on_tick(tick)
            watch.lap("log")
        self.last_tick = tick
        return tick

    def result(self, end_reason: str | None = None) -> RunResult:
        """The run's result; ``end_reason`` when something other than the episode ended it
        (the episode's own reason by default). The frame sinks are told how it ended first
        (once)."""
        assert self._judge is not None, "a Run made with record=False has no result"
        outcome = end_reason or self.episode.end_reason or "timeout"
        if not self._finished:
            self._finished = True
            self._finish_sinks(outcome)
        result = self._judge.result(self.wall_start, outcome)
        m, episode = result.metrics, self.episode
        log.info(
            "%s: %s at t = %.2f s after %d ticks, in %.2f s of wall time",
            episode.scenario.name,
            m["end_reason"],
            m["sim_time"],
            episode.tick + 1,
            m["wall_time_s"],
        )
        return result

    def _finish_sinks(self, outcome: str) -> None:
        """Tell each frame sink that has ``finish`` how the run ended, and show it the final
        tick where the last frame it was given is not of that tick."""
        finishing = [getattr(sink, "finish", None) for sink in self._sinks]
        if self._judge is None or self.last_tick is None or not any(map(callable, finishing)):
            return
        self.watch.lap("record")
        ending = self._judge.ending(self.last_tick, outcome)
        for finish in finishing:
            if callable(finish):
                finish(ending)
        self.watch.lap("video")


def fitted_circles(
    tracker: Tracker, odometry: BaseState, base: BaseState, dead_reckoned: bool
) -> tuple[Circle, ...]:
    """The tracker's obstacle circles where they lie in the true world: as it has them, or,
    when it dead-reckons, moved from its odometry's world around the robot's true pose."""
    circles = tracker.obstacles.circles
    return tuple(in_true_world(circles, odometry, base) if dead_reckoned else circles)


class _TickJudge:
    """Builds each tick's record from the episode's truth and what pbtrack's tracker holds
    (frames against the truth, fitted circles against the true cylinders), and keeps the
    run's trajectory."""

    def __init__(self, episode: Episode, tracker: Tracker | None) -> None:
        self._episode, self._own = episode, tracker
        self._dead_reckoned = episode.dead_reckoning is not None
        names = COLUMNS + ODOMETRY_COLUMNS if self._dead_reckoned else COLUMNS
        self._recorder = Recorder(names + decoy_columns(len(episode.decoys)))
        self._frames = FrameJudge(episode.world, episode.scenario)
        self._fits = FitJudge(episode.obstacles)  # the episode is reset: its obstacles drawn

    def tick(self, observation: Observation, command: Command) -> Tick:
        episode, own, watch = self._episode, self._own, self._episode.watch
        truth = episode.truth()
        if own is None:
            return Tick(observation, command, truth, _POLICY)
        state, model = truth.base, own.obstacles
        in_world: tuple[Circle, ...] = ()
        if model.fitted:
            in_world = fitted_circles(own, observation.odometry, state, self._dead_reckoned)
            self._fits.judge(in_world, state.x, state.y)
            watch.lap("evaluation")
        elif model.last_scan is not None:
            in_world = fitted_circles(own, observation.odometry, state, self._dead_reckoned)
        camera, vision = None, own.vision
        if vision is not None and observation.frame_due:
            record = self._frames.judge(vision.frames[-1], *episode.frame_truth())  # when taken
            watch.lap("evaluation")
            camera = CameraView(
                vision.last_frame,
                vision.frames[-1],
                vision.last_detection,
                vision.last_window,
                vision.intrinsics,
                vision.pan,
                record,
            )
        obstacles = None
        if episode.obstacles or episode.decoys:
            obstacles = ObstacleModelView(
                model.fitted,
                tuple(model.circles),
                in_world,
                model.gammas,
                model.histogram,
                model.last_scan,
            )
        assert own.last is not None
        return Tick(observation, command, truth, own.last, camera, obstacles)

    def record_row(self, tick: Tick) -> None:
        truth, decision, command = tick.truth, tick.decision, tick.command
        assert decision is not None
        state, estimate, goal = truth.base, decision.estimate, truth.goal
        odometry = tick.observation.odometry
        extra = (odometry.x, odometry.y, odometry.yaw) if self._dead_reckoned else ()
        decoys = tuple(value for decoy in truth.decoys for value in (decoy.x, decoy.y))
        self._recorder.append(
            tick.t,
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
            *decoys,
        )

    def ending(self, tick: Tick, outcome: str) -> Ending:
        """How the run ended, with ``tick``, the final one: its view rendered now where the
        last camera frame is not of it (between camera frames, or a frame that came late)."""
        episode, observation = self._episode, tick.observation
        fresh = tick.camera is not None and observation.frame_tick in (None, observation.tick)
        final = None
        if not fresh and tick.decision is not None and episode.camera is not None:
            final = frame_context(replace(tick, camera=self._view_now(tick)))
        radius = episode.scenario.world.capture_radius
        return Ending(outcome, tick.t, tick.truth.target.range, radius, final)

    def _view_now(self, tick: Tick) -> CameraView:
        """The camera's whole view at ``tick`` (the world as it is now, the run over), judged
        against the truth as a frame that no perception looked at."""
        camera, vision = self._episode.camera, self._own.vision if self._own else None
        assert camera is not None and vision is not None
        frame, pose = camera.render_now(), camera.pose()
        nan, pan = math.nan, tick.observation.pan
        seen = FrameSeen(tick.t, 0, False, False, nan, nan, 0.0, nan, nan, nan, pan, 1.0, *pose)
        record = self._frames.judge(seen, tick.truth.goal, tick.truth.base, pose, keep=False)
        intrinsics = vision.intrinsics
        return CameraView(frame, seen, None, None, intrinsics, tick.command.pan, record)

    def result(self, wall_start: float, end_reason: str) -> RunResult:
        episode, own = self._episode, self._own
        tracker = own if own is not None else _BLIND
        trajectory = self._recorder.columns()
        frames = frame_columns(self._frames.records) if tracker.vision is not None else None
        metrics = compute_metrics(
            trajectory,
            end_reason=end_reason,
            collisions=episode.collisions,
            wall_time=time.perf_counter() - wall_start,
            pn_start_time=tracker.guidance.pn_start_time,
            c_at_pn_start=tracker.guidance.c_at_pn_start,
            frames=frames,
        )
        metrics["capture_radius"] = episode.scenario.world.capture_radius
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


_POLICY = Decision(Mode.POLICY, None, False, math.nan, math.nan, math.nan, None)  # type: ignore[arg-type]
"""What a tracker of one's own is recorded as deciding: no estimate or guidance of its own
that pbtrack can read (NaN in the trajectory)."""

_BLIND: Any = SimpleNamespace(
    vision=None,
    avoidance=None,
    governor=None,
    obstacles=SimpleNamespace(scans=0),
    guidance=SimpleNamespace(pn_start_time=None, c_at_pn_start=None),
)
"""What the result reads of pbtrack's tracker, for a tracker of one's own."""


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
