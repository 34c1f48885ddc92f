import math

import pytest

from pbtrack.angles import los_angle, unwrap_next, wrap_to_pi
from pbtrack.kinematics import unicycle_step


def test_straight_step_moves_along_heading():
    x, y, heading = unicycle_step(1.0, 2.0, math.radians(30), 2.0, 0.0, 1.5)
    assert (x, y, heading) == pytest.approx(
        (1.0 + 3.0 * math.cos(math.radians(30)), 2.0 + 1.5, math.radians(30))
    )


def test_full_circle_returns_to_start_with_radius_v_over_omega():
    speed, yaw_rate = 1.0, 0.5  # radius 2 m
    x, y, heading = unicycle_step(0.0, 0.0, 0.0, speed, yaw_rate, 2 * math.pi / yaw_rate)
    assert (x, y) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert heading == pytest.approx(2 * math.pi)
    # Half way round, the robot is a diameter (4 m) to its left.
    x, y, _ = unicycle_step(0.0, 0.0, 0.0, speed, yaw_rate, math.pi / yaw_rate)
    assert (x, y) == pytest.approx((0.0, 4.0), abs=1e-12)


def test_exact_step_matches_fine_euler_integration():
    x = y = heading = 0.0
    steps = 100_000
    dt = 3.0 / steps
    for _ in range(steps):
        x += 1.2 * math.cos(heading) * dt
        y += 1.2 * math.sin(heading) * dt
        heading += -0.7 * dt
    assert unicycle_step(0.0, 0.0, 0.0, 1.2, -0.7, 3.0) == pytest.approx((x, y, heading), abs=1e-4)


def test_angle_helpers():
    assert wrap_to_pi(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_to_pi(-math.pi) == pytest.approx(-math.pi)
    # unwrapping across the ±π seam continues the angle instead of jumping by 2π
    assert unwrap_next(math.radians(179), math.radians(-179)) == pytest.approx(math.radians(181))
    assert unwrap_next(4 * math.pi, 0.1) == pytest.approx(4 * math.pi + 0.1)
    assert los_angle(0, 0, 20, 20) == pytest.approx(math.pi / 4)  # (9)
