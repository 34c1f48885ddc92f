"""The measure of agreement with (31) is able to fail: a wrong N reads far off the curve."""

import math

import numpy as np

from pbtrack.analysis import closed_form_curve, closed_form_deviation, distance_to_path


def _trajectory(points, n, c):
    points = np.asarray(points)
    return {
        "mode": np.array(["navigate"] * len(points), dtype=object),
        "robot_x": points[:, 0],
        "robot_y": points[:, 1],
        "goal_x": np.full(len(points), 20.0),
        "goal_y": np.full(len(points), 20.0),
        "range_true": np.hypot(20.0 - points[:, 0], 20.0 - points[:, 1]),
        "los_true": np.arctan2(20.0 - points[:, 1], 20.0 - points[:, 0]),
        "N": np.full(len(points), n),
        "c": np.full(len(points), c),
    }


def test_a_path_on_the_curve_reads_zero_and_one_for_another_n_does_not():
    r0 = math.sqrt(800)
    curve = closed_form_curve(20.0, 20.0, r0, math.pi / 4, 3.0, 0.0)
    samples = curve[:: len(curve) // 500]
    assert closed_form_deviation(_trajectory(samples, 3.0, 0.0)) < 1e-6
    assert closed_form_deviation(_trajectory(samples, 3.2, 0.0)) > 0.01


def test_distance_to_path_measures_to_segments():
    trajectory = {"robot_x": np.array([0.0, 10.0]), "robot_y": np.array([0.0, 0.0])}
    assert distance_to_path(trajectory, 5.0, 0.3) == 0.3
    assert distance_to_path(trajectory, 13.0, 4.0) == 5.0
