"""Every bundled scenario loads, runs and catches its goal; its resolved form reproduces it."""

import numpy as np
import pytest

from pbtrack.assets import bundled_scenarios
from pbtrack.config.load import load_scenario
from pbtrack.output.run_dir import write_run
from pbtrack.sim.runner import run_scenario

NAMES = list(bundled_scenarios())


def test_the_bundled_scenarios_include_the_papers():
    assert {
        "paper/ex1_stationary",
        "paper/ex2_stationary_c",
        "paper/ex4_line",
        "paper/ex5_circle",
    } <= set(NAMES)
    assert all(load_scenario(name).description for name in NAMES)


@pytest.mark.parametrize("actuation", ["kinematic", "dynamic"])
@pytest.mark.parametrize("name", NAMES)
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
