"""Every bundled vision scenario, run as written (all on the dynamic robot): it catches its
goal, sees it accurately, rejects the distractor, reacquires after the occlusion."""

import numpy as np
import pytest
from conftest import bundled

from pbtrack.assets import bundled_scenarios
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

ELSEWHERE = {
    "vision/hide",  # a goal that hides, to be searched for: tests/goal/test_reactive.py
    "vision/twin_cross",  # run as written, and judged as here: tests/tracker/test_identity.py
}
VISION = [
    n for n in bundled_scenarios() if bundled(n).perception.mode == "vision" and n not in ELSEWHERE
]


@pytest.fixture(scope="module")
def vision_runs(world):
    return {name: run_scenario(load_scenario(name), world) for name in VISION}


@pytest.mark.parametrize("name", VISION)
def test_vision_scenario_catches_its_goal_on_the_dynamic_robot(vision_runs, name):
    result = vision_runs[name]
    assert result.scenario.robot.actuation == "dynamic"
    assert result.metrics["captured"], result.metrics["end_reason"]
    assert result.metrics["collisions"] == 0
    clearance = result.metrics["min_clearance"]  # as test_obstacle_runs.py checks others
    assert clearance is None or clearance > 0.0


@pytest.mark.parametrize("name", [n for n in VISION if "occlusion" not in n])
def test_vision_sees_the_goal_accurately(vision_runs, name):
    # While the goal is visible and more than 2 m away, at 320 x 240 and 60° horizontal FOV.
    result = vision_runs[name]
    camera = result.scenario.camera
    assert (camera.width, camera.height) == (320, 240)
    assert np.degrees(camera.hfov) == pytest.approx(60.0)
    metrics = result.metrics
    assert metrics["los_rmse_in_view_deg"] <= 0.5
    assert metrics["detection_rate"] >= 0.98
    assert metrics["false_detections"] == 0


def test_the_distractor_is_in_view_and_rejected(vision_runs):
    frames = vision_runs["vision/distractor"].frames
    assert np.sum(frames["candidates"] >= 2) > 20  # both blobs in the image in many frames
    assert not np.any(frames["false_detection"] > 0.5)


def test_occlusion_is_lost_then_reacquired(vision_runs):
    result = vision_runs["vision/occlusion"]
    frames, trajectory = result.frames, result.trajectory
    hidden = (frames["visible"] < 0.5) & (frames["range_true"] > 2.0)
    assert hidden.sum() > 15  # the pillar hides the goal for over a second
    last_hidden = float(frames["t"][np.nonzero(hidden)[0][-1]])
    assert np.any((frames["t"] > last_hidden) & (frames["accepted"] > 0.5))  # seen again
    assert "search" in set(trajectory["mode"])  # it searched meanwhile
    assert result.metrics["longest_loss_s"] > 1.0
    assert result.metrics["captured"]


def test_vision_capture_time_is_within_10_percent_of_oracle(vision_runs, world):
    for name in ("vision/ex1_stationary", "vision/ex4_line"):
        oracle = run_scenario(load_scenario(name, {"perception.mode": "oracle"}), world)
        ratio = vision_runs[name].metrics["capture_time"] / oracle.metrics["capture_time"]
        assert ratio == pytest.approx(1.0, abs=0.10)


def test_the_stationary_goal_of_ex1_is_caught_by_the_truth_on_the_dynamic_robot(world):
    """It drives through the goal: a claim that came late would be scored false; the truth
    ends it as the range reaches the capture radius."""
    overrides = {"robot.actuation": "dynamic", "perception.mode": "vision"}
    result = run_scenario(load_scenario("paper/ex1_stationary", overrides), world)
    m = result.metrics
    assert m["end_reason"] == "captured"
    assert m["min_range"] <= m["capture_radius"] == 0.1
