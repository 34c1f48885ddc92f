"""The ``threshold`` detector: every piece of the goal's hue, biggest first, with its mask."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pbtrack.perception.detector import ScenarioDetector
from pbtrack.resolve import load_scenario


def _image():
    image = np.full((60, 80, 3), 90, np.uint8)
    rows, cols = np.mgrid[0:60, 0:80]
    big = (rows - 30) ** 2 + (cols - 20) ** 2 <= 9**2
    small = (rows - 20) ** 2 + (cols - 60) ** 2 <= 4**2
    image[big | small] = (230, 10, 10)
    image[5:8, 5:8] = (10, 10, 230)  # blue: not the goal's hue
    return image, big, small


def test_every_piece_of_the_hue_is_a_detection_biggest_first():
    scenario = load_scenario("chase_vision", {"perception.detector": "threshold"})
    detector = ScenarioDetector(scenario, fx=277.0)
    image, big, small = _image()
    found = detector.detect(image, None, None)
    assert len(found) == 2
    first, second = found
    assert first.area == int(big.sum()) and second.area == int(small.sum())
    assert (first.u, first.v) == pytest.approx((20.0, 30.0), abs=1e-9)
    assert first.radius == pytest.approx(math.sqrt(big.sum() / math.pi))
    assert first.own_pixels  # its mask: the pixels are the goal's own
