"""The consistency gate: a same-hue pillar beside the goal's path is not taken for the goal."""

from __future__ import annotations

import pytest

import pbtrack

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

PILLAR = {"type": "cylinder", "x": 17.5, "y": 13.0, "radius": 0.3, "height": 1.5}
"""Red like the goal, 1.5 m from the goal's line (x = 16), which passes in front of it."""


def _run(world, gate=None, duration=120.0):
    """The distractor scenario with a red pillar; the gate as asked (None: the default's)."""
    overrides = {"obstacles": [{**PILLAR, "color": [1.0, 0.0, 0.0]}], "world.duration": duration}
    if gate is not None:
        overrides["perception.consistency_gate"] = gate
    return pbtrack.run(pbtrack.load_scenario("vision/distractor", overrides), world).metrics


def test_without_the_gate_the_pillar_is_taken_and_the_metrics_say_so(world):
    locked, clean = _run(world, False, duration=12.0), _run(world, duration=12.0)
    assert locked["false_detections"] > 0.5 * locked["frames"]
    assert locked["wrong_target_fraction"] > 0.5 and clean["wrong_target_fraction"] < 0.01
    assert locked["tracking_rate"] < 0.5 < clean["tracking_rate"]
    # the true error over every tick: the lock-on's (measured 3.5°), over twice a clean
    # run's (0.02°: where the goal's blob merges with the pillar's, it is split by depth;
    # 1.6° with perception.association off, which coasts those 3 s)
    assert locked["los_rmse_all_deg"] > 2.0 * clean["los_rmse_all_deg"]


def test_by_default_the_goal_is_caught_and_the_pillar_never_taken(world):
    metrics = _run(world)  # the gate is on by default
    assert metrics["captured"]
    assert metrics["false_detections"] <= 0.01 * metrics["frames"]
    assert metrics["wrong_target_fraction"] < 0.01


def test_capture_is_the_truths_and_a_claim_farther_is_a_false_capture(world):
    from pbtrack import Command, Episode, load_scenario

    cases = [  # (goal, claim, outcome): the capture radius is 0.5 m
        ((14.0, 8.0), "captured", "false_capture"),
        ((0.51, 0.0), "captured", "false_capture"),  # just outside: no leniency
        ((0.49, 0.0), None, "captured"),  # within, claimed or not
        ((0.49, 0.0), "captured", "captured"),
    ]
    for goal, claim, reason in cases:
        scenario = load_scenario("chase_vision", {"goal.x": goal[0], "goal.y": goal[1]})
        episode = Episode(scenario, world)
        observation = episode.reset()
        episode.step(Command(0.0, 0.0, observation.pan, claim=claim))
        assert episode.done and episode.end_reason == reason, (goal, claim)


def _first_frames(world, gate):
    scenario = pbtrack.load_scenario(
        "chase_vision",
        {
            "camera.preset": "realistic",
            "world.appearance": "randomize",  # seed 47: a same-hue pillar in the first view
            "perception.consistency_gate": gate,
            "world.duration": 1.0,
        },
        seed=47,
    )
    return pbtrack.run(scenario, world).frames


def test_with_the_gate_the_first_sighting_takes_the_blob_where_the_goal_was_announced(world):
    without, with_gate = _first_frames(world, False), _first_frames(world, True)
    assert without["false_detection"][0] and without["accepted"][0]  # a far pillar won
    assert with_gate["accepted"][0] and not with_gate["false_detection"].any()


def test_the_gate_rejects_a_blob_that_fills_its_box_and_a_range_that_jumps():
    import numpy as np

    from pbtrack.actuation.base import BaseState
    from pbtrack.perception.blob import Blob
    from pbtrack.sensors.camera import Frame
    from pbtrack.tracker.vision import VisionPerception

    scenario = pbtrack.load_scenario("chase_vision", {"perception.consistency_gate": True})
    vision = VisionPerception(scenario)
    rows, cols = np.mgrid[100:120, 150:170]
    depth = np.full((240, 320), 8.0, np.float32)
    frame = Frame(np.zeros((240, 320, 3), np.uint8), depth, np.zeros(3), np.eye(3),
                  (0, 240, 0, 320), (240, 320))  # fmt: skip
    square = Blob(159.5, 109.5, 400, (150, 100, 20, 20), 1.0, 1.0, rows.ravel(), cols.ravel())
    disc = (rows - 109.5) ** 2 + (cols - 159.5) ** 2 <= 100
    ball = Blob(159.5, 109.5, int(disc.sum()), (150, 100, 20, 20), 0.8, 1.0, rows[disc], cols[disc])
    # a ball of radius 0.25 m at 8 m is fx · 0.25 / 8.25 ≈ 8.4 px across its radius: 10 px is
    # within the size band; the square is too, but fills its box
    state = BaseState(-8.0, 0.0, 0.0, 0.0, 0.0)  # the robot far behind the camera's point
    assert vision._plausible(ball, frame, state)
    assert not vision._plausible(square, frame, state)
    assert vision._gate(0.0, 0.5, 15.0, 5.0) == -1.0  # acquired at 15 m: the filters start
    vision._fold_in(0.0, 0.5, 15.0, 5.0)
    assert vision._gate(0.1, 0.5, 4.4, 5.0) is None  # same bearing, 4.4 m: not the goal
    assert vision._gate(0.2, 0.5, 15.0, 5.0) is not None
