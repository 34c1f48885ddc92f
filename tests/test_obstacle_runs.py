"""The avoidance mode in whole runs: Ex. 6's switches, and every obstacle scenario in both
extreme configurations."""

import math

import numpy as np
import pytest
from conftest import bundled

from pbtrack.assets import bundled_scenarios
from pbtrack.paper import experiment_runs
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world.bullet import pb
from pbtrack.world.world import CLEARANCE_HORIZON

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

OBSTACLE_SCENARIOS = [
    name for name in bundled_scenarios() if bundled(name).obstacles or bundled(name).obstacle_field
]


def test_the_obstacle_scenarios_are_bundled():
    assert {
        "paper/ex3_obstacle_los",
        "paper/ex6_obstacle_moving",
        "obstacles/corridor",
        "obstacles/wall",
        "clutter_random",
    } <= set(OBSTACLE_SCENARIOS)


EX6 = experiment_runs(load_scenario("paper/ex6_obstacle_moving"))


@pytest.mark.parametrize(("label", "variant"), EX6, ids=[label for label, _ in EX6])
def test_ex6_switches_smoothly_detours_returns_and_catches(world, label, variant):
    result = run_scenario(load_scenario("paper/ex6_obstacle_moving", variant), world)
    side = variant["avoidance.side"]
    enter, leave = result.switches[0], result.switches[-1]
    assert (enter.kind, leave.kind) == ("avoid", "navigate")
    assert enter.side == side
    assert (enter.n_before, enter.n_after) == (3.0, 1.5 if side == "left" else 6.0)
    for switch in result.switches:  # (42) at every switch
        expected = switch.c_before + (switch.n_before - switch.n_after) * switch.los
        assert switch.c_after == pytest.approx(expected, abs=1e-12)
    heading = result.trajectory["heading_cmd"]
    for switch in result.switches:  # the heading command does not jump at a switch
        k = int(np.searchsorted(result.trajectory["t"], switch.t))
        around = heading[max(k - 5, 0) : k + 6]
        assert np.max(np.degrees(np.abs(np.diff(around)))) < 1.0
    modes = list(result.trajectory["mode"])
    first_avoid = modes.index("avoid")
    assert "navigate" in modes[first_avoid:]  # back to navigation after the obstacle
    assert result.trajectory["N"][-1] == 3.0
    assert result.metrics["captured"] and result.metrics["collisions"] == 0
    # it did turn to the side it chose, relative to the run without the obstacle
    free = run_scenario(
        load_scenario(
            "paper/ex6_obstacle_moving", {**variant, "avoidance.enabled": False, "obstacles": []}
        ),
        world,
    )
    k = int(np.searchsorted(result.trajectory["t"], enter.t + 3.0))
    cross = math.sin(result.trajectory["robot_yaw"][k] - free.trajectory["robot_yaw"][k])
    assert (cross > 0) == (side == "left")


CONFIGURATIONS = [("kinematic", "oracle"), ("dynamic", "vision")]


def _cases():
    """Each obstacle scenario in each configuration, but a vision scenario's own: that run
    is test_vision_scenarios.py's, checked there for the same (no collision, clearance, capture)."""
    for name in OBSTACLE_SCENARIOS:
        own = load_scenario(name)
        for actuation, perception in CONFIGURATIONS:
            if own.perception.mode == "vision" and (own.robot.actuation, perception) == (
                actuation,
                "vision",
            ):
                continue
            yield name, actuation, perception


@pytest.mark.parametrize(("name", "actuation", "perception"), list(_cases()))
def test_obstacle_scenario_has_no_collision_and_catches(world, name, actuation, perception):
    scenario = load_scenario(name, {"robot.actuation": actuation, "perception.mode": perception})
    result = run_scenario(scenario, world)
    assert result.metrics["collisions"] == 0
    assert result.metrics["min_clearance"] is None or result.metrics["min_clearance"] > 0.0
    assert result.metrics["captured"], result.metrics["end_reason"]


def test_the_culled_clearance_is_the_nearest_of_all_obstacles(world):
    # World.clearance asks PyBullet about the obstacles that could be nearest only; the
    # answer must be the brute-force one over every obstacle, touching ones included.
    scenario = load_scenario("obstacles/corridor")
    world.build(scenario)
    pillar = next(o for o in scenario.obstacles if o.type == "cylinder")
    poses = [
        (x, y, yaw) for x in np.linspace(-2.0, 24.0, 14) for y in (-1.0, 0.3) for yaw in (0.0, 2.0)
    ]
    poses.append((pillar.x - pillar.radius - 0.3, pillar.y, 0.0))  # into the pillar
    for x, y, yaw in poses:
        world.set_robot_pose(x, y, yaw)
        every = [
            min(
                (
                    p[8]
                    for p in pb.getClosestPoints(
                        world.robot_id, body, CLEARANCE_HORIZON, physicsClientId=world.client
                    )
                ),
                default=math.inf,
            )
            for body in world.obstacle_ids
        ]
        nearest, touching = world.clearance()
        assert nearest == min(every)
        assert touching == {i for i, d in enumerate(every) if d <= 0.0}
    assert touching and nearest < 0.0  # the last pose overlaps the pillar
