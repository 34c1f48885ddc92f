"""A scenario's own per_seed: its keys and laws checked when it is loaded, one line each,
named as the per_seed key they are."""

import pytest
import yaml

import pbtrack
from pbtrack.errors import ScenarioError

BASE = {"world.duration": 1.0}


@pytest.mark.parametrize(
    ("law", "key", "problem"),
    [
        ({"goal.x": {"uniform": [2.0, 1.0]}}, "per_seed.goal.x", "low ≤ high"),
        ({"goal.x": {"normal": [1, 2]}}, "per_seed.goal.x", "{uniform: [low, high]} or {choice"),
        ({"goal.x": 7}, "per_seed.goal.x", "{uniform: [low, high]} or {choice"),
        ({"goal.x": {"choice": []}}, "per_seed.goal.x", "at least 1 item"),
        ({"goal.q": {"uniform": [1.0, 2.0]}}, "per_seed.goal.q", "unknown key"),
        ({"goal.motion.typo": {"choice": [1]}}, "per_seed.goal.motion.typo", "did you mean 'type'"),
        ({"camera.width": {"uniform": [30, 50]}}, "per_seed.camera.width", "valid integer"),
    ],
)
def test_a_wrong_per_seed_is_named_when_the_scenario_is_loaded(law, key, problem, tmp_path):
    path = tmp_path / "drawn.yaml"
    goal = {"x": 10.0, "y": 5.0, "motion": {"type": "line", "heading": 0.0, "speed": 0.5}}
    path.write_text(yaml.safe_dump({"goal": goal, "per_seed": law}))
    for vary in (False, True):
        with pytest.raises(ScenarioError) as caught:
            pbtrack.load_scenario(str(path), BASE, vary_start=vary)
        assert caught.value.key == key and problem in caught.value.problem
        assert "command line" not in caught.value.problem and "\n" not in str(caught.value)


def test_a_declared_per_seed_draws_the_start_and_keeps_the_callers_keys():
    law = {"goal.x": {"uniform": [5.0, 6.0]}, "goal.y": {"choice": [1.0, 2.0]}}
    plain = pbtrack.load_scenario("chase_vision", {**BASE, "per_seed": law}, seed=4)
    assert (plain.goal.x, plain.goal.y) == (14.0, 8.0)  # a run keeps the file's start
    drawn = pbtrack.load_scenario(
        "chase_vision", {**BASE, "per_seed": law}, seed=4, vary_start=True
    )
    assert 5.0 <= drawn.goal.x <= 6.0 and drawn.goal.y in (1.0, 2.0)
    again = pbtrack.load_scenario(
        "chase_vision", {**BASE, "per_seed": law}, seed=4, vary_start=True
    )
    assert again == drawn
    kept = pbtrack.load_scenario(
        "chase_vision", {**BASE, "per_seed": law, "goal.x": 9.5}, seed=4, vary_start=True
    )
    assert kept.goal.x == 9.5 and kept.goal.y == drawn.goal.y
