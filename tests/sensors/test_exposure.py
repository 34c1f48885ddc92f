"""Motion blur: a frame integrates the scene over ``camera.exposure``, the camera and the
goal moved along their motion; the blur's length is the image motion over the exposure."""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb
import pytest

from pbtrack.perception.detector import HsvBlobDetector
from pbtrack.resolve import load_scenario
from pbtrack.sensors.camera import Camera, CameraMotion
from pbtrack.sensors.imaging import to_linear
from pbtrack.sim.runner import run_scenario

EXPOSURE = 1.0 / 60.0  # [s]
POST_ROWS = slice(52, 76)  # where the post stands against the ground


def _scene(world, exposure=EXPOSURE, goal=(40.0, 25.0)):
    """A white post 6 m straight ahead (in the middle of the image), the goal out of view."""
    scenario = load_scenario(
        "chase_vision",
        {
            "goal.x": goal[0],
            "goal.y": goal[1],
            "goal.motion": {"type": "stationary"},
            "camera.exposure": exposure,
            "camera.auto_exposure": False,  # the same gain in every render compared
            "obstacles": [
                {"type": "box", "x": 6.0, "y": 0.0, "size": [0.3, 0.3, 3.0], "color": [1, 1, 1]}
            ],
        },
    )
    world.build(scenario, obstacles=list(scenario.obstacles))
    return scenario, Camera(world, scenario.camera)


def _still(goal=(40.0, 25.0)):
    return CameraMotion((0.0, 0.0), 0.0, 0.0, 0.0, (*goal, 0.0, 0.0))


def _profile(rgb, rows=POST_ROWS):
    """Linear intensity along ``rows`` (those that cross the post)."""
    return to_linear(rgb[rows]).mean(axis=(0, 2)).astype(np.float64)


def _overlap(j, length):
    """How much of pixel j ([j − ½, j + ½]) a box [−L/2, L/2] covers."""
    return max(0.0, min(j + 0.5, 0.5 * length) - max(j - 0.5, -0.5 * length))


def _blur_length(sharp, blurred, rows=None):
    """The length [px] of the box filter that, run along the rows of ``sharp``, best gives
    ``blurred`` (least squares over lengths in tenths of a pixel)."""
    rows = rows or POST_ROWS
    a, b = _profile(sharp, rows), _profile(blurred, rows)
    best, best_error = 0.0, math.inf
    for length in np.arange(0.1, 40.0, 0.1):
        half = math.ceil(0.5 * length + 0.5)
        taps = np.arange(-half, half + 1)  # each pixel's share of the centred box
        kernel = np.array([_overlap(j, length) for j in taps])
        kernel /= kernel.sum()
        error = float(np.sum((np.convolve(a, kernel, mode="same") - b)[40:-40] ** 2))
        if error < best_error:
            best, best_error = float(length), error
    return best


@pytest.mark.parametrize("rate", [2.0, 4.0])
@pytest.mark.parametrize("source", ["base", "pan"])
def test_the_blur_is_as_long_as_the_turn_during_the_exposure(world, rate, source):
    _, camera = _scene(world)
    camera.begin_frame(0, _still())
    sharp = camera.render().rgb
    yaw, pan = (rate, 0.0) if source == "base" else (0.0, rate)
    camera.begin_frame(1, CameraMotion((0.0, 0.0), yaw, pan, 0.0, (40.0, 25.0, 0.0, 0.0)))
    blurred = camera.render().rgb
    expected = rate * EXPOSURE * camera.intrinsics.fx  # [px]: 9.2 and 18.5
    measured = _blur_length(sharp, blurred)
    print(f"blur {measured:.1f} px, expected {expected:.1f} px")
    assert measured == pytest.approx(expected, rel=0.2)


def test_a_still_camera_gives_the_instant_image_and_no_exposure_changes_nothing(world):
    _, camera = _scene(world, exposure=0.0)
    camera.begin_frame(0, None)
    instant = camera.render()
    _, camera = _scene(world)
    camera.begin_frame(0, _still())
    exposed = camera.render()
    assert np.array_equal(instant.rgb, exposed.rgb)
    assert np.array_equal(instant.depth, exposed.depth)


def test_a_goal_crossing_the_view_is_smeared_along_its_motion(world):
    goal, speed = (4.0, 0.0), 6.0  # crossing at 6 m/s, 4 m ahead (≈ 6.7 px over 1/60 s)
    scenario, camera = _scene(world, goal=goal)
    world.set_goal_position(*goal)
    detector = HsvBlobDetector(color=scenario.goal.color)
    camera.begin_frame(0, _still(goal))
    still = camera.render().rgb
    camera.begin_frame(1, CameraMotion((0.0, 0.0), 0.0, 0.0, 0.0, (*goal, 0.0, speed)))
    moving = camera.render().rgb
    ball = detector.detect(still, None)[0]
    rows = slice(round(ball.v) - 3, round(ball.v) + 4)  # through the ball's middle
    camera_x = camera.pose()[0][0]
    smear = camera.intrinsics.fx * speed * EXPOSURE / (goal[0] - camera_x)  # [px]
    assert _blur_length(still, moving, rows) == pytest.approx(smear, rel=0.2)
    assert detector.detect(moving, None)[0].u == pytest.approx(ball.u, abs=0.5)  # centred
    assert _blur_length(still, moving) == pytest.approx(0.0, abs=1.0)  # the post stays sharp


def test_the_world_is_put_back_bit_for_bit_after_a_blurred_frame(world):
    _, camera = _scene(world)
    client = world.client

    def state():
        return (
            pb.getBasePositionAndOrientation(world.robot_id, physicsClientId=client),
            pb.getBaseVelocity(world.robot_id, physicsClientId=client),
            [
                pb.getJointState(world.robot_id, j, physicsClientId=client)[:2]
                for j in range(pb.getNumJoints(world.robot_id, physicsClientId=client))
            ],
            pb.getBasePositionAndOrientation(world.goal_id, physicsClientId=client),
        )

    before = state()
    camera.begin_frame(0, CameraMotion((1.0, 0.5), 2.0, 1.0, 0.5, (40.0, 25.0, 0.3, 0.0)))
    camera.render()
    assert state() == before


def test_a_run_with_exposure_tracks_and_repeats_bit_for_bit(world):
    overrides = {"camera.exposure": 0.03, "world.duration": 3.0, "camera.pan_rate": 6.0}
    first = run_scenario(load_scenario("chase_vision", overrides), world)
    again = run_scenario(load_scenario("chase_vision", overrides), world)
    assert first.trajectory.keys() == again.trajectory.keys()
    for column, values in first.trajectory.items():
        np.testing.assert_array_equal(values, again.trajectory[column], err_msg=column)
    assert first.metrics["detection_rate"] == 1.0
    assert first.metrics["los_rmse_in_view_deg"] < 0.1
    assert math.isfinite(first.metrics["los_rmse_all_deg"])


def test_blurred_renders_of_one_frame_agree(world):
    # a window, then the whole image (for a video): the same pixels where they overlap
    _, camera = _scene(world)
    camera.set_pan(0.1)
    camera.begin_frame(0, CameraMotion((0.5, 0.0), 0.5, 3.0, 0.0, (40.0, 25.0, 0.0, 0.0)))
    window = camera.render((40, 100, 140, 220)).rgb
    whole = camera.render().rgb
    again = camera.render().rgb
    assert np.array_equal(whole, again)
    assert np.abs(whole[40:100, 140:220].astype(int) - window.astype(int)).max() <= 1
