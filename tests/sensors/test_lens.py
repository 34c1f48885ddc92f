"""Lens distortion: OpenCV's model applied to the rendered image, and undone by the
tracker with the calibration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pbtrack.errors import ScenarioError
from pbtrack.perception.detector import HsvBlobDetector
from pbtrack.resolve import load_scenario
from pbtrack.sensors.camera import Camera, Intrinsics

BARREL = (-0.3, 0.1, 0.001, -0.001, 0.0)


def _intrinsics(distortion=BARREL):
    scenario = load_scenario("chase_vision", {"camera.distortion": distortion})
    return Intrinsics.from_config(scenario.camera)


def test_distortion_then_undistortion_round_trips_within_a_tenth_of_a_pixel():
    k = _intrinsics()
    for u in np.linspace(0.0, 319.0, 17):
        for v in np.linspace(0.0, 239.0, 13):
            assert k.undistort(*k.distort(u, v)) == pytest.approx((u, v), abs=0.1)
            assert k.distort(*k.undistort(u, v)) == pytest.approx((u, v), abs=0.1)


def test_the_centre_stays_and_barrel_distortion_pulls_the_edges_in():
    k = _intrinsics()
    assert k.distort(k.cx, k.cy) == pytest.approx((k.cx, k.cy))
    u, _ = k.distort(310.0, k.cy)
    assert k.cx < u < 310.0  # barrel (k1 < 0): toward the centre


def _goal_bearing(world, distortion, undistort):
    """The bearing [rad] of the goal seen off-centre (at ~22° of the 60° view), from its blob."""
    scenario = load_scenario(
        "chase_vision", {"goal.x": 6.0, "goal.y": 0.0, "camera.distortion": distortion}
    )
    world.build(scenario)
    camera = Camera(world, scenario.camera)
    camera.set_pan(math.radians(-22.0))  # the goal to the left of the image's centre
    frame = camera.render()
    blob = HsvBlobDetector(color=scenario.goal.color).detect(frame.rgb, frame.depth)[0]
    k = camera.intrinsics
    u, v = k.undistort(blob.u, blob.v) if undistort else (blob.u, blob.v)
    ray = frame.rotation @ k.ray(u, v)
    truth = np.array([6.0, 0.0, scenario.goal.radius]) - frame.position
    return math.atan2(ray[1], ray[0]), math.atan2(truth[1], truth[0])


def test_the_tracker_undoes_the_lens(world):
    ideal, truth = _goal_bearing(world, None, False)
    corrected, _ = _goal_bearing(world, BARREL, True)
    raw, _ = _goal_bearing(world, BARREL, False)
    assert abs(ideal - truth) < math.radians(0.1)
    assert abs(corrected - truth) < math.radians(0.1)  # undistorted with the calibration
    assert abs(raw - truth) > math.radians(1.0)  # the lens ignored: degrees off


def test_a_window_of_the_distorted_image_is_the_whole_images_pixels(world):
    scenario = load_scenario(
        "chase_vision", {"goal.x": 6.0, "goal.y": 0.0, "camera.distortion": BARREL}
    )
    world.build(scenario)
    camera = Camera(world, scenario.camera)
    camera.set_pan(math.radians(-22.0))
    whole = camera.render()
    for window in ((40, 120, 180, 300), (0, 64, 256, 320), (200, 240, 0, 50)):
        top, bottom, left, right = window
        part = camera.render(window)
        step = np.abs(part.rgb.astype(int) - whole.rgb[top:bottom, left:right])
        assert step.max() <= 2 and np.mean(step > 0) < 0.02, window


def test_no_distortion_written_out_is_no_lens():
    assert _intrinsics((0.0, 0.0, 0.0, 0.0, 0.0)).distortion is None


@pytest.mark.parametrize("distortion", [(-50.0, -50.0, 0, 0, -50.0), (-1.0, 0, 0, 0, 0)])
def test_a_lens_that_folds_the_image_is_refused(distortion):
    with pytest.raises(ScenarioError, match=r"camera\.distortion: folds the image"):
        load_scenario("chase_vision", {"camera.distortion": list(distortion)})


def test_an_uncalibrated_tracker_takes_the_lens_for_a_pinhole():
    from pbtrack.tracker.vision import VisionPerception

    lens = {"camera.distortion": BARREL}
    calibrated = VisionPerception(load_scenario("chase_vision", lens))
    uncalibrated = VisionPerception(
        load_scenario("chase_vision", {**lens, "perception.undistort": False})
    )
    assert calibrated.intrinsics.distortion == BARREL
    assert uncalibrated.intrinsics.distortion is None
    assert uncalibrated.intrinsics.fx == calibrated.intrinsics.fx
