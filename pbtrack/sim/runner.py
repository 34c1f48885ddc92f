"""One run of a scenario: the control loop from the first tick to capture, timeout or escape."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from pbtrack.actuation.base import Base
from pbtrack.actuation.kinematic import KinematicBase
from pbtrack.actuation.skid_steer import SkidSteerBase, identify_effective_track
from pbtrack.config.schema import Scenario
from pbtrack.errors import ScenarioError
from pbtrack.guidance.controller import Mode, PNGuidance, clamp
from pbtrack.perception.oracle import OraclePerception
from pbtrack.sim.goal_factory import make_goal_motion
from pbtrack.sim.metrics import compute_metrics
from pbtrack.sim.recorder import Recorder
from pbtrack.world import World

AVAILABLE = {"robot.actuation": ("kinematic", "dynamic"), "perception.mode": ("oracle",)}
"""Scenario values that this version can run."""


@dataclass(frozen=True)
class RunResult:
    """Everything a run produced."""

    scenario: Scenario
    trajectory: dict[str, np.ndarray]
    metrics: dict[str, Any]


def check_available(scenario: Scenario, source: str = "scenario") -> None:
    """Raise :class:`ScenarioError` for a value that is valid but not built yet."""
    values = {
        "robot.actuation": scenario.robot.actuation,
        "perception.mode": scenario.perception.mode,
    }
    for key, value in values.items():
        if value not in AVAILABLE[key]:
            raise ScenarioError(
                source, key, f"{value!r} is not yet available (available: {AVAILABLE[key]})"
            )


def run_scenario(scenario: Scenario, world: World | None = None) -> RunResult:
    """Run ``scenario`` to its end. A ``world`` may be passed in to reuse one PyBullet client."""
    check_available(scenario)
    if world is None:
        with World() as own_world:
            return _run(scenario, own_world)
    return _run(scenario, world)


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


def _run(scenario: Scenario, world: World) -> RunResult:
    wall_start = time.perf_counter()
    rng = np.random.default_rng(scenario.seed)
    cfg_world, cfg_robot = scenario.world, scenario.robot
    dt = 1.0 / cfg_world.control_hz
    last_tick = round(cfg_world.duration * cfg_world.control_hz)
    goal_motion = make_goal_motion(scenario.goal, rng, horizon=cfg_world.duration + 1.0)
    world.build(scenario)
    base = _make_base(scenario, world)

    perception = OraclePerception()
    guidance = PNGuidance(scenario.guidance, cfg_robot.speed)
    goal = goal_motion.state(0.0)
    first = perception.observe(cfg_robot.x, cfg_robot.y, 0.0, 0.0, goal)
    yaw = guidance.aligned_heading(first.los) if cfg_robot.yaw == "aligned" else cfg_robot.yaw
    guidance.start(0.0, first.los, yaw)
    # PN from t0 means already moving at vR, as the paper assumes; regulation starts at rest.
    base.reset(
        cfg_robot.x, cfg_robot.y, yaw, cfg_robot.speed if guidance.mode is Mode.NAVIGATE else 0.0
    )

    recorder = Recorder()
    contacts = ContactCounter(len(world.obstacle_ids))
    dynamic = cfg_robot.actuation == "dynamic"
    end_reason = "timeout"
    for tick in range(last_tick + 1):
        t = tick * dt
        state = base.state()
        goal = goal_motion.state(t)
        world.set_goal_position(goal.x, goal.y)
        truth = perception.observe(state.x, state.y, state.yaw, state.speed, goal)
        estimate = truth
        min_clearance = math.inf
        if world.obstacle_ids:
            clearances = world.obstacle_clearances()
            min_clearance = min(clearances)
            if not dynamic:  # no contact solver runs: touching is overlapping
                contacts.update({i for i, c in enumerate(clearances) if c <= 0.0})
        command = guidance.step(t, estimate.los, estimate.los_rate, state.yaw)
        yaw_rate = clamp(command.yaw_rate, cfg_robot.max_yaw_rate)
        recorder.append(
            t,
            command.mode.value,
            state.x,
            state.y,
            state.yaw,
            state.speed,
            state.yaw_rate,
            command.speed,
            yaw_rate,
            goal.x,
            goal.y,
            goal.heading,
            truth.range,
            estimate.range,
            truth.los,
            estimate.los,
            truth.los_rate,
            estimate.los_rate,
            command.heading,
            command.nav_constant,
            command.c,
            1.0 if estimate.detected else 0.0,
            min_clearance,
        )
        if estimate.range <= cfg_world.capture_radius:
            end_reason = "captured"
            break
        if truth.range > cfg_world.escape_range:
            end_reason = "escaped"
            break
        if tick == last_tick:
            break
        base.advance(command.speed, yaw_rate)
        if dynamic and world.obstacle_ids:
            contacts.update(world.obstacles_in_contact())

    trajectory = recorder.columns()
    wall_time = time.perf_counter() - wall_start
    metrics = compute_metrics(
        trajectory,
        end_reason=end_reason,
        collisions=contacts.collisions,
        wall_time=wall_time,
        pn_start_time=guidance.pn_start_time,
        c_at_pn_start=guidance.c_at_pn_start,
    )
    return RunResult(scenario, trajectory, metrics)


class ContactCounter:
    """Counts collisions: each new contact between the robot and an obstacle is one."""

    def __init__(self, obstacle_count: int) -> None:
        self._touching: set[int] = set()
        self.collisions = 0

    def update(self, touching: set[int]) -> None:
        """Record which obstacles (by index) touch the robot now."""
        self.collisions += len(touching - self._touching)
        self._touching = touching
