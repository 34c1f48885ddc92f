"""The skid-steer base under physics (`robot.actuation: dynamic`)."""

import math

import pytest
from conftest import run_cli

from pbtrack.actuation.response import step_response
from pbtrack.actuation.skid_steer import (
    IDENTIFIED_TRACKS,
    effective_track,
    identify_effective_track,
)
from pbtrack.analysis import path_deviation
from pbtrack.config.load import validate_scenario
from pbtrack.config.schema import RobotConfig
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

HEADINGS = (0.0, 30.0, 45.0, 90.0)


@pytest.mark.parametrize("heading", HEADINGS)
@pytest.mark.parametrize(("speed", "yaw_rate"), [(0.8, 0.3), (0.4, -0.6), (1.0, 0.0)])
def test_step_commands_settle_within_5_percent_at_every_heading(world, heading, speed, yaw_rate):
    response = step_response(speed, yaw_rate, math.radians(heading), duration=4.0, world=world)
    achieved_speed, achieved_yaw_rate = response.settled(window=1.0)
    assert achieved_speed == pytest.approx(speed, rel=0.05)
    if yaw_rate:
        assert achieved_yaw_rate == pytest.approx(yaw_rate, rel=0.05)
    else:
        assert abs(achieved_yaw_rate) < 0.01


@pytest.mark.parametrize("heading", HEADINGS)
def test_turning_in_place_settles_within_5_percent(world, heading):
    response = step_response(0.0, 1.0, math.radians(heading), duration=4.0, world=world)
    achieved_speed, achieved_yaw_rate = response.settled(window=1.0)
    assert achieved_yaw_rate == pytest.approx(1.0, rel=0.05)
    assert abs(achieved_speed) < 0.05


def test_effective_track_is_identified_wider_than_the_geometric_one():
    robot = RobotConfig(actuation="dynamic")
    track = identify_effective_track(robot, 240)
    assert 0.555 < track < 1.5  # skid widens it; the geometric track is 0.555 m
    # the default robot's, shipped: what identifying it gives (exactly, on the machine it
    # was identified on; within a millionth on others)
    assert effective_track(robot, 240) == pytest.approx(track, rel=1e-6)
    shipped = IDENTIFIED_TRACKS[(robot.wheel_friction, robot.lateral_friction_ratio, 240)]
    assert shipped == pytest.approx(track, rel=1e-6)
    other = robot.model_copy(update={"wheel_friction": 0.8})
    assert effective_track(other, 240) == identify_effective_track(other, 240)


@pytest.mark.parametrize("name", ["paper/ex1_stationary", "paper/ex4_line"])
def test_dynamic_robot_follows_the_kinematic_path(world, name):
    kinematic = run_scenario(load_scenario(name, {"guidance.N": 3.0}), world)
    dynamic = run_scenario(
        load_scenario(name, {"guidance.N": 3.0, "robot.actuation": "dynamic"}), world
    )
    assert dynamic.metrics["captured"]
    assert path_deviation(kinematic.trajectory, dynamic.trajectory) < 0.5
    ratio = dynamic.metrics["capture_time"] / kinematic.metrics["capture_time"]
    assert ratio == pytest.approx(1.0, abs=0.10)


def test_dynamic_runs_are_deterministic(tmp_path):
    outputs = []
    for i in range(2):
        out = tmp_path / f"run{i}"
        done = run_cli("run", "chase_random", "--set", "robot.actuation=dynamic", "--out", str(out))
        assert done.returncode == 0, done.stderr
        outputs.append((out / "trajectory.csv").read_bytes())
    assert outputs[0] == outputs[1]


def test_paper_shows_both_actuation_modes_side_by_side(tmp_path):
    done = run_cli(
        "paper",
        "--experiment",
        "paper/ex4_line",
        "--set",
        "robot.actuation=dynamic",
        "--out",
        str(tmp_path),
    )
    assert done.returncode == 0, done.stderr
    report = (tmp_path / "paper.md").read_text()
    assert "dynamic / kinematic capture time" in report
    rows = [line for line in report.splitlines() if line.startswith("| N = ")]
    assert len(rows) == 2
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[3] == "yes" and cells[10] == "yes"  # caught in both modes
        assert 0.9 < float(cells[13]) < 1.1
    assert (tmp_path / "ex4_line" / "N_3" / "kinematic" / "metrics.json").is_file()


OBSTACLE_IN_THE_WAY = {
    "avoidance": {"enabled": False, "governor": False},  # drive straight into it
    "world": {"duration": 12.0, "capture_radius": 0.5},
    "robot": {"x": 0.0, "y": 0.0, "yaw": "aligned"},
    "goal": {"x": 10.0, "y": 0.0, "motion": {"type": "stationary"}},
    "guidance": {"N": 3.0, "c": 0.0},
    "obstacles": [{"type": "box", "x": 5.0, "y": 0.0, "size": [0.6, 3.0, 1.0]}],
}


@pytest.mark.parametrize("actuation", ["kinematic", "dynamic"])
def test_a_collision_is_counted(world, actuation):
    data = {
        **OBSTACLE_IN_THE_WAY,
        "robot": {**OBSTACLE_IN_THE_WAY["robot"], "actuation": actuation},
    }
    result = run_scenario(validate_scenario(data, "test"), world)
    assert result.metrics["collisions"] == 1
    assert result.metrics["min_clearance"] <= 0.0
    if actuation == "dynamic":  # a solid wall: the robot is stopped there
        assert not result.metrics["captured"]
        assert max(result.trajectory["robot_x"]) < 5.0 - 0.3 - 0.49
