"""Pure and deviated pursuit, kinematic + oracle, against the collision-course triangle."""

import math

import numpy as np
import pytest
import yaml

from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario

ROBOT_SPEED, GOAL_SPEED, GOAL_HEADING = 1.0, 0.5, 0.0  # [m/s], [m/s], [rad]
GOAL_START = (10.0, 10.0)  # [m]; the robot starts at the origin
CAPTURE_RADIUS = 0.5  # [m]


def _scenario(tmp_path, guidance):
    text = {
        "world": {"duration": 60.0, "capture_radius": CAPTURE_RADIUS},
        "robot": {"x": 0.0, "y": 0.0, "yaw": "aligned", "speed": ROBOT_SPEED},
        "goal": {
            "x": GOAL_START[0],
            "y": GOAL_START[1],
            "motion": {"type": "line", "heading": GOAL_HEADING, "speed": GOAL_SPEED},
        },
        "guidance": guidance,
    }
    path = tmp_path / "pursuit.yaml"
    path.write_text(yaml.safe_dump(text))
    return load_scenario(path)


def test_deviated_pursuit_without_lead_is_pure_pursuit_bit_for_bit(tmp_path, world):
    pure = run_scenario(_scenario(tmp_path, {"law": "pure_pursuit"}), world)
    deviated = run_scenario(_scenario(tmp_path, {"law": "deviated_pursuit", "lead": 0.0}), world)
    for name, column in pure.trajectory.items():
        assert np.array_equal(column, deviated.trajectory[name]), name
    assert pure.trajectory["N"][0] == 1.0 and pure.metrics["captured"]


def test_the_collision_course_lead_holds_the_los_and_flies_straight(tmp_path, world):
    los0 = math.atan2(GOAL_START[1], GOAL_START[0])
    range0 = math.hypot(*GOAL_START)
    aspect = GOAL_HEADING - los0  # φ0 = θG − σ0
    lead = math.asin(GOAL_SPEED * math.sin(aspect) / ROBOT_SPEED)  # r σ̇ = 0 in (20)
    closing = ROBOT_SPEED * math.cos(lead) - GOAL_SPEED * math.cos(aspect)  # −ṙ
    expected = (range0 - CAPTURE_RADIUS) / closing  # [s]
    result = run_scenario(_scenario(tmp_path, {"law": "deviated_pursuit", "lead": lead}), world)
    trajectory = result.trajectory
    assert result.metrics["captured"]
    assert result.metrics["capture_time"] == pytest.approx(expected, rel=0.01)
    assert np.max(np.abs(trajectory["los_rate_true"])) < 1e-5  # the LOS holds still [rad/s]
    assert np.ptp(trajectory["los_true"]) < 1e-4  # [rad]: rounding, over 1400 ticks
    assert np.ptp(trajectory["robot_yaw"]) < 1e-4  # a straight line, at σ0 + δ
    assert trajectory["robot_yaw"][0] == pytest.approx(los0 + lead)
    # pure pursuit on the same goal turns and takes longer: the lead is what makes it straight
    pure = run_scenario(_scenario(tmp_path, {"law": "pure_pursuit"}), world)
    assert pure.metrics["capture_time"] > 1.02 * result.metrics["capture_time"]  # 24.53 s
    assert np.ptp(pure.trajectory["robot_yaw"]) > 0.1


@pytest.mark.parametrize(
    ("guidance", "key"),
    [
        ({"law": "pure_pursuit", "N": 3.0}, "guidance.N"),
        ({"law": "deviated_pursuit", "lead": 0.2, "c": 0.0}, "guidance.c"),
        ({"law": "pn", "lead": 0.2}, "guidance.lead"),
        ({"law": "pure_pursuit", "through_point": [1.0, 2.0]}, "guidance.through_point"),
    ],
)
def test_keys_a_law_does_not_use_are_refused(tmp_path, guidance, key):
    from pbtrack.errors import ScenarioError

    with pytest.raises(ScenarioError) as error:
        _scenario(tmp_path, guidance)
    assert error.value.key == key


def test_the_resolved_scenario_of_a_pursuit_law_loads_again(tmp_path):
    scenario = _scenario(tmp_path, {"law": "deviated_pursuit", "lead": "10deg"})
    again = tmp_path / "again.yaml"
    again.write_text(yaml.safe_dump(scenario.model_dump(mode="json")))
    assert load_scenario(again) == scenario
