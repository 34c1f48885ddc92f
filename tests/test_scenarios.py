"""Every bundled scenario loads; the oracle ones run and catch their goal (on the kinematic
base), and their resolved form reproduces them (the vision ones: test_vision_scenarios.py); the
detection window changes nothing but the cost.
"""

import math

import numpy as np
import pytest
from conftest import bundled

from pbtrack.assets import bundled_scenarios
from pbtrack.output.run_dir import write_run
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

NAMES = list(bundled_scenarios())
VISION = [n for n in NAMES if bundled(n).perception.mode == "vision"]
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


REPRODUCED = {"world.duration": 5.0}


@pytest.mark.parametrize("name", ORACLE)
def test_bundled_scenario_catches_its_goal(name, world, tmp_path):
    """On the kinematic base. The dynamic base runs every vision scenario
    (test_vision_scenarios.py), the obstacle scenarios (test_obstacle_runs.py) and Ex. 1, 4
    (test_dynamic.py); `python benchmarks/every_scenario.py` runs all on both."""
    scenario = load_scenario(name, {"robot.actuation": "kinematic"})
    result = run_scenario(scenario, world)
    assert result.metrics["captured"], result.metrics["end_reason"]
    assert result.metrics["collisions"] == 0
    if scenario.obstacles:
        assert result.metrics["min_clearance"] > 0.0
    # the resolved scenario written with the run is the scenario, every key of it, and
    # reproduces the run exactly (its first 5 s here: the same scenario and seed give the
    # same bytes throughout, test_runs.py and test_bundled_reference.py check)
    write_run(tmp_path, result)
    assert load_scenario(str(tmp_path / "scenario.yaml")) == scenario
    again = run_scenario(load_scenario(str(tmp_path / "scenario.yaml"), REPRODUCED), world)
    rows = len(again.trajectory["t"]) - 1  # the last row: where the shorter run ends
    assert rows >= 5 * scenario.world.control_hz or again.metrics["captured"]
    for column, values in result.trajectory.items():
        np.testing.assert_array_equal(again.trajectory[column][:rows], values[:rows], column)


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
    assert narrow.metrics["los_rmse_in_view_deg"] == pytest.approx(
        whole.metrics["los_rmse_in_view_deg"], rel=0.1
    )
    a, b = whole.trajectory, narrow.trajectory
    assert np.max(np.hypot(a["robot_x"] - b["robot_x"], a["robot_y"] - b["robot_y"])) < 0.01
    assert np.max(np.abs(a["los_est"] - b["los_est"])) < math.radians(0.2)


def test_a_video_of_a_windowed_run_shows_the_whole_view_and_changes_nothing(world):
    scenario = load_scenario("chase_vision", {"world.duration": 6.0, "camera.render_window": True})

    class Sink:
        def __init__(self):
            self.shapes = set()

        def write(self, frame):
            self.shapes.add(frame.camera.image.rgb.shape)

    sink = Sink()
    recorded = run_scenario(scenario, world, [sink])
    plain = run_scenario(scenario, world)
    assert sink.shapes == {(240, 320, 3)}
    assert recorded.metrics["render_fraction"] < 0.2
    for column in ("robot_x", "robot_y", "los_est", "range_est"):
        assert np.array_equal(recorded.trajectory[column], plain.trajectory[column]), column
