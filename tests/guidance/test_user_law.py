"""A user's guidance law, named as module:attribute in the scenario."""

import re

import numpy as np
import pytest

import pbtrack
from pbtrack.errors import ScenarioError


def _run(world, law, **extra):
    overrides = {"guidance.law": law, "guidance.c": None, "experiment": None, **extra}
    return pbtrack.run(pbtrack.load_scenario("paper/ex4_line", overrides), world)


def test_a_user_law_that_is_pn_rate_flies_as_pn_rate_bit_for_bit(world):
    built_in, user = _run(world, "pn_rate"), _run(world, "user_law:make")
    for column in ("robot_x", "robot_y", "robot_yaw", "yaw_rate_cmd", "los_true"):
        assert np.array_equal(built_in.trajectory[column], user.trajectory[column]), column
    assert user.metrics["capture_time"] == built_in.metrics["capture_time"]


def test_a_user_law_gets_heading_regulation_and_c_as_the_built_in_laws_do(world):
    overrides = {"guidance.law_options": {}, "guidance.c": 0.4, "robot.yaw": -0.8}
    built_in, user = _run(world, "pn_rate", **overrides), _run(world, "user_law:make", **overrides)
    assert built_in.metrics["pn_start_time"] > 0.5  # the start heading is regulated first
    for key in ("pn_start_time", "c_at_pn_start", "capture_time"):
        assert user.metrics[key] == built_in.metrics[key], key
    for column in ("robot_x", "robot_yaw", "mode", "c"):
        assert np.array_equal(built_in.trajectory[column], user.trajectory[column]), column


def test_law_options_reach_the_factory(world):
    start = {"robot.yaw": 0.0}  # the same start heading for both, whatever their N
    doubled = _run(world, "user_law:make", **{"guidance.law_options": {"scale": 2.0}}, **start)
    six = _run(world, "pn_rate", **{"guidance.N": 6.0}, **start)  # 2 × N = 3
    assert np.array_equal(doubled.trajectory["robot_x"], six.trajectory["robot_x"])


@pytest.mark.parametrize(
    ("law", "options", "words"),
    [
        ("no_module_here:make", {}, "cannot import"),
        ("user_law:no_yaw_rate", {}, "without a yaw_rate() method"),
        ("user_law:make", {"nope": 1}, "failed"),
        ("pn", {"scale": 2.0}, "law_options"),
    ],
)
def test_a_broken_law_is_refused_when_the_scenario_loads(law, options, words):
    overrides = {"guidance.law": law, "guidance.law_options": options}
    with pytest.raises(ScenarioError, match=re.escape(words)):
        pbtrack.load_scenario("paper/ex4_line", overrides)
