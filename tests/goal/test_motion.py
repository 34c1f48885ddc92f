import math

import numpy as np
import pytest

from pbtrack.goal.motion import Circle, Line, RandomManoeuvres, Stationary, Waypoints, Weave

MOTIONS = {
    "stationary": Stationary(3.0, 4.0),
    "line": Line(20.0, 20.0, math.pi / 2, 0.5),
    "circle": Circle(20.0, 20.0, 15.0, 20.0, 0.5),
    "circle_cw": Circle(20.0, 20.0, 15.0, 20.0, 0.5, clockwise=True),
    "sinusoid": Weave(0.0, 0.0, 0.3, 0.4, 1.5, 20.0, "sinusoid"),
    "zigzag": Weave(0.0, 0.0, 0.3, 0.4, 1.5, 12.0, "zigzag"),
    "waypoints": Waypoints(((0.0, 0.0), (10.0, 0.0), (10.0, 5.0)), 0.5),
    "random": RandomManoeuvres(np.random.default_rng(3), 0.0, 0.0, 0.0, 0.5, 5.0, 4.0, 120.0),
}


@pytest.mark.parametrize("name", MOTIONS)
def test_heading_and_speed_agree_with_the_motion(name):
    # (2): ẋG = vG cos θG, ẏG = vG sin θG, checked by central differences away from corners.
    motion = MOTIONS[name]
    h = 1e-5
    for t in np.linspace(0.7, 25.3, 37):
        before, now, after = motion.state(t - h), motion.state(t), motion.state(t + h)
        vx, vy = (after.x - before.x) / (2 * h), (after.y - before.y) / (2 * h)
        if name == "zigzag" and abs(math.cos(2 * math.pi * t / 12.0)) < 1e-3:
            continue  # at a zigzag corner the velocity jumps
        assert vx == pytest.approx(now.speed * math.cos(now.heading), abs=1e-5)
        assert vy == pytest.approx(now.speed * math.sin(now.heading), abs=1e-5)


def test_line_and_circle_geometry():
    assert MOTIONS["line"].state(10.0)[:2] == pytest.approx((20.0, 25.0))
    circle = MOTIONS["circle"]
    for t in (0.0, 7.0, 31.0):
        s = circle.state(t)
        assert math.hypot(s.x - 15.0, s.y - 20.0) == pytest.approx(5.0)
    # a quarter turn (arc 5π/2 m at 0.5 m/s) counter-clockwise from (20, 20) reaches (15, 25)
    assert circle.state(5 * math.pi).__getitem__(slice(2)) == pytest.approx((15.0, 25.0))
    assert MOTIONS["circle_cw"].state(5 * math.pi)[:2] == pytest.approx((15.0, 15.0))


def test_weaves_stay_within_their_amplitude_of_the_course():
    for name in ("sinusoid", "zigzag"):
        motion = MOTIONS[name]
        lateral = [
            -math.sin(0.3) * s.x + math.cos(0.3) * s.y
            for s in (motion.state(t) for t in np.linspace(0, 60, 601))
        ]
        assert max(np.abs(lateral)) == pytest.approx(1.5, abs=1e-3)


def test_waypoints_stop_at_the_end():
    motion = MOTIONS["waypoints"]
    assert motion.state(20.0)[:2] == pytest.approx((10.0, 0.0))  # 10 m at 0.5 m/s
    assert motion.state(25.0)[:2] == pytest.approx((10.0, 2.5))
    end = motion.state(100.0)
    assert (end.x, end.y, end.speed) == pytest.approx((10.0, 5.0, 0.0))
    looped = Waypoints(((0.0, 0.0), (10.0, 0.0)), 1.0, loop=True)
    assert looped.state(25.0)[:2] == pytest.approx((5.0, 0.0))  # 20 m round trip, then 5 m


def test_random_manoeuvres_respect_the_turn_radius_and_the_seed():
    motion = MOTIONS["random"]
    assert np.max(np.abs(motion.turn_rates)) <= 0.5 / 5.0
    assert len(motion.starts) > 10
    same = RandomManoeuvres(np.random.default_rng(3), 0.0, 0.0, 0.0, 0.5, 5.0, 4.0, 120.0)
    other = RandomManoeuvres(np.random.default_rng(4), 0.0, 0.0, 0.0, 0.5, 5.0, 4.0, 120.0)
    assert [same.state(t) for t in (5.0, 50.0)] == [motion.state(t) for t in (5.0, 50.0)]
    assert other.state(50.0) != motion.state(50.0)
    # continuous across segment joins
    for join in motion.starts[1:5]:
        a, b = motion.state(join - 1e-9), motion.state(join + 1e-9)
        assert (a.x, a.y) == pytest.approx((b.x, b.y), abs=1e-6)
