"""The top view: its framing keeps everything drawn inside the picture, its field of view
reaches as far as the camera can find the goal, and the estimate is placed from the robot."""

import math

import numpy as np
import pytest

from pbtrack.actuation.base import BaseState
from pbtrack.goal.motion import GoalState
from pbtrack.output.topview import (
    FOV,
    HEADER,
    PAPER,
    ROBOT,
    TopDown,
    camera_reach,
    estimated_goal,
)
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.obstacles import Circle
from pbtrack.resolve import load_scenario


def _state(x, y, yaw=0.0):
    return BaseState(x, y, yaw, 0.0, 0.0)


def _goal(x, y):
    return GoalState(x, y, 0.0, 0.0)


def _inside(view, points):
    pixels = view.to_pixels(points)
    return np.all((pixels >= 0) & (pixels <= view.side - 1))


def test_every_drawn_position_of_robot_and_goal_stays_inside_the_frame():
    """A robot spiralling out to 40 m and a goal running off the other way, far past the
    frame the view starts with: after each instant, every position recorded so far lies
    inside the map, and the robot is drawn where it is."""
    view = TopDown(load_scenario("chase_vision"))
    start_scale = view.scale
    for k in range(400):
        angle = 0.05 * k
        robot = _state(0.1 * k * math.cos(angle), 0.1 * k * math.sin(angle), angle)
        goal = _goal(14.0 - 0.12 * k, 8.0 + 0.05 * k)
        view.record(robot, goal, "navigate" if k < 200 else "search")
        robots, goals = view.paths()
        assert _inside(view, robots) and _inside(view, goals), k
        if k % 50 == 0 or k == 399:
            image = view.draw(robot, goal, 0.0, None, 0.1 * k, "navigate")
            assert image.shape == view.shape
            u, v = np.round(view.to_pixels(np.array([robot.x, robot.y]))[0]).astype(int)
            near = image[HEADER + v - 3 : HEADER + v + 4, u - 3 : u + 4].reshape(-1, 3)
            assert np.any(np.all(near == ROBOT, axis=1))  # the body, filled in its colour
    assert view.scale < 0.5 * start_scale  # it widened to keep them in


def test_an_estimate_and_a_fitted_circle_far_outside_widen_the_frame_too():
    """A wrong estimate 70 m off and a fitted circle at the edge are drawn in the picture."""
    view = TopDown(load_scenario("chase_vision"))
    robot, goal = _state(0.0, 0.0), _goal(14.0, 8.0)
    view.record(robot, goal)
    guess = (10.0, 70.0)
    ring = Circle(-20.0, -5.0, 2.0)
    view.draw(robot, goal, 0.0, guess, 0.0, "search", [ring])
    assert _inside(view, np.array([guess]))
    corners = np.array([[ring.x - ring.radius, ring.y - ring.radius], [ring.x + 2, ring.y + 2]])
    assert _inside(view, corners)


def test_the_field_of_view_reaches_as_far_as_the_camera_finds_the_goal():
    """The goal's disc shrinks to min_area pixels at d = f R / sqrt(min_area / π); with
    min_area 400 that is about 6 m, well inside the frame: the wedge is tinted up to it along
    the camera's axis and not beyond."""
    scenario = load_scenario("chase_vision", {"perception.min_area": 400})
    focal = 160 / math.tan(math.radians(30))
    expected = focal * scenario.goal.radius / math.sqrt(400 / math.pi)
    assert camera_reach(scenario) == pytest.approx(expected)
    assert camera_reach(load_scenario("chase_vision")) == scenario.camera.far  # 60 m: the far plane
    view = TopDown(scenario)
    robot = _state(0.0, 0.0, 0.0)
    image = view.draw(robot, _goal(14.0, 8.0), math.radians(-20.0), None, 0.0, "navigate")
    axis = math.radians(-20.0)
    for fraction, tinted in ((0.9, True), (1.1, False)):
        point = fraction * expected * np.array([math.cos(axis), math.sin(axis)])
        u, v = np.round(view.to_pixels(point)[0]).astype(int)
        pixel = image[HEADER + v, u].astype(int)
        if tinted:
            assert np.abs(pixel - (0.35 * np.array(FOV) + 0.65 * np.array(PAPER))).max() <= 2
        else:
            assert tuple(pixel) == PAPER


def test_the_estimate_is_placed_from_the_robot_as_it_believes_itself_to_be():
    """σ̂ is taken in the odometry's world: with the odometry's heading 0.1 rad off, the
    estimated goal lies at σ̂ − 0.1 rad from the true robot, r̂ away."""
    estimate = LosEstimate(0.6, 0.0, 5.0, True)
    truth = _state(1.0, 2.0, 0.3)
    odometry = _state(1.5, 2.5, 0.4)
    x, y = estimated_goal(estimate, odometry, truth)
    assert (x, y) == pytest.approx((1.0 + 5.0 * math.cos(0.5), 2.0 + 5.0 * math.sin(0.5)))
    assert estimated_goal(None, odometry, truth) is None
