"""The environment: the world, the robot base, the goal's motion, the sensors, contacts and
clearance, and when an episode ends. It decides nothing for the robot."""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import TracebackType

import numpy as np

from pbtrack.actuation.base import Base, BaseState
from pbtrack.actuation.kinematic import KinematicBase
from pbtrack.actuation.skid_steer import SkidSteerBase, identify_effective_track
from pbtrack.angles import wrap_to_pi
from pbtrack.config.appearance import APPEARANCE_STREAM, FIELD_COLOR_STREAM, obstacle_color
from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
from pbtrack.env.types import Command, Observation, OracleView, Truth
from pbtrack.errors import ScenarioError
from pbtrack.goal.motion import GoalMotion, GoalState
from pbtrack.guidance.controller import navigation_config, starts_navigating
from pbtrack.guidance.laws import pn_heading
from pbtrack.perception.oracle import OraclePerception
from pbtrack.sensors.camera import Camera, CapturedView, load_egl
from pbtrack.sensors.lidar import Lidar
from pbtrack.sim.goal_factory import make_goal_motion
from pbtrack.sim.stopwatch import Stopwatch
from pbtrack.world import World
from pbtrack.world.distractors import DISTRACTOR_STREAM, draw_distractors
from pbtrack.world.obstacle_field import draw_obstacle_field


def scenario_obstacles(scenario: Scenario) -> tuple[CylinderObstacle | BoxObstacle, ...]:
    """The scenario's obstacles, with its random field and its distractors drawn from the
    seed: what every episode of it holds."""
    robot, goal = scenario.robot, scenario.goal
    starts = [(robot.x, robot.y), (goal.x, goal.y)]
    obstacles = list(scenario.obstacles)
    source = scenario.name or "scenario"
    if scenario.obstacle_field is not None:
        try:
            field = draw_obstacle_field(
                scenario.obstacle_field, np.random.default_rng([scenario.seed, 2]), starts
            )
        except ValueError as exc:
            problem = str(exc).split(": ", 1)[-1]
            raise ScenarioError(
                source, "obstacle_field", f"{problem} (seed {scenario.seed})"
            ) from None
        if scenario.world.appearance == "randomize":  # a field's colours are never written
            rng = np.random.default_rng([scenario.seed, APPEARANCE_STREAM, FIELD_COLOR_STREAM])
            field = [o.model_copy(update={"color": obstacle_color(rng, goal.color)}) for o in field]
        obstacles += field
    if scenario.world.distractors is not None:
        try:
            obstacles += draw_distractors(
                scenario.world.distractors,
                np.random.default_rng([scenario.seed, DISTRACTOR_STREAM]),
                *starts,
                goal.color,
                obstacles,
            )
        except ValueError as exc:
            problem = str(exc).split(": ", 1)[-1]
            raise ScenarioError(
                source, "world.distractors", f"{problem} (seed {scenario.seed})"
            ) from None
    return tuple(obstacles)


@dataclass(frozen=True)
class _Capture:
    """A frame in flight from the camera to the tracker."""

    view: CapturedView  # the scene it shows
    goal: GoalState  # the goal then
    odometry: BaseState  # the robot's then
    due: int  # arrives at this tick

    @property
    def tick(self) -> int:
        """Captured at this control tick."""
        return self.view.tick


class Episode:
    """One episode of a scenario in a PyBullet world.

    ``reset()`` builds the world and gives the first :class:`Observation`; each
    ``step(command)`` ends the episode (``done``, ``end_reason``) or moves it one control
    period on and gives the next. :meth:`truth` is for evaluation only.

    Args:
        scenario: a validated scenario.
        world: a world to reuse (one PyBullet client per process); its own by default.
        stopwatch: where the time goes, stage by stage (shared with a tracker).
    """

    def __init__(
        self, scenario: Scenario, world: World | None = None, stopwatch: Stopwatch | None = None
    ) -> None:
        self.scenario = scenario
        self._own_world = world is None
        self.world = World() if world is None else world
        self.watch = stopwatch or Stopwatch()
        self.dt = 1.0 / scenario.world.control_hz  # [s]
        self.last_tick = round(scenario.world.duration * scenario.world.control_hz)
        self.obstacles: tuple[CylinderObstacle | BoxObstacle, ...] = ()
        self.camera: Camera | None = None
        self.lidar: Lidar | None = None
        self.collisions = 0
        self.done = False
        self.end_reason: str | None = None
        self.tick = 0
        self._touching: set[int] = set()

    # -- lifetime ------------------------------------------------------------------------
    def close(self) -> None:
        if self._own_world:
            self.world.close()

    def __enter__(self) -> Episode:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # -- the episode ---------------------------------------------------------------------
    def reset(self) -> Observation:
        """Build the world for the scenario, place robot and goal, and observe tick 0."""
        scenario, world = self.scenario, self.world
        rng = np.random.default_rng(scenario.seed)
        self.goal_motion: GoalMotion = make_goal_motion(
            scenario.goal, rng, horizon=scenario.world.duration + 1.0
        )
        self.obstacles = scenario_obstacles(scenario)
        vision = scenario.perception.mode == "vision"
        if vision and scenario.camera.renderer == "egl":
            load_egl(world)  # before the bodies: the plugin draws only shapes made after it
        world.build(scenario, obstacles=list(self.obstacles))
        self.base = self._make_base()
        self._oracle = OraclePerception()
        self.camera = Camera(world, scenario.camera, scenario.seed) if vision else None
        self.lidar = (
            Lidar(world, scenario.lidar, np.random.default_rng([scenario.seed, 1]))
            if vision
            else None
        )
        robot = scenario.robot
        start = self.goal_motion.state(0.0)
        first = self._oracle.observe(robot.x, robot.y, 0.0, 0.0, start)
        guidance = navigation_config(scenario, first.range, first.los)
        c = 0.0 if guidance.c is None else guidance.c
        yaw = pn_heading(guidance.N, first.los, c) if robot.yaw == "aligned" else robot.yaw
        # PN from t0 means already moving at vR, as the paper assumes; otherwise at rest.
        moving = starts_navigating(guidance, first.los, yaw)
        self.base.reset(robot.x, robot.y, yaw, robot.speed if moving else 0.0)
        self.pan = 0.0
        if self.camera is not None and scenario.camera.initial_pan == "goal":
            self.pan = self._bearing_from_camera(self.base.state(), start.x, start.y)
        elif self.camera is not None:
            self.pan = scenario.camera.initial_pan
        camera = scenario.camera
        self.delays_frames = vision and bool(camera.latency or camera.jitter or camera.drop_rate)
        """Frames arrive late or never (``camera.latency``, ``jitter`` or ``drop_rate``)."""
        self._in_flight: list[_Capture] = []
        self._delivered: _Capture | None = None
        self.frames_dropped = 0
        self.tick, self.done, self.end_reason = 0, False, None
        self.collisions, self._touching = 0, set()
        self.watch.lap("setup")
        return self._observe()

    def step(self, command: Command) -> Observation:
        """End the episode where this tick ends it; otherwise apply ``command`` for one control
        period and observe the next tick."""
        if self.done:
            raise RuntimeError("the episode is over; reset() starts another")
        self.pan = command.pan
        reason = self._end_reason(command)
        if reason is not None:
            self.done, self.end_reason = True, reason
            return self._last
        self.watch.lap("record")
        self.base.advance(command.speed, command.yaw_rate)
        if self.scenario.robot.actuation == "dynamic" and self.world.obstacle_ids:
            self._count_contacts(self.world.obstacles_in_contact())
        self.watch.lap("physics")
        self.tick += 1
        return self._observe()

    def truth(self) -> Truth:
        """The goal, the true LOS and range, and the clearance at this tick."""
        return self._truth

    # -- inside a tick -------------------------------------------------------------------
    def _observe(self) -> Observation:
        tick, scenario = self.tick, self.scenario
        t = tick * self.dt
        state = self.base.state()
        goal = self.goal_motion.state(t)
        self.world.set_goal_position(goal.x, goal.y)
        target = self._oracle.observe(state.x, state.y, state.yaw, state.speed, goal)
        frame_due = self.camera is not None and tick % self._every(scenario.camera.rate_hz) == 0
        if frame_due:
            assert self.camera is not None
            self.camera.set_pan(self.pan)
            self.camera.begin_frame(tick)
        delivered = self._deliver(frame_due, state, goal) if self.delays_frames else None
        if self.delays_frames:
            frame_due = delivered is not None
        self.watch.lap("world")
        min_clearance = math.inf
        if self.world.obstacle_ids:
            min_clearance, overlapping = self.world.clearance()
            if scenario.robot.actuation != "dynamic":  # no contact solver: touching is overlap
                self._count_contacts(overlapping)
            self.watch.lap("evaluation")
        self._truth = Truth(goal, target, min_clearance)
        oracle = None if self.camera is not None else OracleView(target, self.obstacles)
        self._last = Observation(
            tick=tick,
            t=t,
            odometry=state,
            pan=self.pan,
            camera=self.camera,
            frame_due=frame_due,
            lidar=self.lidar,
            scan_due=tick % self._every(scenario.lidar.rate_hz) == 0,
            oracle=oracle,
            frame_tick=None if delivered is None else delivered.tick,
            frame_t=None if delivered is None else delivered.tick * self.dt,
            frame_odometry=None if delivered is None else delivered.odometry,
            frame_pan=None if delivered is None else delivered.view.pan,
        )
        return self._last

    def _deliver(self, captured: bool, state: BaseState, goal: GoalState) -> _Capture | None:
        """A camera with latency, jitter or drops: the frame captured now (if one is) is put
        in flight, to arrive ``latency`` plus up to ``jitter`` later unless it is dropped;
        the newest frame arriving now is delivered, and any older one that arrives with it or
        after it is dropped."""
        camera, config = self.camera, self.scenario.camera
        assert camera is not None
        if captured:
            rng = np.random.default_rng([self.scenario.seed, 4, self.tick])
            dropped = rng.random() < config.drop_rate
            delay = config.latency + rng.random() * config.jitter
            if dropped:
                self.frames_dropped += 1
            else:
                due = self.tick + round(delay / self.dt)
                base = self.world.base_pose()
                view = CapturedView(self.tick, camera.pose(), base, self.pan, (goal.x, goal.y))
                self._in_flight.append(_Capture(view, goal, state, due))
        arriving = [c for c in self._in_flight if c.due <= self.tick]
        self._in_flight = [c for c in self._in_flight if c.due > self.tick]
        newest = max(arriving, key=lambda c: c.tick, default=None)
        last = self._delivered
        if newest is not None and last is not None and newest.tick < last.tick:
            newest = None  # overtaken by a later frame
        self.frames_dropped += len(arriving) - (newest is not None)
        if newest is not None:
            self._delivered = newest
        camera.deliver(None if newest is None else newest.view)
        return newest

    def frame_truth(self) -> tuple[GoalState, BaseState]:
        """The goal and the robot when the frame due now was captured (for evaluation)."""
        delivered = self._delivered
        if self._last.frame_tick is not None and delivered is not None:  # a late frame
            return delivered.goal, delivered.odometry
        return self._truth.goal, self._last.odometry

    def _end_reason(self, command: Command) -> str | None:
        if command.claim == "captured":
            return "captured"
        if self._truth.target.range > self.scenario.world.escape_range:
            return "escaped"
        if command.claim == "lost":
            return "lost"
        if self.tick == self.last_tick:
            return "timeout"
        return None

    def _every(self, rate_hz: int) -> int:
        return self.scenario.world.control_hz // rate_hz

    def _count_contacts(self, touching: set[int]) -> None:
        """Each new contact between the robot and an obstacle is one collision."""
        self.collisions += len(touching - self._touching)
        self._touching = touching

    def _bearing_from_camera(self, state: BaseState, x: float, y: float) -> float:
        """The pan angle that points the camera at (x, y) [m] from the robot's pose [rad]."""
        assert self.camera is not None
        camera_position, _ = self.camera.pose()
        azimuth = math.atan2(y - camera_position[1], x - camera_position[0])
        return wrap_to_pi(azimuth - state.yaw)

    def _make_base(self) -> Base:
        cfg_world, robot, world = self.scenario.world, self.scenario.robot, self.world
        if robot.actuation == "kinematic":
            return KinematicBase(world, 1.0 / cfg_world.control_hz)
        key = (
            "effective_track",
            robot.wheel_friction,
            robot.lateral_friction_ratio,
            cfg_world.physics_hz,
        )
        if key not in world.memo:
            world.memo[key] = identify_effective_track(robot, cfg_world.physics_hz)
        track = world.memo[key]
        assert isinstance(track, float)
        return SkidSteerBase(world, robot, cfg_world.control_hz, cfg_world.physics_hz, track)
