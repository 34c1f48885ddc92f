"""The detector contract's optional parts: a box, a mask, the detector's own range; and a
disc's depth taken off the robot's own body."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pbtrack
from pbtrack import plugins
from pbtrack.perception.detector import _as_blob

SHAPE = (20, 30, 3)


def test_a_mask_gives_the_blob_its_pixels_and_a_box_its_inscribed_disc():
    mask = np.zeros(SHAPE[:2], bool)
    mask[4:7, 10:14] = True
    blob = _as_blob(pbtrack.Detection(u=11.5, v=5.0, radius=2.0, score=1.0, mask=mask), SHAPE)
    assert blob.own_pixels and blob.area == 12 and blob.bbox == (10, 4, 4, 3)
    assert (blob.u, blob.v) == (11.5, 5.0)  # the detector's own centre
    boxed = _as_blob(type("Boxed", (), {"box": (8, 3, 5, 5), "score": 0.5})(), SHAPE)
    assert (boxed.u, boxed.v, boxed.bbox) == (10.0, 5.0, (8, 3, 5, 5))
    assert boxed.area == 21 and not boxed.own_pixels  # the lattice points within 2.5 px
    ranged = _as_blob(pbtrack.Detection(u=10.0, v=5.0, radius=2.0, score=1.0, range=4.5), SHAPE)
    assert ranged.range == 4.5


@pytest.mark.parametrize(
    ("fields", "words"),
    [
        ({"mask": np.zeros((20, 31), bool)}, "20×30 boolean array"),
        ({"mask": np.zeros((20, 30), bool)}, "20×30 boolean array"),  # nothing set
        ({"mask": np.ones((20, 30), np.uint8)}, "20×30 boolean array"),
        ({"range": -1.0}, "positive number of metres"),
        ({"range": math.nan}, "positive number of metres"),
    ],
)
def test_a_wrong_mask_or_range_is_named(fields, words):
    item = pbtrack.Detection(u=10.0, v=5.0, radius=2.0, score=1.0, **fields)
    with pytest.raises(ValueError, match=words):
        _as_blob(item, SHAPE)


def test_an_item_without_a_place_is_named():
    with pytest.raises(ValueError, match="u, v and radius, or a box"):
        _as_blob(type("Nowhere", (), {"score": 1.0})(), SHAPE)


class _RedPixels:
    """Red pixels as a mask, or as a disc with the detector's own range (depth + offset)."""

    def __init__(self, mode: str = "mask", offset: float = 0.0) -> None:
        self.mode, self.offset = mode, offset

    def detect(self, image, depth):
        red = (image[..., 0] > 150) & (image[..., 1] < 80)
        rows, cols = np.nonzero(red)
        if rows.size < 4:
            return []
        u, v, radius = float(cols.mean()), float(rows.mean()), math.sqrt(rows.size / math.pi)
        if self.mode == "mask":
            return [pbtrack.Detection(u, v, radius, 1.0, mask=red)]
        own = float(np.min(depth[red])) + 0.25 + self.offset  # the ball's radius is 0.25 m
        return [pbtrack.Detection(u, v, radius, 1.0, range=own)]


def _range_error(world, detector, options=None, **overrides):
    scenario = pbtrack.load_scenario(
        "chase_vision",
        {
            "world.duration": 4.0,
            "perception.detector": detector,
            "perception.detector_options": options or {},
            **overrides,
        },
    )
    frames = pbtrack.run(scenario, world).frames
    accepted = frames["accepted"] > 0.5
    assert accepted.sum() > 40
    return (frames["range_depth"] - frames["range_true"])[accepted]


@pytest.fixture
def red_pixels():
    pbtrack.register("detector", "red_pixels", _RedPixels)
    yield "red_pixels"
    plugins.unregister("detector", "red_pixels")


def test_a_mask_gives_the_range_hsv_blob_gives_and_a_range_is_taken_as_it_is(world, red_pixels):
    own = _range_error(world, "hsv_blob")
    masked = _range_error(world, red_pixels, {"mode": "mask"})
    assert np.max(np.abs(masked - own)) < 0.03  # nearly the same pixels (measured 0.023 m)
    offset = _range_error(world, red_pixels, {"mode": "range", "offset": 0.5})
    assert np.median(offset) == pytest.approx(0.5, abs=0.03)  # its range, not the depth's


@pytest.mark.slow
def test_a_disc_near_the_goal_takes_no_depth_from_the_robots_deck(world):
    """The examples' red_threshold gives a disc; within a metre it spans the deck."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[2] / "examples"))
    try:
        scenario = pbtrack.load_scenario(
            "chase_vision",
            {"world.duration": 20.0, "goal.x": 6.0, "goal.y": 3.0,
             "perception.detector": "red_threshold:make"},
            seed=0,
        )  # fmt: skip
        result = pbtrack.run(scenario, world)
    finally:
        sys.path.remove(str(Path(__file__).parents[2] / "examples"))
    assert result.metrics["end_reason"] == "captured"
    frames = result.frames
    near = (frames["range_true"] < 1.2) & (frames["accepted"] > 0.5)
    assert near.sum() >= 5
    error = (frames["range_depth"] - frames["range_true"])[near]
    assert error.min() > -0.05  # measured −0.25 m with the deck's depths taken
