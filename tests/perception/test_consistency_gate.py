"""The consistency gate: a same-hue pillar beside the goal's path is not taken for the goal."""

from __future__ import annotations

import pbtrack

PILLAR = {"type": "cylinder", "x": 17.5, "y": 13.0, "radius": 0.3, "height": 1.5}
"""Red like the goal, 1.5 m from the goal's line (x = 16), which passes in front of it."""


def _run(world, gate, duration=120.0):
    scenario = pbtrack.load_scenario(
        "vision/distractor",
        {
            "obstacles": [{**PILLAR, "color": [1.0, 0.0, 0.0]}],
            "perception.consistency_gate": gate,
            "world.duration": duration,
        },
    )
    return pbtrack.run(scenario, world).metrics


def test_without_the_gate_the_pillar_is_taken_for_the_goal(world):
    metrics = _run(world, False, duration=12.0)
    assert metrics["false_detections"] > 0.5 * metrics["frames"]  # 127 of 181


def test_with_the_gate_the_goal_is_caught_and_the_pillar_never_taken(world):
    metrics = _run(world, True)
    assert metrics["captured"]
    assert metrics["false_detections"] <= 0.01 * metrics["frames"]


def test_a_capture_claimed_far_from_the_goal_is_a_false_capture(world):
    from pbtrack import Command, Episode, load_scenario

    for goal, reason in [((14.0, 8.0), "false_capture"), ((0.6, 0.0), "captured")]:
        scenario = load_scenario("chase_vision", {"goal.x": goal[0], "goal.y": goal[1]})
        episode = Episode(scenario, world)
        observation = episode.reset()
        episode.step(Command(0.0, 0.0, observation.pan, claim="captured"))
        assert episode.done and episode.end_reason == reason
