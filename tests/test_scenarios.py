"""Every bundled scenario loads, runs and catches its goal; its resolved form reproduces it.

Vision scenarios run as written (all on the dynamic robot); the others on both bases.
"""

import math

import numpy as np
import pytest

from pbtrack.assets import bundled_scenarios
from pbtrack.output.run_dir import write_run
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

NAMES = list(bundled_scenarios())
VISION = [n for n in NAMES if load_scenario(n).perception.mode == "vision"]
ORACLE = [n for n in NAMES if n not in VISION]


def test_the_bundled_scenarios_include_the_contracted_names():
    assert {
        "paper/ex1_stationary",
        "paper/ex2_stationary_c",
        "paper/ex4_line",
        "paper/ex5_circle",
        "chase_vision",
    } <= set(NAMES)
    assert all(load_scenario(name).description for name in NAMES)
    assert {
        "vision/ex1_stationary",
        "vision/ex4_line",
        "vision/ex5_circle",
        "vision/zigzag",
        "vision/random",
        "vision/distractor",
        "vision/occlusion",
    } <= set(VISION)


@pytest.mark.parametrize("actuation", ["kinematic", "dynamic"])
@pytest.mark.parametrize("name", ORACLE)
def test_bundled_scenario_catches_its_goal(name, actuation, world, tmp_path):
    scenario = load_scenario(name, {"robot.actuation": actuation})
    result = run_scenario(scenario, world)
    assert result.metrics["captured"], result.metrics["end_reason"]
    assert result.metrics["collisions"] == 0
    if scenario.obstacles:
        assert result.metrics["min_clearance"] > 0.0
    # the resolved scenario written with the run reproduces it exactly
    write_run(tmp_path, result)
    again = run_scenario(load_scenario(str(tmp_path / "scenario.yaml")), world)
    for column, values in result.trajectory.items():
        np.testing.assert_array_equal(again.trajectory[column], values, err_msg=column)


@pytest.fixture(scope="module")
def vision_runs(world):
    return {name: run_scenario(load_scenario(name), world) for name in VISION}


@pytest.mark.parametrize("name", VISION)
def test_vision_scenario_catches_its_goal_on_the_dynamic_robot(vision_runs, name):
    result = vision_runs[name]
    assert result.scenario.robot.actuation == "dynamic"
    assert result.metrics["captured"], result.metrics["end_reason"]
    assert result.metrics["collisions"] == 0


@pytest.mark.parametrize("name", [n for n in VISION if "occlusion" not in n])
def test_vision_sees_the_goal_accurately(vision_runs, name):
    # While the goal is visible and more than 2 m away, at 320 x 240 and 60° horizontal FOV.
    result = vision_runs[name]
    camera = result.scenario.camera
    assert (camera.width, camera.height) == (320, 240)
    assert np.degrees(camera.hfov) == pytest.approx(60.0)
    metrics = result.metrics
    assert metrics["los_rmse_deg"] <= 0.5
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


def test_the_detection_window_changes_nothing_but_the_cost(world):
    # With one blob of the goal's colour in view, searching a window around the predicted
    # blob finds the same pixels as searching the whole image: the same run, bit for bit.
    runs = [
        run_scenario(
            load_scenario(
                "chase_vision",
                {
                    "world.duration": 12.0,
                    "perception.detection_window": on,
                    "camera.render_window": False,
                },
            ),
            world,
        )
        for on in (True, False)
    ]
    windowed, whole = (r.trajectory for r in runs)
    for column in ("robot_x", "robot_y", "los_est", "los_rate_est", "range_est"):
        assert np.array_equal(windowed[column], whole[column], equal_nan=True), column


def test_rendering_only_the_window_sees_what_the_whole_image_sees(world):
    # The window's pixels are the whole image's (tests/sensors/test_camera.py); its depths
    # differ in the rasteriser's last bits, so the runs part by little, not bit for bit.
    whole, narrow = (
        run_scenario(
            load_scenario("chase_vision", {"world.duration": 20.0, "camera.render_window": on}),
            world,
        )
        for on in (False, True)
    )
    assert whole.metrics["render_fraction"] == 1.0
    # a window of at least 49 × 49 px of 320 × 240 while tracking; the whole image to acquire
    assert 0.03 < narrow.metrics["render_fraction"] < 0.1
    assert narrow.metrics["detection_rate"] == whole.metrics["detection_rate"] == 1.0
    assert narrow.metrics["false_detections"] == whole.metrics["false_detections"] == 0
    assert narrow.metrics["los_rmse_deg"] == pytest.approx(whole.metrics["los_rmse_deg"], rel=0.1)
    a, b = whole.trajectory, narrow.trajectory
    assert np.max(np.hypot(a["robot_x"] - b["robot_x"], a["robot_y"] - b["robot_y"])) < 0.01
    assert np.max(np.abs(a["los_est"] - b["los_est"])) < math.radians(0.2)


def test_a_video_of_a_windowed_run_shows_the_whole_view_and_changes_nothing(world):
    scenario = load_scenario("chase_vision", {"world.duration": 6.0, "camera.render_window": True})

    class Sink:
        def __init__(self):
            self.shapes = set()

        def write(self, frame):
            self.shapes.add(frame.vision.last_frame.rgb.shape)

    sink = Sink()
    recorded = run_scenario(scenario, world, [sink])
    plain = run_scenario(scenario, world)
    assert sink.shapes == {(240, 320, 3)}
    assert recorded.metrics["render_fraction"] < 0.2
    for column in ("robot_x", "robot_y", "los_est", "range_est"):
        assert np.array_equal(recorded.trajectory[column], plain.trajectory[column]), column
