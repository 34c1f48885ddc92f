"""The LOS error over frames and over every control tick."""

import math

import numpy as np
import pytest

import pbtrack
from pbtrack.sim.metrics import vision_metrics


def _constructed(los_est, frame_ticks, visible, range_true=10.0):
    ticks = len(los_est)
    t = np.arange(ticks) / 60.0
    trajectory = {
        "t": t,
        "los_true": np.zeros(ticks),
        "los_est": np.asarray(los_est, dtype=float),
        "los_rate_true": np.zeros(ticks),
        "los_rate_est": np.zeros(ticks),
        "range_true": np.full(ticks, range_true),
        "range_est": np.full(ticks, range_true),
    }
    n = len(frame_ticks)
    frames = {
        "t": t[frame_ticks],
        "visible": np.asarray(visible, dtype=float),
        "accepted": np.ones(n),
        "false_detection": np.zeros(n),
        "rendered": np.ones(n),
    }
    return trajectory, frames


def test_every_tick_error_counts_the_ticks_between_frames_and_out_of_view():
    errors = 0.01 * np.arange(10)  # [rad] at ticks 0..9
    trajectory, frames = _constructed(errors, [0, 5], [1.0, 0.0])  # hidden from frame 5 on
    metrics = vision_metrics(trajectory, frames)
    assert metrics["los_rmse_in_view_deg"] == pytest.approx(0.0)  # the one judged frame, tick 0
    expected = math.degrees(math.sqrt(np.mean(errors**2)))  # ticks 0..9, hidden or not
    assert metrics["los_rmse_all_deg"] == pytest.approx(expected)


def test_the_every_tick_error_starts_at_the_first_sighting_and_leaves_out_the_near_goal():
    errors = np.array([np.nan, np.nan, 0.02, 0.04, 0.5, 0.5])  # no estimate before tick 2
    trajectory, frames = _constructed(errors, [0, 2], [1.0, 1.0])
    trajectory["range_true"][4:] = 1.0  # within 2 m: left out
    expected = math.degrees(math.sqrt((0.02**2 + 0.04**2) / 2))
    assert vision_metrics(trajectory, frames)["los_rmse_all_deg"] == pytest.approx(expected)


def test_tracking_rate_and_wrong_target_fraction_count_frames():
    trajectory, frames = _constructed(np.zeros(8), [0, 1, 2, 3, 4, 5, 6, 7], [1] * 6 + [0, 0])
    frames["accepted"] = np.array([1, 1, 1, 1, 0, 1, 1, 0], float)
    frames["false_detection"] = np.array([0, 0, 1, 0, 0, 1, 1, 0], float)
    metrics = vision_metrics(trajectory, frames)
    assert metrics["wrong_target_fraction"] == pytest.approx(3 / 6)  # of the 6 accepted
    assert metrics["tracking_rate"] == pytest.approx(3 / 8)  # frames 0, 1, 3 of all 8
    assert metrics["detection_rate"] == pytest.approx(3 / 6)  # of the 6 with the goal in view
    assert metrics["false_detections"] == 3


def test_a_slow_camera_shows_between_frames(world):
    """At 2 frames/s, PN flies 29 ticks of every 30 on the filter's prediction."""
    fast, slow = (
        pbtrack.run(
            pbtrack.load_scenario("chase_vision", {"world.duration": 12.0, "camera.rate_hz": rate}),
            world,
        ).metrics
        for rate in (15, 2)
    )
    assert fast["los_rmse_all_deg"] >= fast["los_rmse_in_view_deg"] * 0.5
    assert slow["los_rmse_all_deg"] > 3 * slow["los_rmse_in_view_deg"]
    assert slow["los_rmse_all_deg"] > 3 * fast["los_rmse_all_deg"]
