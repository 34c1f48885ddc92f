"""``world.appearance: randomize``: the appearance keys a scenario does not write, drawn from
its seed and written into it (so its resolved ``scenario.yaml`` holds what was drawn).

Every draw is made, in a fixed order, whether the scenario wrote its key or not: a key
written does not shift the draws of the others, and the resolved scenario, given back,
draws the same values again. Pure: numpy and the validated scenario, no PyBullet.
"""

from __future__ import annotations

import colorsys
import math
import typing
from dataclasses import dataclass
from typing import Any

import numpy as np

from pbtrack import streams
from pbtrack.config.schema import MAX_COORDINATE, GroundConfig, Scenario

APPEARANCE_STREAM = streams.APPEARANCE
"""The draws come from ``np.random.default_rng([seed, APPEARANCE_STREAM])``."""
FIELD_COLOR_STREAM = streams.FIELD_COLORS
"""A random obstacle field's colours come from ``[seed, APPEARANCE_STREAM, 1]``."""
HUE_BAND = 25.0
"""No drawn obstacle colour comes nearer the goal's hue than this [OpenCV hue units, 0–180]
(the detector's default band is ±10)."""
ELEVATION = (math.radians(20.0), math.radians(80.0))
"""The light's elevation above the horizon [rad]; its azimuth is any."""
AMBIENT = (0.3, 0.7)
"""``lighting.ambient``."""
DIFFUSE = (0.3, 0.7)
"""``lighting.diffuse``."""
GROUND_FAMILIES = (
    ("grey", (0.0, 360.0), (0.0, 0.06)),
    ("green", (75.0, 150.0), (0.12, 0.30)),
    ("brown", (20.0, 40.0), (0.15, 0.35)),
)
"""The ground's colour families: (name, hue range [°], saturation range). Saturation stays
below 0.35 (89 of 255): under the detector's least saturation (120), whatever the hue."""
GROUND_VALUE = (0.35, 0.75)
"""The ground colour's HSV value."""
GROUND_TEXTURES: tuple[str, ...] = typing.get_args(GroundConfig.model_fields["texture"].annotation)
"""``ground.texture``'s kinds, drawn with equal chances."""
GROUND_SCALE = (0.5, 2.0)
"""``ground.scale`` [m]."""
OBSTACLE_SATURATION = (0.2, 0.9)
"""A drawn obstacle colour's HSV saturation."""
OBSTACLE_VALUE = (0.3, 0.9)
"""A drawn obstacle colour's HSV value."""
DISTRACTOR_COUNT = (0, 2)
"""Same-hue distractors drawn, both ends included."""
DISTRACTOR_MARGIN = 6.0
"""Drawn distractors stand within this of the box around the robot's and the goal's
starts [m], at least ``DistractorsConfig.keep_clear`` from the segment between them."""


@dataclass(frozen=True)
class AppearanceDraw:
    """One scenario's drawn appearance, every key of it."""

    lighting: dict[str, Any]  # direction, ambient, diffuse
    ground: dict[str, Any]  # color, texture, scale
    distractor_count: int
    obstacle_colors: tuple[tuple[float, float, float], ...]


def goal_hue(rgb: tuple[float, float, float]) -> float:
    """The hue of an RGB colour in [0, 1], in OpenCV's units [0, 180)."""
    return colorsys.rgb_to_hsv(*rgb)[0] * 180.0


def obstacle_color(
    rng: np.random.Generator, goal_color: tuple[float, float, float]
) -> tuple[float, float, float]:
    """A colour whose hue is at least :data:`HUE_BAND` from the goal's (three draws)."""
    hue = (goal_hue(goal_color) + rng.uniform(HUE_BAND, 180.0 - HUE_BAND)) % 180.0
    saturation = rng.uniform(*OBSTACLE_SATURATION)
    value = rng.uniform(*OBSTACLE_VALUE)
    return _rgb(hue / 180.0, saturation, value)


def draw_appearance(
    rng: np.random.Generator, goal_color: tuple[float, float, float], obstacles: int
) -> AppearanceDraw:
    """Every appearance key drawn, in a fixed order (the obstacles' colours last, as their
    number varies)."""
    elevation, azimuth = rng.uniform(*ELEVATION), rng.uniform(0.0, 2.0 * math.pi)
    lighting = {
        "direction": (
            math.cos(elevation) * math.cos(azimuth),
            math.cos(elevation) * math.sin(azimuth),
            math.sin(elevation),
        ),
        "ambient": rng.uniform(*AMBIENT),
        "diffuse": rng.uniform(*DIFFUSE),
    }
    _, hues, saturations = GROUND_FAMILIES[int(rng.integers(len(GROUND_FAMILIES)))]
    hue, saturation = rng.uniform(*hues) / 360.0, rng.uniform(*saturations)
    ground = {
        "color": _rgb(hue, saturation, rng.uniform(*GROUND_VALUE)),
        "texture": GROUND_TEXTURES[int(rng.integers(len(GROUND_TEXTURES)))],
        "scale": rng.uniform(*GROUND_SCALE),
    }
    count = int(rng.integers(DISTRACTOR_COUNT[0], DISTRACTOR_COUNT[1] + 1))
    colors = tuple(obstacle_color(rng, goal_color) for _ in range(obstacles))
    return AppearanceDraw(lighting, ground, count, colors)


def randomized(scenario: Scenario) -> dict[str, Any]:
    """``scenario`` as data, with every appearance key it did not write drawn from its seed."""
    draw = draw_appearance(
        np.random.default_rng([scenario.seed, APPEARANCE_STREAM]),
        scenario.goal.color,
        len(scenario.obstacles),
    )
    data = scenario.model_dump()
    world, written = scenario.world, scenario.world.model_fields_set
    if "lighting" not in written:
        data["world"]["lighting"] = draw.lighting
    elif world.lighting is not None:  # written: its keys not written are drawn
        _fill(data["world"]["lighting"], world.lighting.model_fields_set, draw.lighting)
    _fill(
        data["world"]["ground"],
        world.ground.model_fields_set if "ground" in written else set(),
        draw.ground,
    )
    if "distractors" not in written and draw.distractor_count:
        data["world"]["distractors"] = _distractors_around_starts(scenario, draw.distractor_count)
    for index, obstacle in enumerate(scenario.obstacles):
        if "color" not in obstacle.model_fields_set:
            data["obstacles"][index]["color"] = draw.obstacle_colors[index]
    return data


def _fill(section: dict[str, Any], written: set[str], drawn: dict[str, Any]) -> None:
    for key, value in drawn.items():
        if key not in written:
            section[key] = value


def _distractors_around_starts(scenario: Scenario, count: int) -> dict[str, Any]:
    def span(a: float, b: float) -> tuple[float, float]:
        low, high = min(a, b) - DISTRACTOR_MARGIN, max(a, b) + DISTRACTOR_MARGIN
        return max(low, -MAX_COORDINATE), min(high, MAX_COORDINATE)

    robot, goal = scenario.robot, scenario.goal
    return {"count": count, "x": span(robot.x, goal.x), "y": span(robot.y, goal.y)}


def _rgb(hue: float, saturation: float, value: float) -> tuple[float, float, float]:
    r, g, b = colorsys.hsv_to_rgb(hue, saturation, value)
    return (float(r), float(g), float(b))
