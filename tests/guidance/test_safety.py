"""The twist governor on constructed geometry (robot at the origin facing +x; footprint
0.99 × 0.67 m; zone 0.25 m, floor 0.05 m, cruise 1 m/s)."""

import math

import pytest

from pbtrack.guidance.safety import (
    BACK_OFF,
    FLOOR,
    HALF_LENGTH,
    HALF_WIDTH,
    TwistGovernor,
    governed_twist,
)
from pbtrack.perception.obstacles import Circle

ZONE = 0.25


def twist(speed, yaw_rate, circles):
    return governed_twist(speed, yaw_rate, 0.0, 0.0, 0.0, circles, ZONE, 1.0)


def test_speed_toward_an_obstacle_ahead_falls_with_the_gap():
    for gap in (0.30, 0.15, 0.10, 0.04):
        ahead = Circle(HALF_LENGTH + gap + 0.5, 0.0, 0.5)
        expected = min(1.0, max(0.0, (gap - FLOOR) / (ZONE - FLOOR)))
        assert twist(1.0, 0.0, [ahead]) == (pytest.approx(expected), 0.0)
    behind = Circle(-(HALF_LENGTH + 0.1 + 0.5), 0.0, 0.5)
    assert twist(1.0, 0.0, [behind]) == (1.0, 0.0)  # driving away is never limited
    assert twist(-1.0, 0.0, [behind])[0] == pytest.approx(-0.25)  # backing into it is


def test_a_turn_that_swings_the_flank_in_is_slowed_and_the_other_way_is_not():
    # beside the rear half of the left flank, 0.1 m off: turning clockwise (ωR < 0)
    # moves the point (−0.3, 0.335) toward it at 0.3 m/s per rad/s.
    beside = Circle(-0.3, HALF_WIDTH + 0.1 + 0.5, 0.5)
    allowed = (0.1 - FLOOR) / (ZONE - FLOOR)  # [m/s]
    assert twist(0.0, -1.0, [beside]) == (0.0, pytest.approx(-allowed / 0.3))
    assert twist(0.0, 1.0, [beside]) == (0.0, 1.0)
    assert twist(0.5, 0.0, [beside]) == (0.5, 0.0)  # driving along it


def test_hard_turns_near_an_obstacle_are_made_slower():
    near = Circle(0.0, HALF_WIDTH + 0.4 + 0.5, 0.5)  # 0.4 m off: within twice the zone
    assert twist(1.0, 2.0, [near]) == (pytest.approx(0.5), 2.0)  # vR·ωR held to 1 m/s²
    far = Circle(0.0, 5.0, 0.5)
    assert twist(1.0, 2.0, [far]) == (1.0, 2.0)


def test_a_pinned_robot_backs_off_after_a_second():
    touching = [Circle(HALF_LENGTH + 0.02 + 0.5, 0.0, 0.5)]
    governor = TwistGovernor(ZONE, 1.0, 1 / 60)
    outputs = [governor(1.0, 0.0, 0.0, 0.0, 0.0, touching) for _ in range(60)]
    assert all(speed == 0.0 for speed, _ in outputs)
    speed, yaw_rate = governor(1.0, 0.0, 0.0, 0.0, 0.0, touching)
    assert speed == BACK_OFF[0] and yaw_rate == 0.0 and governor.back_offs == 1
    assert math.isclose(HALF_LENGTH, 0.495) and math.isclose(HALF_WIDTH, 0.335)
