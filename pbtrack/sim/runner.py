"""One run of a scenario: the control loop from the first tick to capture, timeout or escape."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from pbtrack.actuation.base import Base, BaseState
from pbtrack.actuation.kinematic import KinematicBase
from pbtrack.actuation.skid_steer import SkidSteerBase, identify_effective_track
from pbtrack.angles import wrap_to_pi
from pbtrack.config.schema import BoxObstacle, CylinderObstacle, GuidanceConfig, Scenario
from pbtrack.errors import ScenarioError
from pbtrack.goal.motion import GoalState
from pbtrack.guidance.avoidance import Avoidance, Engagement, Switch, detour_speed_factor
from pbtrack.guidance.closed_form import solve_through_point
from pbtrack.guidance.controller import Mode, PNGuidance, clamp
from pbtrack.guidance.safety import TwistGovernor
from pbtrack.guidance.search import arrived, search_command
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.oracle import OraclePerception
from pbtrack.perception.vision import VisionPerception, frame_columns
from pbtrack.sensors.camera import load_egl
from pbtrack.sim.goal_factory import make_goal_motion
from pbtrack.sim.metrics import compute_metrics
from pbtrack.sim.obstacle_sensing import ObstacleSensing
from pbtrack.sim.recorder import Recorder
from pbtrack.sim.stopwatch import Stopwatch
from pbtrack.world import World
from pbtrack.world.obstacle_field import draw_obstacle_field


class FrameSink(Protocol):
    """Receives each camera frame of a vision run (a video or PNG writer)."""

    def write(
        self,
        t: float,
        vision: VisionPerception,
        state: BaseState,
        goal: GoalState,
        estimate: LosEstimate | None,
    ) -> None: ...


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
    scenario: Scenario, world: World | None = None, sinks: Sequence[FrameSink] = ()
) -> RunResult:
    """Run ``scenario`` to its end.

    Args:
        scenario: a validated scenario.
        world: a world to reuse (one PyBullet client per process); a new one by default.
        sinks: receivers of every camera frame (video, PNG frames); vision mode only.
    """
    if world is None:
        with World() as own_world:
            return _run(scenario, own_world, sinks)
    return _run(scenario, world, sinks)


def _guidance_config(scenario: Scenario, range0: float, los0: float) -> GuidanceConfig:
    """The guidance section, with N solved by (33) when a through point is asked for."""
    config = scenario.guidance
    if config.through_point is None:
        return config
    px, py = config.through_point
    gx, gy = scenario.goal.x, scenario.goal.y
    roots = solve_through_point(
        range0, los0, math.hypot(gx - px, gy - py), math.atan2(gy - py, gx - px), config.c or 0.0
    )
    if not roots:
        raise ScenarioError(
            "scenario", "guidance.through_point", "no N ≥ 1 takes PN through that point (33)"
        )
    return config.model_copy(update={"N": roots[0]})


def _make_base(scenario: Scenario, world: World) -> Base:
    cfg_world, robot = scenario.world, scenario.robot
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


def _run(scenario: Scenario, world: World, sinks: Sequence[FrameSink]) -> RunResult:
    wall_start = time.perf_counter()
    rng = np.random.default_rng(scenario.seed)
    cfg_world, cfg_robot = scenario.world, scenario.robot
    dt = 1.0 / cfg_world.control_hz
    last_tick = round(cfg_world.duration * cfg_world.control_hz)
    goal_motion = make_goal_motion(scenario.goal, rng, horizon=cfg_world.duration + 1.0)
    obstacles = list(scenario.obstacles)
    if scenario.obstacle_field is not None:
        try:
            obstacles += draw_obstacle_field(
                scenario.obstacle_field,
                np.random.default_rng([scenario.seed, 2]),
                [(cfg_robot.x, cfg_robot.y), (scenario.goal.x, scenario.goal.y)],
            )
        except ValueError as exc:
            raise ScenarioError("scenario", "obstacle_field", str(exc).split(": ", 1)[1]) from None
    if scenario.perception.mode == "vision" and scenario.camera.renderer == "egl":
        load_egl(world)  # before the bodies: the plugin draws only shapes made after it
    world.build(scenario, obstacles=obstacles)
    base = _make_base(scenario, world)
    truth_sensor = OraclePerception()
    watch = Stopwatch()
    vision = (
        VisionPerception(world, scenario, watch) if scenario.perception.mode == "vision" else None
    )
    if vision is not None:
        vision.whole_frames = bool(sinks)  # a video shows the whole view

    goal = goal_motion.state(0.0)
    first = truth_sensor.observe(cfg_robot.x, cfg_robot.y, 0.0, 0.0, goal)
    guidance = PNGuidance(_guidance_config(scenario, first.range, first.los), cfg_robot.speed)
    sensing = ObstacleSensing(
        world, scenario, obstacles, np.random.default_rng([scenario.seed, 1]), watch
    )
    avoidance = (
        Avoidance(scenario.avoidance, guidance.nav_constant, dt, cfg_robot.speed)
        if scenario.avoidance.enabled and obstacles
        else None
    )
    yaw = guidance.aligned_heading(first.los) if cfg_robot.yaw == "aligned" else cfg_robot.yaw
    started = vision is None
    was_searching = False
    if started:
        guidance.start(0.0, first.los, yaw)
    # PN from t0 means already moving at vR, as the paper assumes; otherwise start at rest.
    moving = started and guidance.mode is Mode.NAVIGATE
    base.reset(cfg_robot.x, cfg_robot.y, yaw, cfg_robot.speed if moving else 0.0)
    if vision is not None:
        initial_pan = scenario.camera.initial_pan
        if initial_pan == "goal":
            vision.aim_at(base.state(), goal.x, goal.y)
            vision.cue = (goal.x, goal.y)  # told where it starts, searched for until seen
        else:
            vision.pan = initial_pan

    governor = TwistGovernor(scenario.avoidance.margin, cfg_robot.speed, dt)
    recorder = Recorder()
    contacts = ContactCounter()
    dynamic = cfg_robot.actuation == "dynamic"
    search_after = scenario.perception.search_after
    end_reason = "timeout"
    watch.lap("setup")
    for tick in range(last_tick + 1):
        t = tick * dt
        state = base.state()
        goal = goal_motion.state(t)
        world.set_goal_position(goal.x, goal.y)
        truth = truth_sensor.observe(state.x, state.y, state.yaw, state.speed, goal)
        watch.lap("world")
        estimate = truth if vision is None else vision.observe(tick, t, state, goal)
        watch.lap("perception")
        min_clearance = math.inf
        if world.obstacle_ids:
            min_clearance, overlapping = world.clearance()
            if not dynamic:  # no contact solver runs: touching is overlapping
                contacts.update(overlapping)
            watch.lap("evaluation")

        searching = vision is not None and (
            estimate is None or vision.time_since_detection(t) > search_after
        )
        if searching:
            if avoidance is not None:
                avoidance.cancel()
            sensing.update(tick, state.x, state.y, None)
            search_target = vision.predicted_goal(t)
            speed_cmd, yaw_rate = search_command(
                state.x,
                state.y,
                state.yaw,
                search_target,
                cfg_robot.speed,
                scenario.guidance.heading_gain,
                sensing.views,
                scenario.avoidance.deviation,
            )
            yaw_rate = clamp(yaw_rate, cfg_robot.max_yaw_rate)
            mode, heading_cmd = Mode.SEARCH, math.nan
            n_now, c_now = guidance.nav_constant, guidance.c
        else:
            assert estimate is not None
            if not started:
                guidance.start(t, estimate.los, state.yaw)
                started = True
            elif was_searching:
                guidance.resume(estimate.los, state.yaw)
            command = guidance.step(t, estimate.los, estimate.los_rate, state.yaw)
            speed_cmd = command.speed
            mode, heading_cmd = command.mode, command.heading
            n_now, c_now = command.nav_constant, command.c
            yaw_rate_cmd = command.yaw_rate
            if avoidance is not None and command.mode is Mode.NAVIGATE:
                sensing.update(tick, state.x, state.y, estimate)
                override = avoidance.step(
                    t,
                    estimate.los,
                    estimate.los_rate,
                    state.yaw,
                    n_now,
                    c_now,
                    sensing.views,
                    sensing.gammas,
                    sensing.histogram,
                    (state.x, state.y),
                )
                if override is not None:
                    heading_cmd, n_now, c_now = override
                    yaw_rate_cmd = avoidance.command_rate + scenario.guidance.heading_gain * (
                        wrap_to_pi(heading_cmd - state.yaw)
                    )
                    if avoidance.active:
                        mode = Mode.AVOID
                        speed_cmd = command.speed * detour_speed_factor(avoidance.lag)
                    else:  # passed: navigation resumes with (42)'s c
                        guidance.set_constants(n_now, c_now)
            yaw_rate = clamp(yaw_rate_cmd, cfg_robot.max_yaw_rate)
        if sensing.circles:
            speed_cmd, yaw_rate = governor(
                speed_cmd, yaw_rate, state.x, state.y, state.yaw, sensing.circles
            )
        was_searching = searching
        watch.lap("guidance")
        if vision is not None:
            if searching:  # look where the goal should be; sweep once there
                vision.point(state, arrived(state.x, state.y, search_target), search_target)
            else:
                vision.point(state, sweep=False)
            if tick % vision.frame_every == 0 and vision.last_frame is not None:
                watch.lap("perception")
                for sink in sinks:
                    sink.write(t, vision, state, goal, estimate)
        watch.lap("video")
        recorder.append(
            t,
            mode.value,
            state.x,
            state.y,
            state.yaw,
            state.speed,
            state.yaw_rate,
            speed_cmd,
            yaw_rate,
            goal.x,
            goal.y,
            goal.heading,
            truth.range,
            math.nan if estimate is None else estimate.range,
            truth.los,
            math.nan if estimate is None else estimate.los,
            truth.los_rate,
            math.nan if estimate is None else estimate.los_rate,
            heading_cmd,
            n_now,
            c_now,
            _detected(estimate, vision is None or tick % vision.frame_every == 0),
            min_clearance,
        )
        if estimate is not None and not searching and estimate.range <= cfg_world.capture_radius:
            end_reason = "captured"
            break
        if truth.range > cfg_world.escape_range:
            end_reason = "escaped"
            break
        if vision is not None and vision.time_since_detection(t) > scenario.perception.lost_after:
            end_reason = "lost"
            break
        if tick == last_tick:
            break
        watch.lap("record")
        base.advance(speed_cmd, yaw_rate)
        if dynamic and world.obstacle_ids:
            contacts.update(world.obstacles_in_contact())
        watch.lap("physics")

    trajectory = recorder.columns()
    frames = frame_columns(vision.frames) if vision is not None else None
    wall_time = time.perf_counter() - wall_start
    metrics = compute_metrics(
        trajectory,
        end_reason=end_reason,
        collisions=contacts.collisions,
        wall_time=wall_time,
        pn_start_time=guidance.pn_start_time,
        c_at_pn_start=guidance.c_at_pn_start,
        frames=frames,
    )
    watch.lap("record")
    if obstacles:
        in_avoidance = trajectory["mode"] == "avoid"
        metrics["time_in_avoidance"] = float(np.sum(in_avoidance) * dt)
        metrics["avoidance_switches"] = 0 if avoidance is None else len(avoidance.switches)
        metrics["scans"] = sensing.scans
        metrics["back_offs"] = governor.back_offs
        metrics.update(sensing.fit_metrics())
    metrics["stage_seconds"] = dict(sorted(watch.totals.items(), key=lambda kv: -kv[1]))
    return RunResult(
        scenario,
        trajectory,
        metrics,
        frames,
        obstacles=tuple(obstacles),
        switches=tuple(avoidance.switches) if avoidance else (),
        engagement=avoidance.first if avoidance else None,
    )


def _detected(estimate: LosEstimate | None, sensed: bool) -> float:
    """``detected`` of a tick: 1 or 0 where the goal was looked for (every tick under the
    oracle, camera frames under vision), NaN between camera frames."""
    if not sensed:
        return math.nan
    return 1.0 if estimate is not None and estimate.detected else 0.0


class ContactCounter:
    """Counts collisions: each new contact between the robot and an obstacle is one."""

    def __init__(self) -> None:
        self._touching: set[int] = set()
        self.collisions = 0

    def update(self, touching: set[int]) -> None:
        """Record which obstacles (by index) touch the robot now."""
        self.collisions += len(touching - self._touching)
        self._touching = touching


def goal_path(scenario: Scenario, samples: int = 2000) -> np.ndarray:
    """The goal's positions over the scenario's duration (n × 2) [m], as the run will see them."""
    motion = make_goal_motion(
        scenario.goal, np.random.default_rng(scenario.seed), horizon=scenario.world.duration + 1.0
    )
    times = np.linspace(0.0, scenario.world.duration, samples)
    return np.array([motion.state(float(t))[:2] for t in times])
