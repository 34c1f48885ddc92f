"""One run of a scenario: the control loop from the first tick to capture, timeout or escape."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from pbtrack.config.schema import Scenario
from pbtrack.errors import ScenarioError
from pbtrack.guidance.controller import Mode, PNGuidance, clamp
from pbtrack.kinematics import unicycle_step
from pbtrack.perception.oracle import OraclePerception
from pbtrack.sim.goal_factory import make_goal_motion
from pbtrack.sim.metrics import compute_metrics
from pbtrack.sim.recorder import Recorder
from pbtrack.world import World

AVAILABLE = {"robot.actuation": ("kinematic",), "perception.mode": ("oracle",)}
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


def _run(scenario: Scenario, world: World) -> RunResult:
    wall_start = time.perf_counter()
    rng = np.random.default_rng(scenario.seed)
    cfg_world, cfg_robot = scenario.world, scenario.robot
    dt = 1.0 / cfg_world.control_hz
    last_tick = round(cfg_world.duration * cfg_world.control_hz)
    goal_motion = make_goal_motion(scenario.goal, rng, horizon=cfg_world.duration + 1.0)
    world.build(scenario)

    perception = OraclePerception()
    guidance = PNGuidance(scenario.guidance, cfg_robot.speed)
    x, y, speed = cfg_robot.x, cfg_robot.y, 0.0
    goal = goal_motion.state(0.0)
    first = perception.observe(x, y, 0.0, 0.0, goal)
    yaw = guidance.aligned_heading(first.los) if cfg_robot.yaw == "aligned" else cfg_robot.yaw
    world.set_robot_pose(x, y, yaw)
    guidance.start(0.0, first.los, yaw)
    if guidance.mode is Mode.NAVIGATE:
        speed = cfg_robot.speed  # PN from t0: already moving at vR, as the paper assumes

    recorder = Recorder()
    clearance_tracker = ClearanceTracker(len(world.obstacle_ids))
    end_reason = "timeout"
    for tick in range(last_tick + 1):
        t = tick * dt
        goal = goal_motion.state(t)
        world.set_goal_position(goal.x, goal.y)
        truth = perception.observe(x, y, yaw, speed, goal)
        estimate = truth
        min_clearance = (
            clearance_tracker.update(world.obstacle_clearances())
            if world.obstacle_ids
            else math.inf
        )
        command = guidance.step(t, estimate.los, estimate.los_rate, yaw)
        yaw_rate = clamp(command.yaw_rate, cfg_robot.max_yaw_rate)
        recorder.append(
            t,
            command.mode.value,
            x,
            y,
            yaw,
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
        speed = command.speed
        x, y, yaw = unicycle_step(x, y, yaw, speed, yaw_rate, dt)  # (1)
        world.set_robot_pose(x, y, yaw)

    trajectory = recorder.columns()
    wall_time = time.perf_counter() - wall_start
    metrics = compute_metrics(
        trajectory,
        end_reason=end_reason,
        collisions=clearance_tracker.collisions,
        wall_time=wall_time,
        pn_start_time=guidance.pn_start_time,
        c_at_pn_start=guidance.c_at_pn_start,
    )
    return RunResult(scenario, trajectory, metrics)


class ClearanceTracker:
    """Counts collisions (each new contact with an obstacle is one); gives the tick's clearance."""

    def __init__(self, obstacle_count: int) -> None:
        self._touching = [False] * obstacle_count
        self.collisions = 0

    def update(self, clearances: list[float]) -> float:
        """Record this tick's clearances [m]; returns the smallest."""
        for i, clearance in enumerate(clearances):
            touching = clearance <= 0.0
            if touching and not self._touching[i]:
                self.collisions += 1
            self._touching[i] = touching
        return min(clearances)
