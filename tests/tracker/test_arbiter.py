"""The tracker's mode arbiter on constructed observations, without PyBullet."""

import math

import numpy as np
import pytest

import pbtrack
from pbtrack.actuation.base import BaseState
from pbtrack.guidance.controller import Mode
from pbtrack.kinematics import unicycle_step
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.oracle import OraclePerception
from pbtrack.sim.goal_factory import make_goal_motion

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
    yaw = tracker.guidance.aligned_heading(first.los)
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
