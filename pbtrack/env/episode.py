"""The environment: the world, the robot base, the goal's motion, the sensors, contacts and
clearance, and when an episode ends. It decides nothing for the robot."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from pbtrack import streams
from pbtrack.actuation.base import Base, BaseState
from pbtrack.actuation.kinematic import KinematicBase
from pbtrack.actuation.skid_steer import SkidSteerBase, effective_track
from pbtrack.angles import wrap_to_pi
from pbtrack.closing import Closing
from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario, footprint_radius
from pbtrack.env.decoys import Decoy
from pbtrack.env.placement import scenario_decoys, scenario_obstacles
from pbtrack.env.types import Command, Observation, OracleView, Truth
from pbtrack.goal.factory import make_goal_motion
from pbtrack.goal.motion import GoalMotion, GoalState
from pbtrack.goal.reactive import PursuerState, takes_pursuer
from pbtrack.guidance.controller import navigation_config, starts_navigating
from pbtrack.guidance.laws import pn_heading
from pbtrack.perception.oracle import OraclePerception
from pbtrack.sensors.camera import MOUNT_TILT, Camera, CameraMotion, CapturedView
from pbtrack.sensors.head import tilt_step, tilt_toward
from pbtrack.sensors.lidar import Lidar
from pbtrack.sensors.odometry import DeadReckoning
from pbtrack.stopwatch import Stopwatch
from pbtrack.world import World
from pbtrack.world.egl import load_egl


def _check_command(command: Command) -> None:
    """A command's numbers must be finite reals (a tracker's bug, said at once)."""
    for name in ("speed", "yaw_rate", "pan", "tilt"):
        value = getattr(command, name)
        if (name == "tilt" and value is None) or (type(value) is float and math.isfinite(value)):
            continue  # (a float first: the check of numbers.Real is slow)
        if (
            isinstance(value, bool)
            or not isinstance(value, numbers.Real)
            or not math.isfinite(value)
        ):
            raise ValueError(f"Command.{name} must be a finite number, got {value!r}")


@dataclass(frozen=True)
class _Capture:
    """A frame in flight from the camera to the tracker."""

    view: CapturedView  # the scene it shows
    goal: GoalState  # the goal then
    base: BaseState  # the robot's true state then
    odometry: BaseState  # the robot's odometry then
    due: int  # arrives at this tick

    @property
    def tick(self) -> int:
        """Captured at this control tick."""
        return self.view.tick


class Episode(Closing):
    """One episode of a scenario in a PyBullet world.

    ``reset()`` builds the world and gives the first :class:`Observation`; each
    ``step(command)`` ends the episode (``done``, ``end_reason``) or moves it one control
    period on and gives the next. :meth:`truth` is for evaluation only.

    With ``robot.odometry_noise``, the observation's odometry is dead-reckoned
    (:class:`~pbtrack.sensors.odometry.DeadReckoning`), and the camera's and the lidar's
    poses as the tracker reads them are believed from it; the truth keeps the true base.

    Args:
        scenario: a validated scenario.
        world: a world to reuse (one PyBullet client per process); its own by default.
        stopwatch: where the time goes, stage by stage (shared with a tracker).
        end_on_collision: a new contact with an obstacle ends the episode, as ``collision``,
            at the tick after it (the Gymnasium env's default); otherwise it is counted.
    """

    def __init__(
        self,
        scenario: Scenario,
        world: World | None = None,
        stopwatch: Stopwatch | None = None,
        end_on_collision: bool = False,
    ) -> None:
        self.scenario = scenario
        self.end_on_collision = end_on_collision
        self._own_world = world is None
        self.world = World() if world is None else world
        self.watch = stopwatch or Stopwatch()
        self.dt = 1.0 / scenario.world.control_hz  # [s]
        self.last_tick = round(scenario.world.duration * scenario.world.control_hz)
        self.obstacles: tuple[CylinderObstacle | BoxObstacle, ...] = ()
        self.decoys: tuple[Decoy, ...] = ()
        self.camera: Camera | None = None
        self.lidar: Lidar | None = None
        self.dead_reckoning: DeadReckoning | None = None
        """The dead reckoning (``robot.odometry_noise``; None: the odometry is the truth)."""
        self.collisions, self.new_collision = 0, False
        self.done = False
        self.end_reason: str | None = None
        self.tick = 0
        self._touching: set[int] = set()

    # -- lifetime ------------------------------------------------------------------------
    def close(self) -> None:
        if self._own_world:
            self.world.close()

    # -- the episode ---------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> Observation:
        """Build the world for the scenario, place robot and goal, and observe tick 0.

        Args:
            seed: the scenario's seed for this episode and those after it (every draw made
                in the episode: the goal's manoeuvres, a random field, the noise); an
                appearance drawn when the scenario was loaded stays as drawn (load it with
                the seed to draw that again). None: the scenario's.
        """
        if seed is not None and seed != self.scenario.seed:
            self.scenario = type(self.scenario).model_validate(
                {**self.scenario.model_dump(), "seed": seed}
            )
        scenario, world = self.scenario, self.world
        rng = np.random.default_rng(scenario.seed)
        self.goal_motion: GoalMotion = make_goal_motion(
            scenario.goal, rng, horizon=scenario.world.duration + 1.0
        )
        self.obstacles = scenario_obstacles(scenario)
        self.decoys = scenario_decoys(scenario, self.obstacles)
        self._show_obstacles()
        vision = scenario.perception.mode == "vision"
        if vision and scenario.camera.renderer == "egl":
            load_egl(world)  # before the bodies: the plugin draws only shapes made after it
        world.build(
            scenario,
            obstacles=list(self.obstacles),
            decoys=[(d.radius, d.color) for d in self.decoys],
        )
        self.base = self._make_base()
        self._oracle = OraclePerception()
        self.camera = Camera(world, scenario.camera, scenario.seed) if vision else None
        self.lidar = (
            Lidar(world, scenario.lidar, np.random.default_rng([scenario.seed, streams.LIDAR]))
            if vision
            else None
        )
        robot = scenario.robot
        start = self._goal_start()
        yaw, moving = self._start_heading(start)
        self.base.reset(robot.x, robot.y, yaw, robot.speed if moving else 0.0)
        self.dead_reckoning = (
            None
            if robot.odometry_noise is None
            else DeadReckoning(robot.odometry_noise, scenario.seed, scenario.world.control_hz)
        )
        if self.dead_reckoning is not None:
            self.dead_reckoning.start(self.base.state())
        self.pan, self.tilt = self._start_head(start)
        self._head_then = (self.pan, self.tilt)  # at the last frame
        camera = scenario.camera
        self.delays_frames = vision and bool(camera.latency or camera.jitter or camera.drop_rate)
        """Frames arrive late or never (``camera.latency``, ``jitter`` or ``drop_rate``)."""
        self._in_flight: list[_Capture] = []
        self._delivered: _Capture | None = None
        self.frames_dropped = 0
        self.tick, self.done, self.end_reason = 0, False, None
        self.collisions, self._touching, self.new_collision = 0, set(), False
        self.watch.lap("setup")
        return self._observe()

    def _show_obstacles(self) -> None:
        """Tell the goal's and the decoys' motions what they may see: whether the goal's
        sees the robot, and the obstacles' footprints, as circles, to those that take them."""
        self._reactive = takes_pursuer(self.goal_motion)
        circles = [(o.x, o.y, footprint_radius(o)) for o in self.obstacles]
        for motion in (self.goal_motion, *(d.motion for d in self.decoys)):
            if callable(getattr(motion, "set_obstacles", None)):
                motion.set_obstacles(circles)  # type: ignore[attr-defined]

    def _goal_start(self) -> GoalState:
        """The goal at t = 0 (a reactive one seeing the robot where it is placed, at rest)."""
        if not self._reactive:
            return self.goal_motion.state(0.0)
        robot = self.scenario.robot
        yaw = 0.0 if robot.yaw == "aligned" else robot.yaw
        return self.goal_motion.state(0.0, PursuerState(robot.x, robot.y, yaw, 0.0))  # type: ignore[call-arg]

    def _start_heading(self, start: GoalState) -> tuple[float, bool]:
        """The robot's start heading [rad] (``aligned``: by (32)), and whether it starts
        moving: PN from t0 means already moving at vR, as the paper assumes; otherwise at
        rest."""
        scenario, robot = self.scenario, self.scenario.robot
        first = self._oracle.observe(robot.x, robot.y, 0.0, 0.0, start)
        guidance = navigation_config(scenario, first.range, first.los)
        c = 0.0 if guidance.c is None else guidance.c
        yaw = pn_heading(guidance.N, first.los, c) if robot.yaw == "aligned" else robot.yaw
        return yaw, starts_navigating(guidance, first.los, yaw)

    def _start_head(self, start: GoalState) -> tuple[float, float]:
        """The head's pan and tilt at the start [rad]: at the goal (``initial_pan: goal``),
        or as the scenario says."""
        camera = self.scenario.camera
        pan = 0.0
        if self.camera is not None and camera.initial_pan == "goal":
            pan = self._bearing_from_camera(self.base.state(), start.x, start.y)
        elif self.camera is not None:
            pan = camera.initial_pan
        tilt = MOUNT_TILT
        if self.camera is not None and camera.tilt_rate > 0.0 and camera.initial_pan == "goal":
            tilt = self._tilt_toward(start.x, start.y)
        return pan, tilt

    def step(self, command: Command) -> Observation:
        """End the episode where this tick ends it; otherwise apply ``command`` for one control
        period and observe the next tick."""
        if self.done:
            raise RuntimeError("the episode is over; reset() starts another")
        _check_command(command)
        self.pan = command.pan
        camera = self.scenario.camera
        if command.tilt is not None and camera.tilt_rate > 0.0:  # the servo: its rate, its range
            self.tilt = tilt_step(
                self.tilt, command.tilt, camera.tilt_limits, camera.tilt_rate * self.dt
            )
        reason = self._end_reason(command)
        if reason is not None:
            self.done, self.end_reason = True, reason
            return self._last
        self.watch.lap("record")
        self.new_collision = False
        self.base.advance(command.speed, command.yaw_rate)
        if self.dead_reckoning is not None:
            self.dead_reckoning.advance(self.base.state())
        if self.scenario.robot.actuation == "dynamic" and self.world.solid_ids:
            self._count_contacts(self.world.obstacles_in_contact())
        self.watch.lap("physics")
        self.tick += 1
        return self._observe()

    def truth(self) -> Truth:
        """The goal, the true LOS and range, the clearance and the true base at this tick."""
        return self._truth

    # -- inside a tick -------------------------------------------------------------------
    def _observe(self) -> Observation:
        tick, scenario = self.tick, self.scenario
        t = tick * self.dt
        state = self.base.state()
        odometry = state if self.dead_reckoning is None else self.dead_reckoning.state
        if self.dead_reckoning is not None:
            for sensor in (self.camera, self.lidar):
                if sensor is not None:
                    sensor.set_odometry(odometry)
        goal, decoys = self._move_goal_and_decoys(t, state)
        target = self._oracle.observe(state.x, state.y, state.yaw, state.speed, goal)
        frame_due = self.camera is not None and tick % self._every(scenario.camera.rate_hz) == 0
        motion = None
        if frame_due:
            assert self.camera is not None
            self.camera.set_pan(self.pan)
            self.camera.set_tilt(self.tilt)
            if scenario.camera.exposure > 0.0:
                motion = self._exposure_motion(state, goal)
            self._head_then = (self.pan, self.tilt)
            self.camera.begin_frame(tick, motion)
        delivered = (
            self._deliver(frame_due, state, odometry, goal, motion) if self.delays_frames else None
        )
        if self.delays_frames:
            frame_due = delivered is not None
        self.watch.lap("world")
        min_clearance = math.inf
        if self.world.solid_ids:
            min_clearance, overlapping = self.world.clearance()
            if scenario.robot.actuation != "dynamic":  # no contact solver: touching is overlap
                self._count_contacts(overlapping)
            self.watch.lap("evaluation")
        self._truth = Truth(goal, target, min_clearance, state, decoys)
        oracle = None
        if self.camera is None:
            obstacles = self.obstacles
            if decoys:
                obstacles += self._decoys_as_obstacles(decoys)
            oracle = OracleView(target, obstacles)
        self._last = Observation(
            tick=tick,
            t=t,
            odometry=odometry,
            pan=self.pan,
            tilt=self.tilt,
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

    def _move_goal_and_decoys(
        self, t: float, robot: BaseState
    ) -> tuple[GoalState, tuple[GoalState, ...]]:
        """Put the goal and the decoys where their motions have them at ``t`` [s] (a
        reactive one seeing the robot as it is now)."""
        if self._reactive:
            pursuer = PursuerState(robot.x, robot.y, robot.yaw, robot.speed)
            goal = self.goal_motion.state(t, pursuer)  # type: ignore[call-arg]
        else:
            goal = self.goal_motion.state(t)
        self.world.set_goal_position(goal.x, goal.y)
        decoys = tuple(d.state(t, robot) for d in self.decoys)
        if decoys:
            self.world.set_decoy_positions([(d.x, d.y) for d in decoys])
        return goal, decoys

    def _deliver(
        self,
        captured: bool,
        state: BaseState,
        odometry: BaseState,
        goal: GoalState,
        motion: CameraMotion | None,
    ) -> _Capture | None:
        """A camera with latency, jitter or drops: the frame captured now (if one is) is put
        in flight, to arrive ``latency`` plus up to ``jitter`` later unless it is dropped;
        the newest frame arriving now is delivered, and any older one that arrives with it or
        after it is dropped."""
        camera, config = self.camera, self.scenario.camera
        assert camera is not None
        if captured:
            rng = np.random.default_rng([self.scenario.seed, streams.FRAME_DELIVERY, self.tick])
            dropped = rng.random() < config.drop_rate
            delay = config.latency + rng.random() * config.jitter
            if dropped:
                self.frames_dropped += 1
            else:
                due = self.tick + round(delay / self.dt)
                base = self.world.base_pose()
                believed = None if self.dead_reckoning is None else odometry
                view = CapturedView(
                    self.tick,
                    camera.pose(),
                    base,
                    self.pan,
                    (goal.x, goal.y),
                    odometry=believed,
                    motion=motion,
                    tilt=self.tilt,
                )
                self._in_flight.append(_Capture(view, goal, state, odometry, due))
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

    def frame_truth(self) -> tuple[GoalState, BaseState, tuple[np.ndarray, np.ndarray]]:
        """The goal, the robot's true state and the camera's true pose when the frame due now
        was captured (for evaluation)."""
        delivered, camera = self._delivered, self.camera
        assert camera is not None
        if self._last.frame_tick is not None and delivered is not None:  # a late frame
            return delivered.goal, delivered.base, delivered.view.pose
        return self._truth.goal, self._truth.base, camera.pose()

    def _end_reason(self, command: Command) -> str | None:
        if self.end_on_collision and self.new_collision:
            return "collision"
        # Capture is the truth's: the true range within the capture radius, claimed or not;
        # a claim with the goal farther (a range gone wrong, a look-alike) is a false one.
        if self._truth.target.range <= self.scenario.world.capture_radius:
            return "captured"
        if command.claim == "captured":
            return "false_capture"
        if self._truth.target.range > self.scenario.world.escape_range:
            return "escaped"
        if command.claim == "lost":
            return "lost"
        if self.tick == self.last_tick:
            return "timeout"
        return None

    def _decoys_as_obstacles(self, states: tuple[GoalState, ...]) -> tuple[CylinderObstacle, ...]:
        """The decoys where they are now, as the oracle grants obstacles: upright cylinders."""
        return tuple(
            CylinderObstacle(
                type="cylinder", x=s.x, y=s.y, radius=d.radius, height=2 * d.radius, color=d.color
            )
            for d, s in zip(self.decoys, states, strict=True)
        )

    def _every(self, rate_hz: int) -> int:
        return self.scenario.world.control_hz // rate_hz

    def _count_contacts(self, touching: set[int]) -> None:
        """Each new contact between the robot and an obstacle is one collision."""
        new = len(touching - self._touching)
        self.collisions += new
        self.new_collision = new > 0
        """The last step made a new contact."""
        self._touching = touching

    def _exposure_motion(self, state: BaseState, goal: GoalState) -> CameraMotion:
        """How the camera and the goal move during the exposure of the frame taken now: the
        base's twist, the head's mean rates since the last frame, the goal's velocity."""
        period = self._every(self.scenario.camera.rate_hz) * self.dt
        pan_then, tilt_then = self._head_then
        return CameraMotion(
            (state.speed * math.cos(state.yaw), state.speed * math.sin(state.yaw)),
            state.yaw_rate,
            (self.pan - pan_then) / period,
            (self.tilt - tilt_then) / period,
            (
                goal.x,
                goal.y,
                goal.speed * math.cos(goal.heading),
                goal.speed * math.sin(goal.heading),
            ),
        )

    def _tilt_toward(self, x: float, y: float) -> float:
        """The tilt that points the camera at the goal's centre above (x, y) [m], within the
        head's limits [rad, down]."""
        assert self.camera is not None
        position = self.camera.position()
        low, high = self.scenario.camera.tilt_limits
        return min(high, max(low, tilt_toward(position, (x, y), self.scenario.goal.radius)))

    def _bearing_from_camera(self, state: BaseState, x: float, y: float) -> float:
        """The pan angle that points the camera at (x, y) [m] from the robot's pose [rad]."""
        assert self.camera is not None
        camera_position = self.camera.position()
        azimuth = math.atan2(y - camera_position[1], x - camera_position[0])
        return wrap_to_pi(azimuth - state.yaw)

    def _make_base(self) -> Base:
        cfg_world, robot, world = self.scenario.world, self.scenario.robot, self.world
        if robot.actuation == "kinematic":
            return KinematicBase(world, 1.0 / cfg_world.control_hz)
        track = effective_track(robot, cfg_world.physics_hz)
        return SkidSteerBase(world, robot, cfg_world.control_hz, cfg_world.physics_hz, track)
