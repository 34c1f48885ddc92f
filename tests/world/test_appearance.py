"""The world's appearance as TinyRenderer draws it: the light, the ground, distractors, and
``world.appearance: randomize`` in whole runs."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from pbtrack.assets import urdf_path
from pbtrack.config.schema import GROUND_COLOR, footprint_radius
from pbtrack.env.episode import Episode
from pbtrack.env.placement import scenario_obstacles
from pbtrack.perception.blob import HsvThresholds
from pbtrack.resolve import load_scenario
from pbtrack.sensors.camera import Camera
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World
from pbtrack.world.distractors import segment_distance
from pbtrack.world.ground import CHECKER_DARK, GROUND_HALF_SIZE, NOISE_RANGE, texture_image

GROUND = (slice(100, 160), slice(0, 100))
"""Rows and columns of the view below that show only the ground."""
PLAIN = int(0.55 * 255), int(0.57 * 255), int(0.52 * 255)
"""The default ground's colour as TinyRenderer holds it: 8-bit, truncated."""


def _view(world: World, overrides: dict | None = None) -> np.ndarray:
    """The camera's whole image, looking at the goal 4.1 m ahead and the ground before it."""
    scenario = load_scenario("chase_vision", {"goal.x": 4.0, "goal.y": 1.0, **(overrides or {})})
    world.build(scenario)
    camera = Camera(world, scenario.camera)
    camera.set_pan(math.atan2(1.0, 4.0))
    return camera.render().rgb


def _lit(direction, ambient=0.3, diffuse=0.6, **more) -> dict:
    light = {"direction": direction, "ambient": ambient, "diffuse": diffuse, "specular": 0.0}
    return {"world.lighting": {**light, **more}}


def _elevated(degrees: float) -> list[float]:
    elevation = math.radians(degrees)
    return [math.cos(elevation), 0.0, math.sin(elevation)]


def test_lighting_at_the_renderers_defaults_changes_no_pixel(world):
    plain = _view(world)
    assert np.array_equal(_view(world, {"world.lighting": {}}), plain)
    assert not np.array_equal(_view(world, _lit([0, 0, 1])), plain)
    # a client keeps the last light it was given, through resets: the next build puts
    # TinyRenderer's own back
    assert np.array_equal(_view(world), plain)
    with World() as fresh:
        assert np.array_equal(_view(fresh), plain)


def test_diffuse_light_follows_the_cosine_of_its_incidence(world):
    ambient = _view(world, _lit([0, 0, -1]))[GROUND].astype(float)
    assert ambient.std(axis=(0, 1)).max() == 0.0  # a flat ground: one colour
    assert ambient[0, 0] == pytest.approx([int(0.3 * c) for c in PLAIN])
    overhead = _view(world, _lit([0, 0, 1]))[GROUND].astype(float)
    assert overhead[0, 0] == pytest.approx([int(0.9 * c) for c in PLAIN], abs=1)
    span = overhead[0, 0] - ambient[0, 0]
    for degrees in (60, 45, 30, 15, 5):
        ground = _view(world, _lit(_elevated(degrees)))[GROUND].astype(float)
        share = (ground.mean(axis=(0, 1)) - ambient[0, 0]) / span
        # measured: within 0.009 of the cosine; 1.5 levels of the 84 to 88 spanned is 0.018
        for channel in range(3):
            cosine = math.sin(math.radians(degrees))
            assert share[channel] == pytest.approx(cosine, abs=1.5 / span[channel])


def test_the_lights_colour_tints_the_direct_light_not_the_ambient(world):
    ground = _view(world, _lit([0, 0, 1], color=[1.0, 0.5, 0.0]))[GROUND]
    tint = np.array([1.0, 0.5, 0.0])
    expected = np.floor(np.array(PLAIN) * (0.3 + 0.6 * tint) + 1e-9)
    assert ground[0, 0] == pytest.approx(expected, abs=1)


@pytest.mark.parametrize("degrees", [90, 45])
def test_the_highlight_grows_as_the_square_of_the_mirrored_lights_height(world, degrees):
    # on the flat ground the light mirrored about the normal rises as high as the light
    light = _lit(_elevated(degrees), diffuse=0.0)
    light["world.lighting"]["specular"] = 0.5
    ground = _view(world, light)[GROUND]
    share = 0.3 + 0.5 * math.sin(math.radians(degrees)) ** 2
    assert ground[0, 0] == pytest.approx(np.array(PLAIN) * share, abs=1)


def test_a_shadow_takes_at_most_a_fifth_of_the_direct_light(world):
    direction = [-0.3, 0.2, 1.0]
    cosine = direction[2] / np.linalg.norm(direction)
    lit = _view(world, _lit(direction))
    shadowed = _view(world, _lit(direction, shadows=True))
    ground_lit, ground_shadowed = lit[GROUND].astype(int), shadowed[GROUND].astype(int)
    darkest = np.floor(np.array(PLAIN) * (0.3 + 0.8 * 0.6 * cosine)) - 1
    assert (ground_shadowed <= ground_lit).all() and (ground_shadowed >= darkest).all()
    assert np.count_nonzero((shadowed != lit).any(axis=2)) > 0.05 * lit.shape[0] * lit.shape[1]


def test_a_checker_ground_shows_two_intensities_a_fixed_ratio_apart(world):
    ground = _view(world, {"world.ground.texture": "checker"})[GROUND]
    green = ground[:, :, 1].ravel()
    levels, counts = np.unique(green, return_counts=True)
    light, dark = levels[np.argsort(counts)[-2:]].max(), levels[np.argsort(counts)[-2:]].min()
    assert counts[np.argsort(counts)[-2:]].sum() > 0.9 * green.size  # two squares' colours
    assert dark / light == pytest.approx(CHECKER_DARK, abs=0.01)
    plain = _view(world)[GROUND][0, 0, 1]
    assert light == plain  # the light squares are the plain ground


def test_the_ground_model_is_what_the_schema_and_the_mesh_assume():
    visual = ET.parse(urdf_path("plane.urdf")).find("link/visual")
    size = [float(v) for v in visual.find("geometry/box").get("size").split()]
    assert size[:2] == [2 * GROUND_HALF_SIZE] * 2
    assert float(visual.find("origin").get("xyz").split()[2]) + size[2] / 2 == 0.0  # top z = 0
    rgba = [float(v) for v in visual.find("material/color").get("rgba").split()]
    assert tuple(rgba[:3]) == GROUND_COLOR


def test_the_textures_are_tileable_and_in_their_range():
    checker = texture_image("checker")
    assert set(np.unique(checker)) == {255, round(255 * CHECKER_DARK)}
    noise = texture_image("noise").astype(int)
    assert noise.min() == round(255 * NOISE_RANGE[0]) and noise.max() == 255
    inner = np.abs(np.diff(noise, axis=1)).max()
    assert np.abs(noise[:, 0] - noise[:, -1]).max() <= inner  # no seam where it repeats
    assert np.array_equal(noise, texture_image("noise").astype(int))  # seeded


def test_a_ground_colour_recolours_the_plain_ground(world):
    plain = _view(world)[GROUND].reshape(-1, 3)
    ground = _view(world, {"world.ground.color": [0.2, 0.4, 0.6]})[GROUND].reshape(-1, 3)
    assert len(np.unique(ground, axis=0)) == 1
    shading = plain[0] / np.array(PLAIN)  # the default light's, on the flat ground
    expected = shading * np.array([int(255 * c) for c in (0.2, 0.4, 0.6)])
    assert ground[0] == pytest.approx(expected, abs=1)


DYNAMIC = {"robot.actuation": "dynamic", "world.duration": 3.0}


def test_a_textured_ground_changes_pixels_not_physics(world):
    def trajectory(overrides):
        scenario = load_scenario("paper/ex1_stationary", {**DYNAMIC, **overrides})
        return run_scenario(scenario, world).trajectory

    plain = trajectory({})
    textured = trajectory({"world.ground.texture": "noise"})
    assert plain.keys() == textured.keys()
    for column in plain:
        np.testing.assert_array_equal(plain[column], textured[column], err_msg=column)


RANDOM = {"world.appearance": "randomize"}
DISTRACTORS = {"count": 3, "x": [4.0, 7.5], "y": [-2.0, 2.0], "keep_clear": 1.0}
"""Ahead of ``waypoints_pillars``' robot, in its camera's view and its lidar's range."""


def _with_distractors(seed: int, **more) -> object:
    return load_scenario(
        "waypoints_pillars", {"world.distractors": {**DISTRACTORS, **more}}, seed=seed
    )


def test_distractors_are_drawn_from_the_seed_in_the_area_clear_of_the_starts():
    scenario = _with_distractors(1)
    drawn = scenario_obstacles(scenario)
    listed = len(scenario.obstacles)
    assert drawn[:listed] == tuple(scenario.obstacles)  # appended to the listed ones
    distractors = drawn[listed:]
    assert len(distractors) == 3
    assert drawn == scenario_obstacles(_with_distractors(1))
    assert drawn[listed:] != scenario_obstacles(_with_distractors(2))[listed:]
    robot, goal = (scenario.robot.x, scenario.robot.y), (scenario.goal.x, scenario.goal.y)
    for d in distractors:
        assert d.type == "cylinder" and d.color == scenario.goal.color
        assert 4.0 <= d.x <= 7.5 and -2.0 <= d.y <= 2.0
        assert 0.15 <= d.radius <= 0.35 and 0.5 <= d.height <= 1.2
        assert segment_distance((d.x, d.y), robot, goal) >= 1.0 + d.radius
        for other in drawn:
            if other is not d:
                reach = d.radius + footprint_radius(other) + 0.5
                assert math.hypot(d.x - other.x, d.y - other.y) >= reach
    blue = scenario_obstacles(_with_distractors(1, color=[0.0, 0.0, 1.0]))[listed:]
    assert {d.color for d in blue} == {(0.0, 0.0, 1.0)}


def test_distractors_are_obstacles_the_lidar_sees_and_the_camera_sees_in_the_goals_hue(world):
    scenario = load_scenario(
        "waypoints_pillars",
        {"world.distractors": DISTRACTORS, "perception.mode": "vision", "obstacles": []},
        seed=1,
    )
    with Episode(scenario, world) as episode:
        episode.reset()
        ids = world.obstacle_ids
        assert len(ids) == 3 and len(episode.obstacles) == 3
        scan = episode.lidar.scan()
        assert set(ids) <= set(scan.body[scan.hit])  # all within the lidar's 8 m
        episode.camera.set_pan(0.0)
        image = episode.camera.render().rgb
    mask = HsvThresholds.for_color(scenario.goal.color, 10.0, 120, 60).mask(image)
    goal_alone = load_scenario("waypoints_pillars", {"perception.mode": "vision", "obstacles": []})
    with Episode(goal_alone, world) as episode:
        episode.reset()
        episode.camera.set_pan(0.0)
        alone = HsvThresholds.for_color(scenario.goal.color, 10.0, 120, 60).mask(
            episode.camera.render().rgb
        )
    assert np.count_nonzero(mask) > np.count_nonzero(alone) + 100  # the distractors' pixels


def test_the_goal_passes_the_detectors_thresholds_under_the_darkest_drawn_light(world):
    # the least ambient and diffuse drawn, the light low behind the goal: the side that the
    # camera sees gets the ambient light only
    dark = _lit(_elevated(20.0), ambient=0.3, diffuse=0.3, specular=0.05)
    image = _view(world, dark)
    red = (image[:, :, 0] > 0) & (image[:, :, 1] == 0) & (image[:, :, 2] == 0)
    assert np.count_nonzero(red) > 300  # the ball
    assert image[red][:, 0].min() == int(0.3 * 255)  # 76, against min_value 60
    mask = HsvThresholds.for_color((1.0, 0.0, 0.0), 10.0, 120, 60).mask(image)
    assert np.array_equal(mask, red)


@pytest.mark.parametrize("seed", range(10))
def test_chase_vision_randomized_detects_the_goal_in_its_first_frame(world, seed):
    scenario = load_scenario(
        "chase_vision", {"world.duration": 2.0, "world.appearance": "randomize"}, seed=seed
    )
    frames = run_scenario(scenario, world).frames
    assert frames["visible"][0] == 1.0 and frames["detected"][0] == 1.0
    assert frames["false_detection"][0] == 0.0


def test_randomize_recolours_a_random_field_out_of_the_goals_hue_band():
    def field(seed: int) -> tuple[object, ...]:
        return scenario_obstacles(load_scenario("clutter_random", RANDOM, seed=seed))

    fixed = scenario_obstacles(load_scenario("clutter_random", seed=1))
    drawn = field(1)
    assert [(o.x, o.y) for o in drawn] == [(o.x, o.y) for o in fixed]  # the same field
    assert drawn == field(1) and [o.color for o in drawn] != [o.color for o in field(2)]
    goal_hue = HsvThresholds.for_color((1.0, 0.0, 0.0), 10.0, 120, 60).hue
    for obstacle in drawn:
        hue = HsvThresholds.for_color(obstacle.color, 10.0, 120, 60).hue
        assert min(abs(hue - goal_hue), 180 - abs(hue - goal_hue)) >= 24  # 25, 8-bit rounded


@pytest.mark.parametrize("mode", ["oracle", "vision"])
def test_the_tracker_steers_round_a_distractor_on_its_path(world, mode):
    # seed 4 draws one pillar (r 0.33 m) 0.8 m beside the path PN takes north; a tracker
    # that left distractors out of its obstacles drove into it and stayed there
    scenario = load_scenario(
        "chase_vision",
        {"world.appearance": "randomize", "perception.mode": mode, "world.duration": 30.0},
        seed=4,
    )
    result = run_scenario(scenario, world)
    assert "avoid" in set(result.trajectory["mode"].tolist())
    assert result.metrics["collisions"] == 0
    assert result.metrics["captured"]
