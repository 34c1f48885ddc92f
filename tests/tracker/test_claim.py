"""A capture is claimed on a fresh measurement and a confident range, never on a prediction
alone (the episode judges the claim by the true range)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

import pbtrack
from pbtrack.perception.estimate import LosEstimate
from pbtrack.tracker.tracker import CLAIM_FRACTION, CLAIM_SIGMAS


@pytest.mark.parametrize(
    ("last_frame_saw_it", "range_", "range_std", "claim"),
    [
        (True, 0.20, 0.02, "captured"),  # 0.20 + 2 × 0.02 ≤ 0.5 × 0.5
        (False, 0.20, 0.02, None),  # the last frame did not see the goal: a prediction
        (True, 0.24, 0.02, None),  # within half the radius, but not 2 σ within it
        (True, 0.45, 0.0, None),  # within the radius: the truth's to end it, not a claim's
        (True, 0.25, 0.0, "captured"),
    ],
)
def test_a_claim_needs_the_last_frame_and_a_confident_range_deep_inside(
    last_frame_saw_it, range_, range_std, claim
):
    scenario = pbtrack.load_scenario("chase_vision")  # capture radius 0.5 m
    tracker = pbtrack.Tracker(scenario)
    assert tracker.vision is not None and (CLAIM_SIGMAS, CLAIM_FRACTION) == (2.0, 0.5)
    tracker.vision.frames.append(SimpleNamespace(accepted=last_frame_saw_it))
    tracker.vision.last_detection_time = 1.0
    estimate = LosEstimate(0.0, 0.0, range_, last_frame_saw_it, range_std)
    assert tracker._claim(estimate, False, 1.0) == claim


def test_no_frame_yet_claims_nothing():
    tracker = pbtrack.Tracker(pbtrack.load_scenario("chase_vision"))
    assert tracker._claim(LosEstimate(0.0, 0.0, 0.1, False), False, 0.0) is None
