"""Goals that react to the robot, checked against pursuit–evasion's closed forms.

Pure pursuit against ``flee``: the robot heads along the line of sight and the goal runs
straight down it, so the line of sight never turns and the range falls at v − u: capture at
T = (r0 − R)/(v − u). With u ≥ v the range never falls, under pure pursuit or PN (the goal
moves u·dt along the line of sight, the robot at most v·dt: the triangle inequality).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import pbtrack
from pbtrack import plugins
from pbtrack.angles import wrap_to_pi
from pbtrack.errors import ScenarioError
from pbtrack.goal.motion import Line
from pbtrack.goal.reactive import Flee, FleeWhenClose, Hide, Jink, PursuerState, takes_pursuer
from pbtrack.kinematics import unicycle_step

V, R, HZ = 1.0, 0.5, 60  # the robot's speed [m/s], the capture radius [m], the control rate


def chase(goal, motion, law="pure_pursuit", n=1.0, duration=60.0):
    scenario = pbtrack.load_scenario(
        "paper/ex4_line",
        {
            "world.duration": duration,
            "world.capture_radius": R,
            "robot.speed": V,
            "goal.x": goal[0],
            "goal.y": goal[1],
            "goal.motion": motion,
            "guidance.law": law,
            "guidance.N": n,
        },
    )
    return pbtrack.run(scenario)


GEOMETRIES = [  # the goal's start (x, y) [m] and its speed u [m/s]; the robot at (0, 0)
    ((12.0, 5.0), 0.3),
    ((-8.0, 6.0), 0.6),
    ((0.0, -15.0), 0.5),
    ((-10.0, -10.0), 0.2),
    ((20.0, 0.0), 0.8),
    ((3.0, 4.0), 0.7),
    ((-25.0, 2.0), 0.1),
    ((7.0, -24.0), 0.4),
    ((-1.0, 9.0), 0.9),
    ((15.0, 15.0), 0.55),
]


@pytest.mark.parametrize(("goal", "u"), GEOMETRIES)
def test_pure_pursuit_catches_a_fleeing_goal_at_the_closed_form_time(goal, u):
    r0 = math.hypot(*goal)
    expected = (r0 - R) / (V - u)
    result = chase(goal, {"type": "flee", "speed": u}, duration=expected + 2.0)
    m = result.metrics
    assert m["captured"]
    assert expected - 1e-9 <= m["capture_time"] <= expected + 1.0 / HZ + 1e-9
    los = np.unwrap(result.trajectory["los_true"])
    assert np.ptp(los) < 1e-9  # the line of sight never turns


@pytest.mark.parametrize(("law", "n"), [("pure_pursuit", 1.0), ("pn", 3.0), ("pn", 5.0)])
@pytest.mark.parametrize("u", [1.0, 1.3])
def test_a_goal_as_fast_as_the_robot_is_never_caught_and_the_range_never_falls(law, n, u):
    result = chase((9.0, -4.0), {"type": "flee", "speed": u}, law, n, duration=20.0)
    assert not result.metrics["captured"]
    range_ = result.trajectory["range_true"]
    assert np.all(np.diff(range_) >= -1e-9 * range_[1:])
    assert result.metrics["min_range"] == pytest.approx(math.hypot(9.0, -4.0), rel=1e-9)


def test_flee_when_close_keeps_its_base_until_the_robot_comes_near_then_flees():
    base = {"type": "line", "heading": math.pi, "speed": 0.3}  # towards the robot
    motion = {"type": "flee_when_close", "base": base, "distance": 6.0, "speed": 0.7}
    result = chase((15.0, 0.0), motion, duration=60.0)
    t, gx, r = (result.trajectory[k] for k in ("t", "goal_x", "range_true"))
    near = int(np.argmax(r <= 6.0))  # the first tick the robot is within the distance
    assert near > 0
    np.testing.assert_allclose(gx[:near], 15.0 - 0.3 * t[:near], atol=1e-12)  # the line
    turned = near + 2 * HZ  # it turns from heading π to 0 at 2 rad/s: in 1.6 s
    assert np.all(np.diff(gx[turned:]) > 0.0)  # then away (+x: the robot comes from −x)
    assert result.metrics["captured"]  # 0.7 < 1: caught all the same, later than on its line
    assert result.metrics["capture_time"] > (15.0 - R) / (V + 0.3) + 10.0


def test_jink_turns_across_the_line_of_sight_when_the_robot_closes_and_is_seeded():
    def path(seed):
        motion = Jink(np.random.default_rng(seed), 5.0, 0.0, None, 0.5, 100.0, 3.0, 1.0)
        pursuer = PursuerState(0.0, 0.0, 0.0, 0.0)
        states = [motion.state(k / 10.0, pursuer) for k in range(80)]
        return motion, states

    motion, states = path(1)
    headings = np.array([s.heading for s in states])
    # 5 m away, running along +x at 0.5 m/s: never within 3 m: no jink
    assert motion.jinks == 0 and np.all(headings == 0.0)
    motion = Jink(np.random.default_rng(1), 2.0, 0.0, None, 0.5, 100.0, 3.0, 1.0)
    pursuer = PursuerState(0.0, 0.0, 0.0, 0.0)
    states = [motion.state(k / 10.0, pursuer) for k in range(40)]
    assert motion.jinks == 2  # at 0 s and again at 2 s (a jink, then as long straight on)
    across = [wrap_to_pi(s.heading - math.atan2(s.y, s.x)) for s in states]
    np.testing.assert_allclose(np.abs(across[:10]), math.pi / 2.0, atol=1e-12)  # jinking
    assert len({s.heading for s in states[10:20]}) == 1  # then straight on
    np.testing.assert_allclose(np.abs(across[20:30]), math.pi / 2.0, atol=1e-12)
    first = Jink.state  # the side of the first jink, seed by seed
    sides = {
        seed: np.sign(first(Jink(np.random.default_rng(seed), 2.0, 0.0, None, 0.5, 100.0,
                                 3.0, 1.0), 0.0, pursuer).heading)
        for seed in range(8)
    }  # fmt: skip
    assert set(sides.values()) == {-1.0, 1.0}  # the side is drawn from the seed


def test_the_turn_rate_limits_how_fast_a_fleeing_goal_turns():
    motion = Flee(0.0, 0.0, 0.0, 1.0, 0.5)  # heading +x, 0.5 rad/s at most
    pursuer = PursuerState(0.0, 5.0, 0.0, 0.0)  # away from it is −y: −π/2
    headings = [motion.state(k * 0.1, pursuer).heading for k in range(40)]
    assert headings[0] == 0.0
    np.testing.assert_allclose(headings[1:10], [-0.05 * k for k in range(1, 10)], atol=1e-12)
    assert headings[-1] == pytest.approx(
        math.atan2(motion.state(3.9).y - 5.0, motion.state(3.9).x), abs=0.06
    )


def test_hide_ends_behind_the_obstacle_as_the_robot_sees_it_and_never_runs_through_it():
    motion = Hide(4.0, -3.0, 1.0, 3.0, 0.8, hold=100.0)
    motion.set_obstacles([(6.0, 2.0, 1.0), (30.0, 30.0, 2.0)])
    pursuer = PursuerState(0.0, 0.0, 0.0, 0.0)
    states = [motion.state(k / 60.0, pursuer) for k in range(60 * 20)]
    xy = np.array([(s.x, s.y) for s in states])
    assert np.min(np.hypot(xy[:, 0] - 6.0, xy[:, 1] - 2.0)) > 1.0  # never inside it
    away = math.atan2(2.0, 6.0)
    spot = (6.0 + 1.8 * math.cos(away), 2.0 + 1.8 * math.sin(away))
    assert math.dist(xy[-1], spot) < 0.05 and states[-1].speed < 0.1  # there, and staying
    # hidden: the segment from the robot to it passes through the obstacle
    gx, gy = xy[-1]
    along = np.clip((6.0 * gx + 2.0 * gy) / (gx * gx + gy * gy), 0.0, 1.0)
    assert math.hypot(along * gx - 6.0, along * gy - 2.0) < 1.0


def test_a_motion_that_takes_the_pursuer_is_called_with_it_and_a_path_motion_is_not():
    assert takes_pursuer(Flee(0.0, 0.0, None, 1.0, 1.0))
    assert not takes_pursuer(Line(0.0, 0.0, 0.0, 1.0))
    assert takes_pursuer(FleeWhenClose(Line(0.0, 0.0, 0.0, 1.0), 1.0, 1.0, 1.0))

    class Users:
        def state(self, t, pursuer=None): ...

    class Old:
        def state(self, t): ...

    assert takes_pursuer(Users()) and not takes_pursuer(Old())


def test_a_users_reactive_motion_sees_the_robot_each_tick():
    seen = []

    class Mirror:
        def state(self, t, pursuer):
            if pursuer is not None:
                seen.append((t, pursuer))
            x = 10.0 if pursuer is None else pursuer.x + 10.0
            return (x, 0.0, 0.0, 0.0 if pursuer is None else pursuer.speed)

    pbtrack.register("motion", "mirror_test", lambda start, rng: Mirror())
    try:  # this test's alone (a lambda cannot reach another test's worker processes)
        result = chase((10.0, 0.0), {"type": "mirror_test"}, duration=1.0)
    finally:
        plugins.unregister("motion", "mirror_test")
    assert [t for t, _ in seen[1:]] == list(result.trajectory["t"])  # the start, every tick
    np.testing.assert_allclose(result.trajectory["goal_x"], result.trajectory["robot_x"] + 10.0)


def test_a_reactive_base_for_flee_when_close_is_one_line_naming_the_key():
    with pytest.raises(ScenarioError, match=r"goal\.motion\.base.*fixed path"):
        chase((9.0, 0.0), {"type": "flee_when_close", "speed": 1.0,
                           "base": {"type": "flee", "speed": 1.0}})  # fmt: skip


def test_the_arc_step_has_no_cancellation_at_a_yaw_rate_just_above_zero():
    for rate in (1.5e-12, 1e-9, 1e-6, 0.3, -2.0):
        x, y, _ = unicycle_step(49.5, 20.6, 0.3948, 1.0, rate, 1.0 / 60.0)
        chord = 2.0 * math.sin(0.5 * rate / 60.0) / rate if rate else 1.0 / 60.0
        assert math.hypot(x - 49.5, y - 20.6) == pytest.approx(abs(chord), rel=1e-12)


@pytest.mark.slow
def test_a_hiding_goal_forces_searches_and_reacquisitions_that_the_metrics_count():
    overrides = {"camera.width": 160, "camera.height": 120, "world.duration": 45.0}
    scenario = pbtrack.load_scenario("vision/hide", overrides, seed=0, vary_start=True)
    result = pbtrack.run(scenario)
    m, t = result.metrics, result.trajectory
    searching = t["mode"] == "search"
    starts = np.flatnonzero(np.diff(searching.astype(int)) == 1) + 1
    ends = np.flatnonzero(np.diff(searching.astype(int)) == -1) + 1
    assert m["searches"] == len(starts) >= 2 and m["reacquisitions"] == len(ends) >= 2
    assert m["time_in_search"] == pytest.approx(np.sum(searching) / 60.0, abs=1.0 / 60.0)
    for end in ends:  # each search ended on the goal itself, seen again
        seen = np.flatnonzero(t["detected"][end - 60 : end + 1] == 1.0)
        assert seen.size, "the search ended without a sighting"
        k = end - 60 + seen[-1]
        assert abs(wrap_to_pi(t["los_est"][k] - t["los_true"][k])) < math.radians(3.0)
    for start in starts:  # and each began with the goal truly out of sight (behind a pillar)
        assert np.all(
            t["detected"][start - 60 : start][~np.isnan(t["detected"][start - 60 : start])] == 0.0
        )
    assert m["collisions"] == 0


class KeywordOnly:
    """A user's reactive motion that takes the pursuer by keyword only."""

    def __init__(self, start):
        self.start = start

    def state(self, t, *, pursuer=None):
        x = self.start[0] if pursuer is None else pursuer.x + 10.0
        return (x, 0.0, 0.0, 0.0 if pursuer is None else pursuer.speed)


def test_a_users_motion_may_take_the_pursuer_by_keyword_only():
    pbtrack.register("motion", "keyword_test", lambda start, rng: KeywordOnly(start))
    try:
        result = chase((10.0, 0.0), {"type": "keyword_test"}, duration=1.0)
    finally:
        plugins.unregister("motion", "keyword_test")
    np.testing.assert_allclose(result.trajectory["goal_x"], result.trajectory["robot_x"] + 10.0)


class Reacting:
    def __init__(self, start):
        self.start = start

    def state(self, t, pursuer):
        return (self.start[0] + pursuer.x, 0.0, 0.0, 0.0)  # fails on None


def test_a_reactive_users_motion_that_fails_at_load_says_the_robot_was_none():
    pbtrack.register("motion", "reacting_test", lambda start, rng: Reacting(start))
    try:
        with pytest.raises(ScenarioError, match=r"pursuer=None\) \(None: the robot is not placed"):
            chase((9.0, 0.0), {"type": "reacting_test"})
        base = {"type": "flee_when_close", "speed": 0.5, "base": {"type": "reacting_test"}}
        with pytest.raises(ScenarioError, match=r"goal\.motion\.base\.type"):
            chase((9.0, 0.0), base)
    finally:
        plugins.unregister("motion", "reacting_test")


def test_a_users_reactive_base_for_flee_when_close_is_refused_at_load():
    pbtrack.register("motion", "kw_base_test", lambda start, rng: KeywordOnly(start))
    try:
        base = {"type": "flee_when_close", "speed": 0.5, "base": {"type": "kw_base_test"}}
        with pytest.raises(ScenarioError, match=r"goal\.motion\.base\.type.*reacts to the robot"):
            chase((9.0, 0.0), base)
    finally:
        plugins.unregister("motion", "kw_base_test")
