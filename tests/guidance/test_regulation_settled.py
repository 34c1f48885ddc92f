"""Heading regulation ends at its tolerance, or where it has settled short of it (a heading
loop without integral action holds a steady error: a gyro's bias over the loop's gain)."""

from __future__ import annotations

import math

from pbtrack.guidance.controller import SETTLED_TIME, Mode, PNGuidance
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario

DT = 1.0 / 60.0


def _guidance():
    config = load_scenario("regulate_stationary").guidance
    return PNGuidance(config, 1.0), config


def test_a_steady_error_short_of_the_tolerance_ends_regulation_after_the_settling_time():
    guidance, config = _guidance()
    los, n = 0.5, config.N
    steady = 5.0 * config.regulation_tolerance
    heading = n * los + (config.c or 0.0) - steady  # held 5 tolerances short
    guidance.start(0.0, los, 0.0)
    assert guidance.mode is Mode.REGULATE
    t = 0.0
    while guidance.mode is Mode.REGULATE and t < 2.0:
        t += DT
        guidance.step(t, los, 0.0, heading)
    assert guidance.mode is Mode.NAVIGATE
    assert SETTLED_TIME - 2 * DT <= t <= SETTLED_TIME + 2 * DT


def test_a_converging_error_waits_for_the_tolerance():
    guidance, config = _guidance()
    los, n = 0.5, config.N
    target = n * los + (config.c or 0.0)
    guidance.start(0.0, los, 0.0)
    t, error = 0.0, 10.0 * config.regulation_tolerance
    while guidance.mode is Mode.REGULATE and t < 5.0:
        t += DT
        error *= math.exp(-1.0 * DT)  # a slow decay: 2.3 s to reach the tolerance
        guidance.step(t, los, 0.0, target - error)
    assert guidance.mode is Mode.NAVIGATE
    assert error <= config.regulation_tolerance * 1.0001  # ended by the tolerance
    assert t > 2.0


def test_a_biased_gyro_no_longer_holds_the_robot_in_regulation(world):
    scenario = load_scenario(
        "regulate_stationary",
        {"world.duration": 6.0, "robot.odometry_noise": {"yaw_rate_bias": 0.05}},
        seed=2,
    )
    metrics = run_scenario(scenario, world).metrics
    assert metrics["pn_start_time"] is not None  # measured: 3.15 s (never, before)
    assert metrics["path_length"] > 1.0
