"""The tracker's mode arbiter on constructed observations, without PyBullet."""

import dataclasses
import math

import numpy as np
import pytest

import pbtrack
from pbtrack.actuation.base import BaseState
from pbtrack.goal.factory import make_goal_motion
from pbtrack.guidance.controller import Mode
from pbtrack.guidance.laws import pn_heading
from pbtrack.kinematics import unicycle_step
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.oracle import OraclePerception
from pbtrack.sensors.lidar import Scan

DT = 1.0 / 60.0  # the bundled scenarios' control period [s]


def _observation(tick, state, oracle=None, scan_due=False):
    return pbtrack.Observation(
        tick=tick,
        t=tick * DT,
        odometry=state,
        pan=0.0,
        camera=None,
        frame_due=True,
        lidar=None,
        scan_due=scan_due,
        oracle=oracle,
    )


class ScriptedVision:
    """Stands for the camera pipeline: detects the goal at a given LOS, or not at all."""

    def __init__(self):
        self.los, self.pan, self.frames, self.last_seen_at = None, 0.0, [], None
        self.whole_frames, self.cue, self.last_frame = False, None, None

    def observe(self, observation):
        self.frames.append(observation.t)  # every tick is a frame here
        if self.los is None:
            return None if self.last_seen_at is None else LosEstimate(0.3, 0.0, 8.0, False)
        self.last_seen_at = observation.t
        return LosEstimate(self.los, 0.0, 8.0, True)

    def time_since_detection(self, t):
        return t - (self.last_seen_at or 0.0)

    def predicted_goal(self, t):
        return (5.0, 5.0)

    def point(self, state, sweep, target=None):
        self.pan += 0.01


def test_search_then_reacquire_resumes_pn_with_23s_c():
    scenario = pbtrack.load_scenario("chase_vision", overrides={"guidance.c": None})
    tracker = pbtrack.Tracker(scenario)
    vision = tracker.vision = ScriptedVision()
    n = tracker.guidance.nav_constant
    state = BaseState(0.0, 0.0, 0.3, 1.0, 0.0)
    vision.los = 0.3
    tracker.act(_observation(0, state))
    assert tracker.last.mode is Mode.NAVIGATE  # c from the start, (23): no regulation
    vision.los = None  # the goal is lost ...
    lost_ticks = math.ceil(scenario.perception.search_after / DT) + 2
    for tick in range(1, lost_ticks):
        command = tracker.act(_observation(tick, state))
    assert tracker.last.mode is Mode.SEARCH and command.claim is None
    state = BaseState(1.0, 2.0, 0.2, 0.0, 0.0)  # ... and found again, elsewhere
    vision.los = 1.0
    tracker.act(_observation(lost_ticks, state))
    assert tracker.last.mode is Mode.NAVIGATE
    assert tracker.guidance.c == pytest.approx(0.2 - n * 1.0)  # (23): θR − Nσ̂
    assert tracker.last.heading == pytest.approx(0.2)  # Nσ̂ + c: where the robot points


def test_a_goal_unseen_for_lost_after_is_given_up():
    scenario = pbtrack.load_scenario("chase_vision", overrides={"perception.lost_after": 1.0})
    tracker = pbtrack.Tracker(scenario)
    tracker.vision = ScriptedVision()
    state = BaseState(0.0, 0.0, 0.0, 0.0, 0.0)
    claims = [tracker.act(_observation(tick, state)).claim for tick in range(70)]
    assert claims[59] is None and claims[61] == "lost"  # after 1 s without a detection


def test_an_obstacle_on_the_way_is_avoided_with_42s_c_and_passed():
    """The robot flown by the tracker's commands through the unicycle (1), with the true LOS
    from (20): Ex. 6's pillar is detoured on the left, and N comes back."""
    scenario = pbtrack.load_scenario(
        "paper/ex6_obstacle_moving", overrides={"experiment": None, "avoidance.side": "left"}
    )
    tracker = pbtrack.Tracker(scenario)
    motion = make_goal_motion(scenario.goal, np.random.default_rng(0), horizon=100.0)
    oracle, obstacles, robot = OraclePerception(), tuple(scenario.obstacles), scenario.robot
    first = oracle.observe(robot.x, robot.y, 0.0, 0.0, motion.state(0.0))
    yaw = pn_heading(tracker.guidance.nav_constant, first.los, tracker.guidance.c)  # (32)
    state = BaseState(robot.x, robot.y, yaw, robot.speed, 0.0)
    modes = []
    for tick in range(60 * 90):
        goal = motion.state(tick * DT)
        target = oracle.observe(state.x, state.y, state.yaw, state.speed, goal)
        view = pbtrack.OracleView(target, obstacles)
        command = tracker.act(_observation(tick, state, view, scan_due=tick % 6 == 0))
        modes.append(tracker.last.mode)
        if command.claim == "captured":
            break
        x, y, heading = unicycle_step(
            state.x, state.y, state.yaw, command.speed, command.yaw_rate, DT
        )
        state = BaseState(x, y, heading, command.speed, command.yaw_rate)
    assert command.claim == "captured"
    assert Mode.AVOID in modes and modes[-1] is Mode.NAVIGATE
    switches = tracker.avoidance.switches
    assert switches[0].kind == "avoid" and switches[0].side == "left"
    assert switches[-1].kind == "navigate"
    assert (switches[0].n_before, switches[0].n_after) == (3.0, 1.5)  # Ex. 6's N
    for s in switches:  # (42): the heading command is continuous at each switch
        assert s.c_after == pytest.approx(s.c_before + (s.n_before - s.n_after) * s.los)
    assert tracker.guidance.nav_constant == 3.0


def test_a_goal_first_seen_after_a_search_starts_pn_with_23s_c():
    """chase_vision asks for c = 0; a goal first seen late, far off that geometry, starts PN
    with c = θR − Nσ̂ (23), as a resume does, so the robot does not turn away from it."""
    scenario = pbtrack.load_scenario("chase_vision")
    assert scenario.guidance.c == 0.0
    tracker = pbtrack.Tracker(scenario)
    vision = tracker.vision = ScriptedVision()
    state = BaseState(0.0, 0.0, 0.0, 0.0, 0.0)
    ticks = math.ceil(scenario.perception.search_after / DT) + 2
    for tick in range(ticks):  # nothing in sight from the start
        tracker.act(_observation(tick, state))
    assert tracker.last.mode is Mode.SEARCH
    vision.los = math.radians(-87.0)  # first seen behind the robot's right
    tracker.act(_observation(ticks, state))
    n = tracker.guidance.nav_constant
    assert tracker.last.mode is Mode.NAVIGATE  # no regulation toward Nσ̂ + 0 = +99°
    assert tracker.guidance.c == pytest.approx(0.0 - n * vision.los)
    assert tracker.last.heading == pytest.approx(0.0)


def test_a_goal_in_sight_at_the_start_is_chased_with_the_scenarios_c():
    scenario = pbtrack.load_scenario("chase_vision")
    tracker = pbtrack.Tracker(scenario)
    vision = tracker.vision = ScriptedVision()
    vision.los = 0.5
    tracker.act(_observation(0, BaseState(0.0, 0.0, 0.0, 0.0, 0.0)))
    assert tracker.last.mode is Mode.REGULATE and tracker.guidance.c == 0.0  # (32) first


# The governor in every mode. Robot at the origin facing +x (footprint 0.99 × 0.67 m);
# avoidance.margin = 0.25 m is the governor's zone, its floor 0.05 m; cruise 1 m/s.
BESIDE = {"type": "cylinder", "x": -0.3, "y": 0.335 + 0.1 + 0.5, "radius": 0.5, "height": 1.0}
"""0.1 m off the rear half of the left flank: a clockwise turn swings the flank into it."""
AHEAD = {"type": "cylinder", "x": 0.495 + 0.15 + 0.5, "y": 0.0, "radius": 0.5, "height": 1.0}
"""0.15 m ahead of the front face."""
ALLOWED = (0.1 - 0.05) / (0.25 - 0.05)  # [m/s] toward BESIDE
AHEAD_SPEED = (0.15 - 0.05) / (0.25 - 0.05)  # [m/s] toward AHEAD


def _oracle_tracker(obstacle, governor, goal=(10.0, -10.0), **overrides):
    scenario = pbtrack.load_scenario(
        "paper/ex1_stationary",
        overrides={
            "experiment": None,
            "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0},
            "goal.x": goal[0],
            "goal.y": goal[1],
            "obstacles": [obstacle],
            "avoidance.governor": governor,
            **overrides,
        },
    )
    return scenario, pbtrack.Tracker(scenario)


def _oracle_act(scenario, tracker, state, tick=0):
    goal = scenario.goal
    target = OraclePerception().observe(
        state.x, state.y, state.yaw, state.speed, make_goal_motion(goal, None, 1.0).state(0.0)
    )
    view = pbtrack.OracleView(target, tuple(scenario.obstacles))
    return tracker.act(_observation(tick, state, view, scan_due=True))


@pytest.mark.parametrize("avoidance", [True, False])
def test_the_governor_slows_a_turn_in_place_during_heading_regulation(avoidance):
    at_rest = BaseState(0.0, 0.0, 0.0, 0.0, 0.0)
    commands = {}
    for governor in (True, False):
        scenario, tracker = _oracle_tracker(
            BESIDE, governor, **{"guidance.c": 0.0, "avoidance.enabled": avoidance}
        )
        commands[governor] = _oracle_act(scenario, tracker, at_rest)
        assert tracker.last.mode is Mode.REGULATE  # Nσ + c = −135°: a clockwise turn
    assert commands[False].speed == 0.0 and commands[False].yaw_rate < -1.0
    assert commands[True].speed == 0.0
    assert commands[True].yaw_rate == pytest.approx(-ALLOWED / 0.3)  # the corner's lever arm


@pytest.mark.parametrize("avoidance", [True, False])
def test_the_governor_slows_navigation_toward_an_obstacle_ahead(avoidance):
    """PN drives at a goal straight behind a pillar; without avoidance only the governor
    stands between the robot and the pillar."""
    moving = BaseState(0.0, 0.0, 0.0, 1.0, 0.0)
    commands = {}
    for governor in (True, False):
        scenario, tracker = _oracle_tracker(
            AHEAD, governor, goal=(10.0, 0.0), **{"avoidance.enabled": avoidance}
        )
        commands[governor] = _oracle_act(scenario, tracker, moving)
        modes = {Mode.AVOID} if avoidance else {Mode.NAVIGATE}
        assert tracker.last.mode in modes
    assert commands[False].speed > 0.5
    assert commands[True].speed == pytest.approx(AHEAD_SPEED * (commands[False].speed > 0))
    if not avoidance:
        assert commands[False].speed == 1.0 and commands[True].yaw_rate == 0.0


class ArcLidar:
    """Stands for the lidar: returns from the near half of one circle."""

    def __init__(self, circle):
        self.circle = circle

    def scan(self):
        x, y, r = self.circle
        angles = np.linspace(-math.pi / 2, math.pi / 2, 61) + math.atan2(-y, -x)
        points = np.column_stack([x + r * np.cos(angles), y + r * np.sin(angles)])
        bearings = np.arctan2(points[:, 1], points[:, 0])
        return Scan(
            np.zeros(2), bearings, np.hypot(points[:, 0], points[:, 1]), np.ones(61, bool), None
        )


def test_the_governor_slows_the_search_turn_near_an_obstacle():
    """Searching under vision (the goal unseen), the robot turns toward where the goal should
    be; the flank beside a pillar, found by the lidar, holds that turn back."""
    yaw_rates = {}
    for governor in (True, False):
        scenario = pbtrack.load_scenario(
            "chase_vision", overrides={"obstacles": [BESIDE], "avoidance.governor": governor}
        )
        tracker = pbtrack.Tracker(scenario)
        tracker.vision = ScriptedVision()
        tracker.vision.predicted_goal = lambda t: (5.0, -5.0)  # behind on the right
        state = BaseState(0.0, 0.0, 0.0, 0.0, 0.0)
        observation = dataclasses.replace(
            _observation(0, state, scan_due=True),
            lidar=ArcLidar((BESIDE["x"], BESIDE["y"], BESIDE["radius"])),
        )
        command = tracker.act(observation)
        assert tracker.last.mode is Mode.SEARCH
        yaw_rates[governor] = command.yaw_rate
    assert yaw_rates[False] < -1.0
    assert yaw_rates[True] == pytest.approx(-ALLOWED / 0.3, rel=0.05)  # a fitted circle
