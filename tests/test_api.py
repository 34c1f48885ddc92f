"""The Python API: the documented example runs, and its loop is ``pbtrack.run``'s."""

import ast
import math
import re
from pathlib import Path

import numpy as np
import pytest

import pbtrack

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

MAX_FUNCTION_LINES = 80


def test_every_public_name_loads():
    for name in pbtrack.__all__:
        assert getattr(pbtrack, name) is not None, name
    with pytest.raises(AttributeError):
        _ = pbtrack.no_such_name


@pytest.mark.parametrize(
    ("name", "overrides"),
    [
        ("paper/ex5_circle", {"world.duration": 8.0}),
        ("chase_vision", {"world.duration": 3.0, "guidance.N": 4}),
        ("clutter_random", {"world.duration": 3.0}),
    ],
)
def test_the_episode_and_tracker_loop_is_pbtrack_run(name, overrides, world):
    scenario = pbtrack.load_scenario(name, overrides=overrides, seed=3)
    result = pbtrack.run(scenario, world)
    rows = []
    with pbtrack.Episode(scenario, world) as episode:
        tracker = pbtrack.Tracker(scenario)
        observation = episode.reset()
        while not episode.done:
            command = tracker.act(observation)
            truth = episode.truth()
            rows.append((observation.t, *observation.odometry[:3], truth.goal.x, command.speed))
            observation = episode.step(command)
    trajectory = result.trajectory
    columns = ("t", "robot_x", "robot_y", "robot_yaw", "goal_x", "speed_cmd")
    for k, column in enumerate(columns):
        assert np.array_equal(np.array([row[k] for row in rows]), trajectory[column]), column
    assert episode.end_reason == result.metrics["end_reason"]


def test_an_observation_holds_no_truth_of_the_goal(world):
    scenario = pbtrack.load_scenario("chase_vision", overrides={"world.duration": 1.0})
    with pbtrack.Episode(scenario, world) as episode:
        observation = episode.reset()
    assert observation.oracle is None  # vision: the LOS is the camera's to find
    assert observation.camera is not None and observation.frame_due
    fields = set(pbtrack.Observation.__slots__)
    assert not fields & {"goal", "truth", "goal_x", "range", "los"}


def test_a_finished_episode_refuses_another_step(world):
    scenario = pbtrack.load_scenario("paper/ex1_stationary", overrides={"world.duration": 0.1})
    with pbtrack.Episode(scenario, world) as episode:
        observation = episode.reset()
        while not episode.done:
            observation = episode.step(pbtrack.Command(1.0, 0.0, 0.0))
        assert episode.end_reason == "timeout" and observation.tick == 6
        with pytest.raises(RuntimeError, match="over"):
            episode.step(pbtrack.Command(1.0, 0.0, 0.0))


def test_a_command_drives_the_kinematic_robot_by_the_unicycle_model(world):
    scenario = pbtrack.load_scenario(
        "paper/ex1_stationary", overrides={"world.duration": 1.0, "robot.yaw": 0.0}
    )
    with pbtrack.Episode(scenario, world) as episode:
        observation = episode.reset()
        for _ in range(60):  # 1 s at 60 Hz: a quarter turn of radius 2 m
            observation = episode.step(pbtrack.Command(math.pi, math.pi / 2, 0.0))
    state = observation.odometry
    assert state.yaw == pytest.approx(math.pi / 2)
    assert (state.x, state.y) == pytest.approx((2.0, 2.0), abs=1e-9)


@pytest.mark.parametrize(
    ("name", "moving"),
    [
        ("paper/ex1_stationary", True),  # yaw: aligned, oracle
        ("vision/ex1_stationary", True),  # yaw: aligned, vision, dynamic base
        ("chase_vision", False),  # yaw 0 with c = 0: heading regulation first
    ],
)
def test_a_robot_on_its_pn_heading_starts_at_the_cruise_speed(name, moving, world):
    """PN from t0 means already moving at vR, as the paper assumes; regulation, at rest."""
    scenario = pbtrack.load_scenario(name, overrides={"world.duration": 0.1})
    with pbtrack.Episode(scenario, world) as episode:
        speed = episode.reset().odometry.speed
    assert speed == pytest.approx(scenario.robot.speed if moving else 0.0, abs=1e-6)


def test_no_function_in_the_package_is_longer_than_80_lines():
    long = []
    for path in sorted(Path(pbtrack.__file__).parent.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES:
                    long.append(f"{path.name}:{node.lineno} {node.name} ({lines} lines)")
    assert not long


def test_the_readme_example_runs_and_its_loop_ends_as_run_does():
    readme = Path(__file__).parents[1] / "README.md"
    code = re.search(r"```python\n(.*?)```", readme.read_text(encoding="utf-8"), re.S)
    assert code is not None
    names: dict = {}
    exec(compile(code.group(1), "README.md", "exec"), names)
    assert names["result"].metrics["captured"]
    assert names["episode"].end_reason == names["result"].metrics["end_reason"] == "captured"


def test_dir_lists_the_public_api_alone():
    """Completion shows what ``__all__`` exports, not the module's own imports."""
    names = dir(pbtrack)
    assert names == sorted(pbtrack.__all__)
    assert not {"Any", "TYPE_CHECKING", "annotations", "importlib"} & set(names)
    assert all(getattr(pbtrack, name) is not None for name in names)
