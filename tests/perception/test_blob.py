"""The blob detector and the bearing it gives, on synthetic images."""

import math

import cv2
import numpy as np
import pytest

from pbtrack.config.schema import CameraConfig
from pbtrack.perception.blob import HsvThresholds, detect_blobs
from pbtrack.sensors.camera import Intrinsics

RED = HsvThresholds.for_color((1.0, 0.0, 0.0), 10.0, 120, 60)
INTRINSICS = Intrinsics.from_config(CameraConfig(width=320, height=240, hfov=math.radians(60)))


def detect_blob(*args, **kwargs):
    """The best candidate, or None."""
    found = detect_blobs(*args, **kwargs)
    return found[0] if found else None


def _image(background=(140, 142, 130)):
    return np.full((240, 320, 3), background, np.uint8)


def _disc(image, u, v, radius, color=(230, 0, 0)):
    # sub-pixel centre with cv2's fixed-point shift; pixel centres at integer coordinates
    shift = 8
    centre = (round(u * 2**shift), round(v * 2**shift))
    cv2.circle(image, centre, round(radius * 2**shift), color, -1, cv2.LINE_8, shift)
    return image


def test_intrinsics_from_the_horizontal_field_of_view():
    assert INTRINSICS.fx == pytest.approx(160 / math.tan(math.radians(30)))
    assert INTRINSICS.fy == INTRINSICS.fx
    assert (INTRINSICS.cx, INTRINSICS.cy) == (160.0, 119.0)  # TinyRenderer's (measured)
    egl = Intrinsics.from_config(CameraConfig(renderer="egl"))
    assert (egl.cx, egl.cy) == (159.5, 119.5)  # OpenGL samples pixel centres
    # the vertical field of view follows from the aspect ratio: 2 atan(tan 30° · 3/4)
    assert math.degrees(INTRINSICS.vfov) == pytest.approx(
        2 * math.degrees(math.atan(math.tan(math.radians(30)) * 0.75))
    )


@pytest.mark.parametrize(
    ("u", "v"), [(160.0, 120.0), (230.25, 80.5), (17.75, 200.0), (300.5, 30.25)]
)
@pytest.mark.parametrize("radius", [3.0, 6.5, 15.0])
def test_a_blob_at_a_known_pixel_gives_its_bearing_within_005_deg(u, v, radius):
    detection = detect_blob(_disc(_image(), u, v, radius), RED)
    assert detection is not None
    bearing = math.atan2(INTRINSICS.ray(detection.u, detection.v)[0], 1.0)
    expected = math.atan2(INTRINSICS.ray(u, v)[0], 1.0)
    assert math.degrees(abs(bearing - expected)) < 0.05


def test_an_empty_image_gives_no_detection():
    assert detect_blob(_image(), RED) is None
    assert detect_blobs(_image(), RED) == []
    # a grey, a yellow and a blue object are not the goal either
    image = _image()
    cv2.rectangle(image, (10, 10), (60, 60), (200, 200, 200), -1)
    cv2.rectangle(image, (100, 100), (140, 140), (230, 180, 20), -1)
    cv2.circle(image, (250, 60), 12, (20, 40, 230), -1)
    assert detect_blob(image, RED) is None


def test_a_distractor_of_nearby_hue_is_rejected_by_shape_and_hue():
    image = _disc(_image(), 100.0, 120.0, 5.0)  # the goal: a small red disc
    cv2.rectangle(image, (200, 90), (240, 130), (255, 64, 0), -1)  # orange-red square, hue 7.5
    candidates = detect_blobs(image, RED)
    assert len(candidates) == 2  # the square passes the colour threshold ...
    assert candidates[0].u == pytest.approx(100.0, abs=0.3)  # ... but the disc wins
    assert candidates[0].confidence > 3 * candidates[1].confidence


def test_a_same_colour_box_loses_to_the_ball_by_size_at_its_depth():
    image = _disc(_image(), 100.0, 120.0, 4.0)
    cv2.circle(image, (220, 120), 14, (230, 0, 0), -1)  # a red disc far too big for a ball...
    depth = np.full((240, 320), 20.0, np.float32)  # ... when both are 20 m away
    radius_scale = INTRINSICS.fx * 0.25
    assert radius_scale / 20.0 == pytest.approx(3.46, abs=0.01)  # the ball's radius there [px]
    best = detect_blob(image, RED, depth=depth, radius_scale=radius_scale)
    assert best is not None and best.u == pytest.approx(100.0, abs=0.3)


def test_prediction_picks_the_blob_where_the_goal_is_expected():
    image = _disc(_disc(_image(), 60.0, 120.0, 5.0), 260.0, 120.0, 5.0)
    assert detect_blob(image, RED, predicted=(255.0, 118.0)).u == pytest.approx(260.0, abs=0.3)
    assert detect_blob(image, RED, predicted=(65.0, 118.0)).u == pytest.approx(60.0, abs=0.3)
