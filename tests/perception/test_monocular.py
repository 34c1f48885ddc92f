"""Monocular range: from the blob's apparent size, with no depth read at all."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import pbtrack
from pbtrack.sensors.camera import Camera


class Untouchable(np.ndarray):
    """A depth image that fails the test when anything reads it."""

    def __getitem__(self, key):
        raise AssertionError("the depth image was read")

    def __array_ufunc__(self, *args, **kwargs):
        raise AssertionError("the depth image was read")


@pytest.fixture
def untouchable_depth(monkeypatch):
    render = Camera.render

    def guarded(self, window=None, pose=None):
        frame = render(self, window, pose)
        return dataclasses.replace(frame, depth=np.full_like(frame.depth, np.nan).view(Untouchable))

    monkeypatch.setattr(Camera, "render", guarded)


@pytest.fixture
def poisoned_depth(monkeypatch):
    """Every depth image the camera gives is NaN."""
    render = Camera.render

    def poisoned(self, window=None, pose=None):
        frame = render(self, window, pose)
        return dataclasses.replace(frame, depth=np.full_like(frame.depth, np.nan))

    monkeypatch.setattr(Camera, "render", poisoned)


def _run(world, mode, duration=12.0):
    scenario = pbtrack.load_scenario(
        "chase_vision", {"world.duration": duration, "perception.range": mode}
    )
    return pbtrack.run(scenario, world)


def test_monocular_tracking_never_reads_the_depth(world, untouchable_depth):
    result = _run(world, "size")
    t = result.trajectory
    seen = np.isfinite(t["range_est"])
    assert seen.mean() > 0.9 and np.all(np.isfinite(t["los_est"][seen]))
    far = seen & (t["range_true"] > 2.0)
    relative = (t["range_est"][far] - t["range_true"][far]) / t["range_true"][far]
    assert np.sqrt(np.mean(relative**2)) < 0.10  # range from size, within 10 %
    assert result.metrics["los_rmse_in_view_deg"] < 0.1


def test_depth_with_holes_falls_back_on_the_apparent_size(world, poisoned_depth):
    """An RGB-D camera whose depth has no valid pixel on the blob: the range comes from the
    blob's size, and tracking goes on."""
    result = _run(world, "depth", duration=6.0)
    t = result.trajectory
    seen = np.isfinite(t["los_est"])
    assert seen.mean() > 0.9 and np.all(np.isfinite(t["range_est"][seen]))


def test_a_monocular_robot_catches_the_goal(world):
    result = _run(world, "size", duration=40.0)
    assert result.metrics["captured"]
    t = result.trajectory
    far = np.isfinite(t["range_est"]) & (t["range_true"] > 2.0)
    relative = (t["range_est"][far] - t["range_true"][far]) / t["range_true"][far]
    assert np.sqrt(np.mean(relative**2)) < 0.10


def test_the_guard_catches_a_tracker_that_reads_depth(world, untouchable_depth):
    with pytest.raises(AssertionError, match="depth image was read"):
        _run(world, "depth", duration=2.0)
