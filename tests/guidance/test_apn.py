"""Augmented PN against a goal on a line and on Ex. 5's circle, kinematic + oracle."""

import math

import numpy as np
import pytest

from pbtrack.guidance.goal_accel import GoalAcceleration
from pbtrack.guidance.laws import apn_term
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario


def _run(world, name, law, n=3.0):
    overrides = {"guidance.law": law, "guidance.N": n, "guidance.c": None, "experiment": None}
    return run_scenario(load_scenario(name, overrides), world)


def test_the_acceleration_of_a_circling_point_is_v2_over_r_toward_the_centre():
    estimate, speed, radius = GoalAcceleration(), 0.5, 4.0  # [m/s], [m]
    for k in range(60):
        t = k / 60.0
        angle = speed * t / radius
        estimate.update(t, radius * math.cos(angle), radius * math.sin(angle))
    los = angle + math.pi / 2  # a LOS along the motion: the centre is to its left
    assert estimate.across(los) == pytest.approx(speed**2 / radius, rel=1e-3)
    # along the radius only what the fit averages as the acceleration turns over its window
    assert estimate.across(angle) == pytest.approx(0.0, abs=0.05 * speed**2 / radius)
    assert apn_term(4.0, 1.0, 2.0) == 1.0  # (N/2) a⊥ / vR


def test_apn_is_pn_rate_against_a_goal_on_a_line(world):
    rate, augmented = _run(world, "paper/ex4_line", "pn_rate"), _run(world, "paper/ex4_line", "apn")
    a, b = rate.trajectory, augmented.trajectory
    assert len(a["t"]) == len(b["t"])
    assert rate.metrics["capture_time"] == augmented.metrics["capture_time"]
    # the fitted acceleration of a straight line is rounding alone
    assert np.max(np.hypot(a["robot_x"] - b["robot_x"], a["robot_y"] - b["robot_y"])) < 1e-9


def test_apn_catches_the_circling_goal_of_ex5_sooner_than_pn_rate(world):
    rate = _run(world, "paper/ex5_circle", "pn_rate")
    augmented = _run(world, "paper/ex5_circle", "apn")
    assert rate.metrics["captured"] and augmented.metrics["captured"]
    assert augmented.metrics["capture_time"] < 0.97 * rate.metrics["capture_time"]  # 34.95, 36.92
