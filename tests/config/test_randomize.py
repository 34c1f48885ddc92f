"""``world.appearance: randomize``: what it draws from the seed, and what it leaves alone."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from pbtrack.config import appearance
from pbtrack.config.schema import Scenario
from pbtrack.resolve import load_scenario

RANDOM = {"world.appearance": "randomize"}


def _appearance(scenario: Scenario) -> tuple[object, ...]:
    world = scenario.world
    return world.lighting, world.ground, world.distractors, [o.color for o in scenario.obstacles]


def _hsv(rgb: tuple[float, float, float]) -> np.ndarray:
    """The colour as the detector sees it: OpenCV's HSV of its 8-bit pixel."""
    pixel = np.array([[[round(255 * c) for c in rgb]]], dtype=np.uint8)
    return cv2.cvtColor(pixel, cv2.COLOR_RGB2HSV)[0, 0].astype(float)


def test_the_same_seed_draws_the_same_appearance_and_another_a_different_one():
    one = load_scenario("waypoints_pillars", RANDOM, seed=1)
    assert _appearance(one) == _appearance(load_scenario("waypoints_pillars", RANDOM, seed=1))
    other = load_scenario("waypoints_pillars", RANDOM, seed=2)
    for mine, theirs in zip(_appearance(one), _appearance(other), strict=True):
        if mine is not None or theirs is not None:
            assert mine != theirs


def test_keys_the_scenario_writes_stay_and_the_others_are_drawn_as_without_them():
    written = load_scenario(
        "vision/distractor",
        {**RANDOM, "world.lighting": {"ambient": 0.5, "shadows": True}, "world.ground.scale": 3.0},
        seed=4,
    )
    drawn = load_scenario("vision/distractor", RANDOM, seed=4)
    assert written.world.lighting.ambient == 0.5 and written.world.lighting.shadows
    assert written.world.lighting.direction == drawn.world.lighting.direction
    assert written.world.lighting.diffuse == drawn.world.lighting.diffuse
    assert written.world.ground.scale == 3.0
    assert written.world.ground.color == drawn.world.ground.color
    assert written.obstacles[0].color == (1.0, 0.25, 0.0)  # the file's orange-red box


def test_a_light_written_as_none_stays_none():
    scenario = load_scenario("chase_vision", {**RANDOM, "world.lighting": None}, seed=5)
    assert scenario.world.lighting is None
    assert scenario.world.ground != load_scenario("chase_vision", seed=5).world.ground


def test_the_resolved_scenario_given_back_is_the_same_scenario():
    for seed in range(6):
        scenario = load_scenario("waypoints_pillars", RANDOM, seed=seed)
        assert Scenario.model_validate(scenario.model_dump(mode="json")) == scenario


def test_a_fixed_appearance_draws_nothing():
    scenario = load_scenario("waypoints_pillars", seed=3)
    assert scenario.world.lighting is None and scenario.world.distractors is None
    assert scenario.world.ground.texture == "none"
    assert scenario.obstacles[0].color == (0.45, 0.45, 0.5)  # the cylinder's default


def test_the_draws_lie_in_their_documented_ranges():
    textures, counts, families = set(), set(), set()
    goal_hue = _hsv((1.0, 0.0, 0.0))[0]
    for seed in range(60):
        scenario = load_scenario("waypoints_pillars", RANDOM, seed=seed)
        light, ground = scenario.world.lighting, scenario.world.ground
        direction = np.array(light.direction)
        elevation = math.degrees(math.asin(direction[2] / np.linalg.norm(direction)))
        assert 20.0 <= elevation <= 80.0
        assert 0.3 <= light.ambient <= 0.7 and 0.3 <= light.diffuse <= 0.7
        assert (light.specular, light.color, light.shadows) == (0.05, (1.0, 1.0, 1.0), False)
        hue, saturation, value = _hsv(ground.color)
        assert saturation < 0.35 * 255 + 1 < 120  # below the detector's least saturation
        assert 0.35 * 255 - 1 <= value <= 0.75 * 255 + 1
        families.add("grey" if saturation < 0.07 * 255 else "green" if hue > 30 else "brown")
        textures.add(ground.texture)
        assert 0.5 <= ground.scale <= 2.0
        distractors = scenario.world.distractors
        counts.add(0 if distractors is None else distractors.count)
        for obstacle in scenario.obstacles:
            distance = abs(_hsv(obstacle.color)[0] - goal_hue)
            assert min(distance, 180 - distance) >= appearance.HUE_BAND - 1  # 8-bit rounding
    assert textures == {"none", "checker", "noise"}
    assert counts == {0, 1, 2}
    assert families == {"grey", "green", "brown"}


@pytest.mark.parametrize("goal_color", [(0.0, 0.8, 0.1), (0.1, 0.2, 1.0), (1.0, 0.5, 0.0)])
def test_obstacle_colours_keep_out_of_any_goals_hue_band(goal_color):
    rng = np.random.default_rng(0)
    goal_hue = _hsv(goal_color)[0]
    hues = []
    for _ in range(500):
        distance = abs(_hsv(appearance.obstacle_color(rng, goal_color))[0] - goal_hue)
        hues.append(min(distance, 180 - distance))
    assert min(hues) >= appearance.HUE_BAND - 1
    assert max(hues) > 85  # all the way round to the opposite hue
