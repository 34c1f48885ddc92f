"""The blob's depth from its interior: the anti-aliased rim can show the ground in front of
the ball, nearer than the ball, and bias the range short within a metre or two."""

from __future__ import annotations

import numpy as np
import pytest

import pbtrack
from pbtrack.perception.blob import Blob


def _disc(radius=5, centre=(20, 12)):
    rows, cols = np.mgrid[0:40, 0:40]
    inside = (rows - centre[1]) ** 2 + (cols - centre[0]) ** 2 <= radius**2
    r, c = np.nonzero(inside)
    bbox = (int(c.min()), int(r.min()), int(np.ptp(c)) + 1, int(np.ptp(r)) + 1)
    return Blob(float(c.mean()), float(r.mean()), len(r), bbox, 0.8, 1.0, r, c)


def test_the_interior_is_the_blob_less_its_rim():
    blob = _disc()
    rows, cols = blob.interior
    inner = set(zip(rows.tolist(), cols.tolist(), strict=True))
    whole = set(zip(blob.rows.tolist(), blob.cols.tolist(), strict=True))
    assert inner < whole
    for r, c in whole - inner:  # each rim pixel has a neighbour outside the blob
        assert any((r + dr, c + dc) not in whole for dr in (-1, 0, 1) for dc in (-1, 0, 1))
    for r, c in inner:
        assert all((r + dr, c + dc) in whole for dr in (-1, 0, 1) for dc in (-1, 0, 1))


def test_a_blob_too_thin_for_an_interior_keeps_its_pixels():
    blob = _disc(radius=1)  # a plus of 5 pixels: no pixel has all 8 neighbours in it
    rows, cols = blob.interior
    assert np.array_equal(rows, blob.rows) and np.array_equal(cols, blob.cols)


def _near_range_error(world, depth_from):
    scenario = pbtrack.load_scenario(
        "chase_vision", {"camera.latency": 0.06, "perception.depth_from": depth_from}, seed=9
    )
    frames = pbtrack.run(scenario, world).frames
    near = (frames["range_true"] < 1.5) & (frames["accepted"] > 0.5)
    return (frames["range_depth"] - frames["range_true"])[near]


@pytest.mark.parametrize(("depth_from", "worst"), [("blob", -0.04), ("interior", -0.02)])
def test_the_rim_biases_the_range_short_near_the_goal_and_the_interior_does_not(
    world, depth_from, worst
):
    error = _near_range_error(world, depth_from)
    if depth_from == "blob":
        assert error.min() < worst  # measured: −0.056 m near 1 m
    else:
        assert error.min() > worst  # measured: +0.008 m at worst
