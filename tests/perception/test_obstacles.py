"""Lidar, circle fitting, tangent angles, the histogram and the avoidance rules, on known
geometry."""

import math

import numpy as np
import pytest

from pbtrack.config.load import validate_scenario
from pbtrack.config.schema import AvoidanceConfig, BoxObstacle, CylinderObstacle
from pbtrack.guidance.avoidance import Avoidance, clear_heading
from pbtrack.guidance.histogram import on_collision_course, polar_histogram, value_at
from pbtrack.perception.obstacles import (
    Circle,
    circles_from_geometry,
    circles_from_points,
    fit_circle,
    view_of,
    without_goal,
)
from pbtrack.sensors.lidar import Lidar, set_ray_threads

CYLINDER = {"type": "cylinder", "x": 5.0, "y": 0.0, "radius": 0.5, "height": 1.5}


def _lidar_scan(world, noise, rays=360):
    scenario = validate_scenario(
        {
            "obstacles": [CYLINDER],
            "goal": {"x": -30.0, "y": 0.0},
            "lidar": {"rays": rays, "noise": noise},
        },
        "test",
    )
    world.build(scenario)
    world.set_robot_pose(0.0, 0.0, 0.0)
    lidar = Lidar(world, scenario.lidar, np.random.default_rng(0))
    return lidar.scan()


def test_lidar_ranges_to_a_cylinder_match_the_geometry_within_the_noise(world):
    scan = _lidar_scan(world, noise=0.01)
    ox, oy = scan.origin
    hits = scan.hit
    assert 5 < hits.sum() < 20  # the cylinder spans 2 asin(0.5 / 5) = 11.5° of 360 rays
    for angle, measured in zip(scan.angles[hits], scan.ranges[hits], strict=True):
        # range along a ray to a circle of radius 0.5 about (5, 0), from the scanner
        d = np.array([math.cos(angle), math.sin(angle)])
        to_centre = np.array([5.0 - ox, 0.0 - oy])
        along = d @ to_centre
        expected = along - math.sqrt(along**2 - (to_centre @ to_centre - 0.25))
        assert measured == pytest.approx(expected, abs=4 * 0.01)
    assert np.all(scan.ranges[~hits] == 8.0)


def test_lidar_returns_do_not_depend_on_the_ray_threads(world):
    try:
        scans = []
        for threads in (1, 0, 2):
            set_ray_threads(threads)
            scans.append(_lidar_scan(world, noise=0.0, rays=1080))
    finally:
        set_ray_threads(0)
    assert scans[0].hit.sum() > 20
    for other in scans[1:]:
        assert np.array_equal(other.ranges, scans[0].ranges)
        assert np.array_equal(other.body, scans[0].body)


def test_a_cylinder_at_5_m_is_fitted_within_5_cm(world):
    scan = _lidar_scan(world, noise=0.01)
    circles = circles_from_points(scan.points(), tuple(scan.origin))
    assert len(circles) == 1
    (c,) = circles
    assert math.hypot(c.x - 5.0, c.y - 0.0) < 0.05
    assert abs(c.radius - 0.5) < 0.05


def test_the_geometric_fit_recovers_a_short_arc_exactly():
    angles = np.linspace(math.radians(160), math.radians(200), 9)  # a 40° arc
    points = np.column_stack([3.0 + 0.7 * np.cos(angles), 1.0 + 0.7 * np.sin(angles)])
    cx, cy, r, residual = fit_circle(points)
    assert (cx, cy, r) == pytest.approx((3.0, 1.0, 0.7), abs=1e-6)
    assert residual < 1e-9


def test_a_wall_becomes_several_circles_not_one_huge_one():
    wall = BoxObstacle(type="box", x=10.0, y=0.0, size=(0.4, 8.0, 1.0))
    circles = circles_from_geometry([wall])
    assert len(circles) == 20 and max(c.radius for c in circles) < 0.3
    ys = sorted(c.y for c in circles)
    assert ys[0] == pytest.approx(-3.8) and ys[-1] == pytest.approx(3.8)
    points = np.column_stack([np.full(41, 9.8), np.linspace(-4.0, 4.0, 41)])
    pieces = circles_from_points(points, (0.0, 0.0))
    assert len(pieces) == 16 and all(c.radius <= 0.26 for c in pieces)
    assert circles_from_geometry([CylinderObstacle(**CYLINDER)]) == [Circle(5.0, 0.0, 0.5)]


def test_the_goals_own_returns_are_dropped():
    circles = [Circle(5.0, 0.0, 0.25), Circle(8.0, 3.0, 0.5)]
    assert without_goal(circles, (5.1, 0.05), 0.25) == [Circle(8.0, 3.0, 0.5)]


def test_tangent_angles_by_hand():
    # A circle of radius 1 at distance 2 along 30°: β = 30° ∓ asin(1/2) = 0°, 60°.
    centre = (2 * math.cos(math.radians(30)), 2 * math.sin(math.radians(30)))
    view = view_of(Circle(*centre, 1.0), 0.0, 0.0)
    assert view.range == pytest.approx(2.0)
    assert math.degrees(view.los) == pytest.approx(30.0)
    assert math.degrees(view.beta1) == pytest.approx(0.0, abs=1e-9)
    assert math.degrees(view.beta2) == pytest.approx(60.0)
    # (37): headings inside [β1, β2] are on a collision course, outside are not
    assert on_collision_course(math.radians(45), view)
    assert not on_collision_course(math.radians(61), view)
    assert on_collision_course(math.radians(45) + 2 * math.pi, view)  # modulo 2π


def test_histogram_by_hand():
    # (38)/(39): h = r / R_view on [β1, β2]: 2 / 8 = 0.25 over [0°, 60°]; a farther circle
    # at 6 m behind (180°) gives 0.75 on 180° ± asin(1/6).
    near = view_of(
        Circle(2 * math.cos(math.radians(30)), 2 * math.sin(math.radians(30)), 1.0), 0, 0
    )
    far = view_of(Circle(-6.0, 0.0, 1.0), 0.0, 0.0)
    gammas, h = polar_histogram([near, far], view_range=8.0, resolution=math.radians(1.0))
    assert value_at(gammas, h, math.radians(30)) == pytest.approx(0.25)
    assert value_at(gammas, h, math.radians(59)) == pytest.approx(0.25)
    assert value_at(gammas, h, math.radians(62)) == 0.0
    assert value_at(gammas, h, math.radians(180)) == pytest.approx(0.75)
    half = math.degrees(math.asin(1 / 6))
    assert value_at(gammas, h, math.radians(180 - half + 1)) == pytest.approx(0.75)
    assert value_at(gammas, h, math.radians(180 - half - 1)) == 0.0
    # an obstacle beyond R_view is not in the active region
    gone = view_of(Circle(20.0, 0.0, 1.0), 0.0, 0.0)
    assert not polar_histogram([gone], 8.0, math.radians(1.0))[1].any()


def _engage(config, heading_deg, views, los_rate=-0.02):
    avoid = Avoidance(config, nominal_n=3.0, control_dt=1 / 60)
    gammas, h = polar_histogram(views, 8.0, math.radians(1.0))
    los = math.radians(heading_deg) / 3.0  # so that Nσ + c = heading with c = 0
    out = avoid.step(
        0.0, los, los_rate, math.radians(heading_deg), 3.0, 0.0, views, gammas, h, (0.0, 0.0)
    )
    return avoid, out, los


def test_side_goes_to_the_free_side_then_toward_the_goal():
    ahead = view_of(Circle(3.0, 0.0, 1.0), 0.0, 0.0)  # dead ahead, cone ±19.5°
    config = AvoidanceConfig()
    # only the obstacle: both sides free; the goal's LOS (σ = 0, the heading's third) is
    # nearer the left edge? equal: left wins the tie
    avoid, _, _ = _engage(config, 0.0, [ahead])
    assert avoid.active and avoid.side in ("left", "right")
    # block the left side: a second obstacle just left of the first
    left_block = view_of(Circle(3.0, 1.6, 0.6), 0.0, 0.0)
    avoid, _, _ = _engage(config, 0.0, [ahead, left_block])
    assert avoid.side == "right"
    right_block = view_of(Circle(3.0, -1.6, 0.6), 0.0, 0.0)
    avoid, _, _ = _engage(config, 0.0, [ahead, right_block])
    assert avoid.side == "left"
    # no obstacle on the course: navigation goes on
    aside = view_of(Circle(3.0, 3.0, 0.5), 0.0, 0.0)
    assert _engage(config, 0.0, [aside])[1] is None


def test_entering_avoidance_keeps_the_heading_continuous_with_42():
    ahead = view_of(Circle(3.0, 0.3, 1.0), 0.0, 0.0)
    config = AvoidanceConfig(side="left", n_left=1.5)
    avoid, (heading, _, _), los = _engage(config, 6.0, [ahead])
    switch = avoid.switches[0]
    assert (switch.n_before, switch.n_after) == (3.0, 1.5)
    assert switch.c_after == pytest.approx(0.0 + (3.0 - 1.5) * los)  # (42)
    assert abs(math.degrees(heading) - 6.0) <= math.degrees(config.heading_rate / 60) + 1e-9


def test_clear_heading_steps_past_overlapping_cones():
    views = [view_of(Circle(4.0, y, 0.6), 0.0, 0.0) for y in (-1.0, 0.0, 1.0)]
    left = clear_heading(0.0, views, "left", math.radians(5))
    assert not any(on_collision_course(left, v) for v in views)
    assert math.degrees(left) == pytest.approx(math.degrees(views[2].beta2) + 5.0)


def _side_for(obstacle_range):
    """The side chosen for a C_i of radius 1.5 at bearing 20°, with the command at 30° (left
    of its centre) and the goal's LOS at −30° (nearer the right tangent)."""
    bearing = math.radians(20.0)
    circle = Circle(obstacle_range * math.cos(bearing), obstacle_range * math.sin(bearing), 1.5)
    view = view_of(circle, 0.0, 0.0)
    gammas, h = polar_histogram([view], 8.0, math.radians(1.0))
    avoid = Avoidance(AvoidanceConfig(), nominal_n=3.0, control_dt=1 / 60, cruise_speed=1.0)
    los, c = math.radians(-30.0), math.radians(120.0)  # 3σ + c = 30°
    out = avoid.step(0.0, los, 0.0, math.radians(30.0), 3.0, c, [view], gammas, h, (0.0, 0.0))
    assert out is not None and avoid.active
    return avoid.side


def test_a_side_the_robot_cannot_turn_to_in_time_is_ruled_out():
    # 3.5 m of room: the turn to the right tangent (32.5°, 0.57 s at 1 rad/s) fits, and the
    # right is nearer the goal's direction
    assert _side_for(5.0) == "right"
    # 0.5 m of room: that turn (63.6°, 1.1 m at 1 m/s) sweeps across the obstacle too late
    assert _side_for(2.0) == "left"
