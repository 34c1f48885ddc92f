"""What every episode of a scenario holds beyond its listed obstacles, drawn from its seed:
a random obstacle field, distractors and decoys."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from pbtrack import streams
from pbtrack.config.appearance import APPEARANCE_STREAM, FIELD_COLOR_STREAM, obstacle_color
from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
from pbtrack.env.decoys import Decoy, draw_decoys
from pbtrack.errors import ScenarioError
from pbtrack.world.distractors import DISTRACTOR_STREAM, draw_distractors
from pbtrack.world.obstacle_field import draw_obstacle_field


def scenario_obstacles(scenario: Scenario) -> tuple[CylinderObstacle | BoxObstacle, ...]:
    """The scenario's obstacles, with its random field and its distractors drawn from the
    seed: what every episode of it holds."""
    robot, goal = scenario.robot, scenario.goal
    starts = [(robot.x, robot.y), (goal.x, goal.y)]
    obstacles = list(scenario.obstacles)
    if scenario.obstacle_field is not None:
        with _placing(scenario, "obstacle_field"):
            field = draw_obstacle_field(
                scenario.obstacle_field,
                np.random.default_rng([scenario.seed, streams.OBSTACLE_FIELD]),
                starts,
            )
        if scenario.world.appearance == "randomize":  # a field's colours are never written
            rng = np.random.default_rng([scenario.seed, APPEARANCE_STREAM, FIELD_COLOR_STREAM])
            field = [o.model_copy(update={"color": obstacle_color(rng, goal.color)}) for o in field]
        obstacles += field
    if scenario.world.distractors is not None:
        with _placing(scenario, "world.distractors"):
            obstacles += draw_distractors(
                scenario.world.distractors,
                np.random.default_rng([scenario.seed, DISTRACTOR_STREAM]),
                *starts,
                goal.color,
                obstacles,
            )
    return tuple(obstacles)


def scenario_decoys(
    scenario: Scenario, obstacles: tuple[CylinderObstacle | BoxObstacle, ...]
) -> tuple[Decoy, ...]:
    """The scenario's decoys, drawn from the seed clear of ``obstacles`` (its own)."""
    decoys = scenario.world.decoys
    if decoys is None:
        return ()
    robot = scenario.robot
    with _placing(scenario, "world.decoys"):
        return tuple(
            draw_decoys(
                decoys,
                scenario.seed,
                (robot.x, robot.y),
                scenario.goal,
                obstacles,
                scenario.world.duration + 1.0,
            )
        )


@contextmanager
def _placing(scenario: Scenario, key: str) -> Iterator[None]:
    """A draw that cannot be placed (a ValueError) as one line naming the scenario, ``key``
    and the seed."""
    try:
        yield
    except ValueError as exc:
        problem = str(exc).split(": ", 1)[-1]
        raise ScenarioError(
            scenario.name or "scenario", key, f"{problem} (seed {scenario.seed})"
        ) from None
