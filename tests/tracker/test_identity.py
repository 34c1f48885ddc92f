"""Keeping the goal's identity among look-alikes (``perception.association``): the pieces on
synthetic input, then the tracker on a bundled scenario where a ball passes in front of a
pillar of its own colour."""

from __future__ import annotations

import numpy as np
import pytest

from pbtrack.eval.suite import load_suite
from pbtrack.perception.blob import Blob
from pbtrack.perception.obstacles import Circle
from pbtrack.resolve import load_scenario
from pbtrack.sim.metrics import passing_frames
from pbtrack.sim.runner import run_scenario
from pbtrack.tracker.identity import (
    CLEAR_MARGIN,
    MAX_COAST,
    OTHER_CONFIRM,
    REACH_SLACK,
    STATIC_AFTER,
    STATIC_DRIFT,
    LookAlikes,
    StaticObjects,
    Together,
    depth_apart,
    depth_classes,
    is_merged,
    pick,
    reachable,
    split_blob,
    split_by_depth,
    split_merged,
)


def _blob(mask: np.ndarray) -> Blob:
    rows, cols = np.nonzero(mask)
    x, y = int(cols.min()), int(rows.min())
    w, h = int(cols.max()) - x + 1, int(rows.max()) - y + 1
    return Blob(float(cols.mean()), float(rows.mean()), int(rows.size), (x, y, w, h), 1.0, 1.0,
                rows, cols)  # fmt: skip


def test_a_circle_that_stands_still_becomes_fixed_and_a_moving_one_never():
    static = StaticObjects(goal_radius=0.25)
    goal = (0.0, 0.0)
    for k in range(30):  # 3 s of scans at 10 Hz
        t = 0.1 * k
        pillar = Circle(5.0 + 0.01 * (-1) ** k, 2.0, 0.3)  # a fit's jitter
        decoy = Circle(-5.0 + 0.3 * t, 3.0, 0.21)  # 0.3 m/s
        static.observe(t, [pillar, decoy], goal)
        if t < STATIC_AFTER - 1e-9:
            assert not static.fixed
    fixed = static.fixed
    assert len(fixed) == 1 and fixed[0].x == pytest.approx(5.0, abs=0.02)
    assert static.holds(5.0, 2.0 + 0.3 + 0.05)  # inside, with the slack
    assert not static.holds(5.0, 2.0 + 0.3 + 0.2)
    assert not static.holds(-5.0 + 0.3 * 2.9, 3.0)  # where the decoy is now


def test_a_circle_by_the_goal_is_not_judged():
    static = StaticObjects(goal_radius=0.25)
    for k in range(30):
        static.observe(0.1 * k, [Circle(1.0, 0.0, 0.21)], goal=(0.0, 0.0))
    assert not static.fixed  # within both radii and CLEAR_OF_GOAL of the estimate: maybe it


def test_the_fixed_drift_bound():
    static = StaticObjects(goal_radius=0.25)
    speed = 1.5 * STATIC_DRIFT / STATIC_AFTER  # it leaves the drift bound before it is fixed
    for k in range(40):
        static.observe(0.1 * k, [Circle(5.0 + speed * 0.1 * k, 0.0, 0.3)], goal=(-5.0, 0.0))
    assert not static.fixed


def test_reachable_is_the_top_speed_disc():
    assert reachable((3.0, 0.0), (0.0, 0.0), age=1.0, top_speed=2.0)  # 3 ≤ 1 + 2
    assert not reachable((3.1, 0.0), (0.0, 0.0), age=1.0, top_speed=2.0)
    assert reachable((REACH_SLACK, 0.0), (0.0, 0.0), age=0.0, top_speed=2.0)


def test_depth_classes_are_otsus():
    values = np.array([10.0] * 20 + [14.0] * 10)
    threshold, near, far = depth_classes(values)
    assert (near, far) == (10.0, 14.0)
    assert 10.0 <= threshold < 14.0
    assert depth_classes(np.array([1.0, 2.0, np.nan])) is None


def test_the_quick_no_split_test_never_spares_a_split_that_depth_classes_makes():
    # _cannot_part answers "no split" from the span alone: wherever it does, depth_classes
    # (float32 sums, as a frame's depths are) gives no classes or none more than apart
    from pbtrack.tracker.identity import _cannot_part

    rng = np.random.default_rng(3)
    spared = 0
    for _ in range(3000):
        n = int(rng.choice([3, 8, 9, 50, 900, 20000]))
        far = float(rng.uniform(0.05, 60.0))
        spread = float(rng.uniform(0.0, 2.0))
        if rng.random() < 0.5:  # skewed, or two clusters (their means the span apart)
            offsets = rng.random(n) ** rng.uniform(0.2, 5.0)
        else:
            offsets = (rng.random(n) < rng.uniform(0.1, 0.9)) + 0.001 * rng.random(n)
        values = (far - spread * offsets).astype(np.float32)
        values[rng.random(n) < 0.05] = np.nan
        apart = float(np.float32(spread) * rng.uniform(0.9, 1.2))  # around the span
        if _cannot_part(values, apart):
            spared += 1
            classes = depth_classes(values)
            assert classes is None or classes[2] - classes[1] <= apart
    assert spared > 300
    ball = 6.0 - 0.25 * np.random.default_rng(0).random(700).astype(np.float32)
    assert _cannot_part(ball, depth_apart(ball, 0.25, 0.0))  # one ball: spared the sort


def test_a_ball_in_front_of_a_pillar_is_split_at_the_depth_gap():
    rows, cols = np.mgrid[0:60, 0:60]
    pillar = (cols >= 20) & (cols < 40) & (rows < 55)
    ball = (rows - 40) ** 2 + (cols - 45) ** 2 <= 8**2
    depth = np.where(
        ball,
        6.0 - 0.2 * np.sqrt(np.clip(1 - ((rows - 40) ** 2 + (cols - 45) ** 2) / 64, 0, 1)),
        9.0,
    )
    merged = _blob(pillar | ball)
    values = depth[merged.rows, merged.cols]
    parts = split_by_depth(merged, values, values, depth_apart(values, 0.25, 0.0))
    assert len(parts) == 2
    near, far = parts
    assert near.area == int(ball.sum())
    assert (near.u, near.v) == pytest.approx((45.0, 40.0), abs=0.05)  # the ball's centre
    assert far.area == int((pillar & ~ball).sum())


def test_one_ball_is_not_split_however_noisy_its_depth():
    rng = np.random.default_rng(0)
    rows, cols = np.mgrid[0:40, 0:40]
    ball = (rows - 20) ** 2 + (cols - 20) ** 2 <= 10**2
    blob = _blob(ball)
    noise = 0.0015  # realistic: σ = 0.0015 d², 0.6 m at 20 m
    values = 20.0 + rng.normal(0.0, noise * 20.0**2, blob.area)
    assert split_by_depth(blob, values, values, depth_apart(values, 0.25, noise)) == []
    _, near, far = depth_classes(values)
    assert far - near > depth_apart(values, 0.25, 0.0)  # the noise alone would part them


def test_two_balls_side_by_side_are_split_into_discs_at_their_centres():
    rows, cols = np.mgrid[0:40, 0:60]
    radius = 6.0
    left = (rows - 20.0) ** 2 + (cols - 22.0) ** 2 <= radius**2
    right = (rows - 21.0) ** 2 + (cols - 33.0) ** 2 <= radius**2  # touching, 1 px lower
    blob = _blob(left | right)
    assert is_merged(blob, radius)
    discs = split_merged(blob, radius)
    assert len(discs) == 2
    centres = sorted((d.u, d.v) for d in discs)
    assert centres[0] == pytest.approx((22.0, 20.0), abs=0.6)
    assert centres[1] == pytest.approx((33.0, 21.0), abs=0.6)
    one = _blob(left)
    assert not is_merged(one, radius) and split_merged(one, radius) == []


def test_one_ball_behind_another_is_merged_but_not_split():
    rows, cols = np.mgrid[0:60, 0:60]
    front = (rows - 30) ** 2 + (cols - 30) ** 2 <= 12**2  # balls of 10 px at their depth,
    behind = (rows - 30) ** 2 + (cols - 33) ** 2 <= 12**2  # seen 12 px across (blurred)
    blob = _blob(front | behind)  # more than 1.6 times a ball's area, no longer than
    assert is_merged(blob, 10.0)  # 1.4 of its diameters: two in one, not side by side
    assert split_merged(blob, 10.0) == []
    depth = np.full(blob.area, 8.0)
    ball = (0.25, 10.0 * 8.25 / 0.25, 0.0)  # radius [m], fx [px], depth noise
    assert split_blob(blob, depth, depth, ball, tracking=True) == []  # neither measurable
    assert split_blob(blob, depth, depth, ball, tracking=False) == [blob]


def test_a_look_alike_at_constant_velocity_is_predicted_exactly():
    lookalikes = LookAlikes(window=2.0, top_speed=2.0)
    for k in range(16):  # 15 frames/s, 0.3 m/s along x and -0.4 along y
        t = k / 15.0
        lookalikes.observe(t, [(10.0 + 0.3 * t, 2.0 - 0.4 * t)])
    t = 15 / 15.0 + 1.0  # one second unseen
    where = lookalikes.near(t, (10.3 + 0.3, 1.6 - 0.4))
    assert where == pytest.approx((10.6, 1.2), abs=1e-9)
    assert lookalikes.near(t, (20.0, 20.0)) is None  # nothing together with a goal there


def test_a_look_alike_counts_once_seen_often_enough():
    """A blob seen now and then near the goal (the noise of a noisy image, passing for a
    ball) is followed but never together with it; one seen OTHER_CONFIRM times is."""
    lookalikes = LookAlikes(window=2.0, top_speed=2.0)
    goal = (10.0, 0.0)
    for k in range(OTHER_CONFIRM):
        assert lookalikes.near(k / 15.0, goal) is None  # k sightings so far
        lookalikes.observe(k / 15.0, [(10.0, 0.5)])
    assert lookalikes.near(OTHER_CONFIRM / 15.0, goal) == pytest.approx((10.0, 0.5))


def test_the_assignment_of_two_predictions_to_two_blobs():
    goal, twin = (10.0, 0.0), (10.0, 0.6)
    # the blobs parted as predicted: the goal's is the first, whichever the filters' order
    assert pick(goal, twin, [(10.0, 0.05), (10.0, 0.7)]) == 0
    assert pick(goal, twin, [(10.0, 0.7), (10.0, 0.05)]) == 1
    # the two assignments within CLEAR_MARGIN of each other: coast
    assert pick(goal, twin, [(10.0, 0.3), (10.0, 0.32)]) is None
    # one blob: the goal's only if clearly nearer the goal's prediction than the twin's
    assert pick(goal, twin, [(10.0, -0.1)]) == 0
    assert pick(goal, twin, [(10.0, 0.3)]) is None
    assert CLEAR_MARGIN < 0.6
    # no look-alike together with the goal: the filters' best
    assert pick(goal, None, [(10.0, 0.7), (10.0, 0.05)]) == 0


def test_coasting_among_look_alikes_is_bounded():
    together = Together(window=2.0, top_speed=2.0)
    for k in range(16):  # a twin beside the goal, both standing
        together.choose(k / 15.0, (10.0, 0.0), [(10.0, 0.0)], [False], [(10.0, 0.0), (10.0, 0.5)])
    start = 16 / 15.0
    t, coasted = start, []
    while t < start + MAX_COAST + 0.5:  # one blob between the two: coast, up to MAX_COAST
        coasted.append(together.choose(t, (10.0, 0.0), [(10.0, 0.25)], [False], [(10.0, 0.25)]))
        t += 1 / 15.0
    assert coasted[0] is None
    first = coasted.index(0)
    assert first / 15.0 == pytest.approx(MAX_COAST, abs=1 / 15.0)
    assert all(c is None for c in coasted[:first])


# -- the tracker ------------------------------------------------------------------------

EXTREME_NOISE = "noise/noise=extreme/seed=3"  # coasted from 2.5 s without OTHER_CONFIRM


def _pass_frames(result):
    pillar = result.scenario.obstacles[0]
    where = (pillar.x, pillar.y, pillar.radius)
    return passing_frames(result.trajectory, result.frames, where, result.scenario.goal.radius)


@pytest.mark.parametrize("association", [True, False])
def test_a_ball_passing_in_front_of_a_same_hue_pillar_keeps_its_detection(world, association):
    scenario = load_scenario(
        "vision/lookalike_pass", {"world.duration": 11.0, "perception.association": association}
    )
    result = run_scenario(scenario, world)
    passing, detected, los_rms = _pass_frames(result)
    assert passing >= 30  # the pass: 3 s at 15 frames/s, a few lost on the way
    if association:
        assert detected / passing >= 0.95
        assert los_rms < 0.1
    else:  # the merged blob fails the ball's shape: every frame of the pass is coasted
        assert detected / passing < 0.5


@pytest.mark.parametrize("twins", [True, False])
def test_a_twin_crossing_in_front_of_the_goal(world, twins):
    scenario = load_scenario(
        "vision/twin_cross", {"world.duration": 16.0, "perception.twins": twins}
    )
    result = run_scenario(scenario, world)
    m = result.metrics
    if twins:  # followed through the crossing (5.5-6.5 s): caught, never on the twin
        assert m["captured"] and m["collisions"] == 0 and m["min_clearance"] > 0.0
        assert m["wrong_target_fraction"] == 0.0 and m["false_detections"] == 0
        assert m["los_rmse_in_view_deg"] <= 0.5  # as every vision scenario's
        assert m["detection_rate"] >= 0.95  # coasted, by design, while goal and twin are one
    else:  # association alone takes the twin as the two part, and runs into it
        assert not m["captured"]
        assert m["wrong_target_fraction"] > 0.5 and m["collisions"] > 0


@pytest.mark.parametrize("twins", [True, False])
def test_under_extreme_image_noise_no_noise_blob_is_a_look_alike(world, twins):
    """The perception suite's extreme noise (some 200 blobs of the goal's hue a frame): with
    perception.twins, none of them is taken for a twin beside the goal (the filters would
    coast, and lose it) nor chosen over the goal's own blob."""
    episode = next(e for e in load_suite("perception").episodes if e.id == EXTREME_NOISE)
    overrides = {**episode.overrides, "world.duration": 4.0, "perception.twins": twins}
    m = run_scenario(load_scenario(episode.base, overrides, seed=episode.seed), world).metrics
    assert m["detection_rate"] >= 0.95
    assert m["false_detections"] == 0
