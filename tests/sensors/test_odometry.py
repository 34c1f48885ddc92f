"""Odometry with noise (``robot.odometry_noise``): the robot's pose is dead-reckoned, and the
camera's and lidar's poses that the tracker reads are believed from it; the truth is kept
for evaluation. Off, the odometry is the truth, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pbtrack
from pbtrack.actuation.base import BaseState
from pbtrack.perception.obstacles import Circle
from pbtrack.sensors.odometry import believed_pose
from pbtrack.sim.judges import in_true_world
from pbtrack.sim.runner import run_scenario
from pbtrack.world.world import ROBOT_AXLE_HEIGHT

DT = 1.0 / 60.0
STILL = {"robot.actuation": "kinematic", "world.duration": 3.0}
"""chase_vision on the kinematic base, for a robot that the test drives (or stands still)."""


def _scenario(noise=None, **overrides):
    extra = {} if noise is None else {"robot.odometry_noise": noise}
    return pbtrack.load_scenario("chase_vision", {**STILL, **overrides, **extra})


def _rotation_z(angle):
    cos, sin = math.cos(angle), math.sin(angle)
    return np.array([[cos, -sin, 0.0], [sin, cos, 0.0], [0.0, 0.0, 1.0]])


def _drive(world, scenario, speed, yaw_rate, each):
    """Step an episode under a constant command, calling ``each(episode, observation)``."""
    with pbtrack.Episode(scenario, world) as episode:
        observation = episode.reset()
        pan = episode.pan
        while not episode.done:
            each(episode, observation)
            observation = episode.step(pbtrack.Command(speed, yaw_rate, pan))
        return episode


def test_without_noise_the_odometry_is_the_truth_bit_for_bit(world):
    seen = []

    def check(episode, observation):
        assert observation.odometry is episode.truth().base
        if observation.frame_due:
            frame = observation.camera.render()
            position, rotation = observation.camera.pose()
            assert np.array_equal(frame.position, position)
            assert np.array_equal(frame.rotation, rotation)
        seen.append(observation.tick)

    episode = _drive(world, _scenario(**{"robot.actuation": "dynamic"}), 0.8, 0.2, check)
    assert episode.dead_reckoning is None and len(seen) == 181
    result = run_scenario(_scenario(**{"world.duration": 1.0}), world)
    assert not any(name.startswith("odom_") for name in result.trajectory)
    assert not any(key.startswith("odometry_") for key in result.metrics)


def test_noise_set_to_zero_dead_reckons_the_kinematic_base_to_its_truth(world):
    errors = []

    def check(episode, observation):
        truth = episode.truth().base
        errors.append(np.subtract(observation.odometry, truth))

    noise = {"speed": 0.0, "yaw_rate": 0.0, "yaw_rate_bias": 0.0, "speed_scale": 0.0}
    episode = _drive(world, _scenario(noise), 0.7, 0.4, check)
    assert episode.dead_reckoning is not None
    assert np.max(np.abs(errors)) < 1e-12  # the same arcs (1), integrated the same way


def test_a_yaw_rate_bias_turns_the_odometry_and_the_camera_by_b_t(world):
    """A kinematic robot standing still: its odometry's yaw drifts by b·t, its position
    stays; each frame's rotation is the true camera's turned by b·t about the world z, and
    its position is the true one turned so about the base's origin."""
    frames = []

    def check(episode, observation):
        bias, t = episode.dead_reckoning.yaw_rate_bias, observation.t
        truth, odometry = episode.truth().base, observation.odometry
        assert (odometry.x, odometry.y) == (truth.x, truth.y)
        assert odometry.yaw - truth.yaw == pytest.approx(bias * t, abs=1e-9)
        if observation.frame_due and observation.tick % 36 == 0:
            frame = observation.camera.render()
            position, rotation = observation.camera.pose()
            turn = _rotation_z(bias * t)
            assert np.allclose(frame.rotation, turn @ rotation, rtol=0.0, atol=1e-9)
            base = np.array([truth.x, truth.y, ROBOT_AXLE_HEIGHT])
            expected = base + turn @ (position - base)
            assert np.allclose(frame.position, expected, rtol=0.0, atol=1e-9)
            frames.append(odometry.yaw - truth.yaw)

    scenario = _scenario({"yaw_rate_bias": 0.02})
    episode = _drive(world, scenario, 0.0, 0.0, check)
    bias = episode.dead_reckoning.yaw_rate_bias
    assert 1e-4 < abs(bias) < 0.08  # drawn from N(0, 0.02²)
    assert len(frames) == 6 and abs(frames[-1]) == pytest.approx(abs(bias) * 3.0, rel=0.02)


def _frame_at(world, noise, tick):
    frames = []

    def check(episode, observation):
        if observation.tick == tick:
            frames.append(observation.camera.render())

    _drive(world, _scenario(noise), 0.0, 0.0, check)
    return frames[0]


def test_a_frame_is_rendered_from_the_true_pose_whatever_the_odometry_believes(world):
    true, believed = _frame_at(world, None, 120), _frame_at(world, {"yaw_rate_bias": 0.05}, 120)
    assert np.array_equal(believed.rgb, true.rgb) and np.array_equal(believed.depth, true.depth)
    assert np.count_nonzero(true.rgb[:, :, 0] > 150) > 50  # the goal is in view
    assert np.abs(believed.rotation - true.rotation).max() > 0.05  # b·t = 0.13 rad


def test_the_believed_camera_carries_the_odometrys_position_and_heading_error(world):
    """Moving with every error on: the believed camera sits where the odometry puts the base,
    with the true mount: c_b − c = (p_b − p) + (R_z(δ) − I)(c − p), R_b = R_z(δ) R."""
    checked = []

    def check(episode, observation):
        if not observation.frame_due:
            return
        truth, odometry = episode.truth().base, observation.odometry
        position, rotation = observation.camera.pose()
        believed_position, believed_rotation = observation.camera.frame_pose()
        turn = _rotation_z(odometry.yaw - truth.yaw)
        base = np.array([truth.x, truth.y, ROBOT_AXLE_HEIGHT])
        error = np.array([odometry.x - truth.x, odometry.y - truth.y, 0.0])
        expected = position + error + (turn - np.eye(3)) @ (position - base)
        assert np.allclose(believed_position, expected, rtol=0.0, atol=1e-9)
        assert np.allclose(believed_rotation, turn @ rotation, rtol=0.0, atol=1e-9)
        checked.append(np.hypot(*error[:2]))

    noise = {"speed": 0.05, "speed_scale": 0.05, "yaw_rate": 0.01, "yaw_rate_bias": 0.01}
    _drive(world, _scenario(noise), 0.8, 0.3, check)
    assert len(checked) == 46 and max(checked) > 0.01  # it has drifted


def test_the_white_noise_has_the_set_spread(world):
    """Over 1800 ticks at 1 m/s and 0.2 rad/s: the speed's relative error has σ = speed, the
    yaw rate's error σ = yaw_rate·√control_hz, each within 10 %; their means are the drawn
    scale error and bias."""
    speed_error, rate_error = [], []

    def check(episode, observation):
        if observation.tick == 0:
            return
        truth, odometry = episode.truth().base, observation.odometry
        speed_error.append(odometry.speed / truth.speed - 1.0)
        rate_error.append(odometry.yaw_rate - truth.yaw_rate)

    noise = {"speed": 0.03, "speed_scale": 0.02, "yaw_rate": 0.004, "yaw_rate_bias": 0.01}
    scenario = _scenario(noise, **{"perception.mode": "oracle", "world.duration": 30.0})
    episode = _drive(world, scenario, 1.0, 0.2, check)
    speed_error, rate_error = np.array(speed_error), np.array(rate_error)
    dead_reckoning = episode.dead_reckoning
    assert len(speed_error) == 1800
    assert np.std(speed_error) == pytest.approx(0.03, rel=0.1)
    assert np.std(rate_error) == pytest.approx(0.004 * math.sqrt(60.0), rel=0.1)
    assert np.mean(speed_error) == pytest.approx(dead_reckoning.speed_scale, abs=0.003)
    assert np.mean(rate_error) == pytest.approx(dead_reckoning.yaw_rate_bias, abs=0.003)
    assert dead_reckoning.speed_scale != 0.0 and dead_reckoning.yaw_rate_bias != 0.0


def _odometry_path(world, seed):
    path = []
    noise = {"speed": 0.02, "yaw_rate": 0.01, "yaw_rate_bias": 0.002, "speed_scale": 0.01}
    scenario = _scenario(noise, **{"perception.mode": "oracle", "seed": seed})
    _drive(world, scenario, 0.8, 0.3, lambda _, observation: path.append(observation.odometry))
    return np.array(path)


def test_the_same_seed_gives_the_same_odometry_and_another_seed_another(world):
    first, again, other = (_odometry_path(world, seed) for seed in (5, 5, 6))
    assert np.array_equal(first, again)
    assert np.max(np.abs(first[:, :3] - other[:, :3])) > 1e-3


def test_a_late_frame_is_believed_from_the_odometry_when_it_was_taken(world):
    """Latency of 0.2 s (12 ticks), standing still with a bias: each delivered frame's
    rotation is the true camera's at capture turned by the odometry's error then (b·t of
    the capture time), not now."""
    checked = []

    def check(episode, observation):
        if not observation.frame_due:
            return
        taken, odometry_then = observation.capture()
        _, truth_then, (_, rotation_then) = episode.frame_truth()
        bias = episode.dead_reckoning.yaw_rate_bias
        assert odometry_then.yaw - truth_then.yaw == pytest.approx(bias * taken, abs=1e-9)
        _, believed_rotation = observation.camera.frame_pose()
        turn = _rotation_z(bias * taken)
        assert np.allclose(believed_rotation, turn @ rotation_then, rtol=0.0, atol=1e-9)
        checked.append(observation.t - taken)

    scenario = _scenario({"yaw_rate_bias": 0.05}, **{"camera.latency": 0.2})
    _drive(world, scenario, 0.0, 0.0, check)
    assert len(checked) == 43 and min(checked) == pytest.approx(0.2)


def _scan(world, noise):
    cylinder = {"type": "cylinder", "x": 3.0, "y": 0.5, "radius": 0.4, "height": 1.5}
    scenario = _scenario(noise, **{"obstacles": [cylinder], "world.duration": 1.0})
    scans = []

    def check(episode, observation):
        if observation.scan_due:
            scans.append((observation.lidar.scan(), observation.odometry, episode.truth().base))

    _drive(world, scenario, 0.0, 0.0, check)
    return scans[-1]


def test_a_scan_is_cast_from_the_truth_and_given_in_the_odometrys_world(world):
    """The same rays, the same ranges; the scan turned by the odometry's heading error about
    the base: relative to the odometry, the points are where they are relative to the truth."""
    true_scan, _, _ = _scan(world, None)
    scan, odometry, truth = _scan(world, {"yaw_rate_bias": 0.05})
    error = odometry.yaw - truth.yaw
    assert abs(error) > 1e-3
    assert np.array_equal(scan.ranges, true_scan.ranges)
    assert np.array_equal(scan.hit, true_scan.hit) and scan.hit.any()
    assert np.allclose(scan.angles - true_scan.angles, error, rtol=0.0, atol=1e-9)
    turn = _rotation_z(error)[:2, :2]
    base = np.array([truth.x, truth.y])
    relative = (scan.points() - [odometry.x, odometry.y]) @ _rotation_z(odometry.yaw)[:2, :2]
    true_relative = (true_scan.points() - base) @ _rotation_z(truth.yaw)[:2, :2]
    assert np.allclose(relative, true_relative, rtol=0.0, atol=1e-9)
    assert np.allclose(scan.origin - base, turn @ (true_scan.origin - base), atol=1e-9)


def test_believed_pose_of_a_level_base_is_the_mount_on_the_odometry():
    """Pure: a camera 0.3 m ahead and 0.5 m above the base's origin, looking along the base."""
    yaw = 0.4
    quaternion = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    base = ((2.0, 1.0, ROBOT_AXLE_HEIGHT), quaternion)
    mount = np.array([0.3, 0.0, 0.5])
    position = np.array(base[0]) + _rotation_z(yaw) @ mount
    odometry = BaseState(2.5, 0.5, yaw + 0.1, 1.0, 0.0)
    believed, rotation = believed_pose((position, _rotation_z(yaw)), base, odometry)
    expected = np.array([2.5, 0.5, ROBOT_AXLE_HEIGHT]) + _rotation_z(yaw + 0.1) @ mount
    assert np.allclose(believed, expected, rtol=0.0, atol=1e-12)
    assert np.allclose(rotation, _rotation_z(yaw + 0.1), rtol=0.0, atol=1e-12)


def test_circles_found_in_the_odometrys_world_are_judged_where_they_truly_are():
    """A circle 2 m ahead of the odometry's pose is 2 m ahead of the true pose."""
    odometry = BaseState(1.0, 1.0, math.pi / 2, 0.0, 0.0)
    truth = BaseState(0.0, 0.0, 0.0, 0.0, 0.0)
    (moved,) = in_true_world([Circle(1.0, 3.0, 0.4)], odometry, truth)
    assert (moved.x, moved.y, moved.radius) == pytest.approx((2.0, 0.0, 0.4), abs=1e-12)


def test_the_trajectory_keeps_the_true_pose_and_adds_the_odometrys(world):
    result = run_scenario(_scenario({"yaw_rate_bias": 0.02}, **{"world.duration": 2.0}), world)
    trajectory, metrics = result.trajectory, result.metrics
    drift = trajectory["odom_yaw"] - trajectory["robot_yaw"]
    assert drift[0] == 0.0 and abs(drift[-1]) > 1e-3
    assert np.allclose(drift, drift[-1] * trajectory["t"] / trajectory["t"][-1], atol=1e-9)
    assert metrics["odometry_final_yaw_error_deg"] == pytest.approx(math.degrees(drift[-1]))
    assert (
        metrics["bearing_rmse_deg"] < metrics["los_rmse_in_view_deg"]
    )  # the drift is not perception's
    assert metrics["false_detections"] == 0  # judged from the true camera


def test_a_chase_with_modest_odometry_noise_still_catches_the_goal(world):
    """chase_vision (the dynamic base, the camera) with the goal started 3.2 m away (caught
    at 6.7 s, as without the noise; the whole scenario's figures are in docs/user-guide.md)."""
    noise = {"speed": 0.02, "yaw_rate": 0.01}
    overrides = {"robot.actuation": "dynamic", "world.duration": 10.0, "goal.x": 3.0}
    result = run_scenario(_scenario(noise, **overrides, **{"goal.y": 1.0}), world)
    assert result.metrics["captured"], result.metrics["end_reason"]
    assert result.metrics["odometry_final_position_error"] > 0.0
