"""``world.decoys``: moving look-alikes of the goal, drawn from the seed, solid, and shown in
every output that shows the goal."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pbtrack.config.load import parse_override
from pbtrack.env.episode import Episode
from pbtrack.env.placement import scenario_decoys, scenario_obstacles
from pbtrack.env.types import Command
from pbtrack.errors import ScenarioError
from pbtrack.output.topview import DECOY, HEADER, TopDown
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world.bullet import pb
from pbtrack.world.distractors import segment_distance

LINE = {"count": 3, "x": [4.0, 12.0], "y": [2.0, 10.0], "motion": {"type": "line", "speed": 0.4}}
SHORT = {"world.duration": 2.0, "camera.width": 160, "camera.height": 120}


def _scenario(decoys=LINE, seed=5, **more):
    return load_scenario("chase_vision", {**SHORT, "world.decoys": decoys, **more}, seed=seed)


def test_a_decoy_follows_its_line_exactly_in_the_world(world):
    scenario = _scenario()
    episode = Episode(scenario, world)
    episode.reset()
    decoys = episode.decoys
    starts = [d.state(0.0) for d in decoys]
    for _ in range(30):  # half a second
        episode.step(Command(0.0, 0.0, 0.0))
    t = episode.tick * episode.dt
    for decoy, start, body in zip(decoys, starts, world.decoy_ids, strict=True):
        heading = start.heading
        expected = (start.x + 0.4 * t * math.cos(heading), start.y + 0.4 * t * math.sin(heading))
        now = episode.truth().decoys[decoys.index(decoy)]
        assert (now.x, now.y) == pytest.approx(expected, abs=1e-12)
        position, _ = pb.getBasePositionAndOrientation(body, physicsClientId=world.client)
        assert position == pytest.approx((*expected, scenario.goal.radius), abs=1e-9)


def test_decoys_are_drawn_from_the_seed_clear_of_the_start_segment():
    def starts(seed, decoys=LINE):
        scenario = _scenario(decoys, seed)
        drawn = scenario_decoys(scenario, scenario_obstacles(scenario))
        return [(d.state(0.0).x, d.state(0.0).y, d.state(0.0).heading) for d in drawn]

    assert starts(5) == starts(5)
    assert starts(5) != starts(6)
    headings = [h for _, _, h in starts(5)]
    assert len(set(headings)) == 3  # drawn for each (none written)
    assert starts(5, {**LINE, "count": 4})[:3] == starts(5)  # one more leaves the others be
    written = {**LINE, "motion": {"type": "line", "speed": 0.4, "heading": 1.0}}
    assert {h for _, _, h in starts(5, written)} == {1.0}
    scenario = _scenario()
    robot, goal = (scenario.robot.x, scenario.robot.y), (scenario.goal.x, scenario.goal.y)
    for x, y, _ in starts(5):
        assert 4.0 <= x <= 12.0 and 2.0 <= y <= 10.0
        assert segment_distance((x, y), robot, goal) >= 2.0 + scenario.goal.radius


def test_decoys_random_manoeuvres_are_each_their_own():
    decoys = {"count": 2, "x": [4.0, 12.0], "y": [2.0, 10.0]}  # random motion by default
    scenario = _scenario(decoys)
    a, b = scenario_decoys(scenario, ())
    turns = [
        [d.state(t).heading - d.state(0.0).heading for t in np.arange(0.0, 20.0, 1.0)]
        for d in (a, b)
    ]
    assert turns[0] != turns[1]
    assert all(d.state(7.0).speed == pytest.approx(0.5) for d in (a, b))


def test_a_decoy_is_solid_its_contact_counted():
    scenario = _scenario(
        {"count": 1, "x": [3.0, 3.0], "y": [-2.0, -2.0], "motion": {"type": "stationary"}},
        **{"robot.actuation": "kinematic", "robot.yaw": -math.pi / 2, "world.duration": 5.0},
    )
    episode = Episode(scenario, None)
    try:
        episode.reset()
        # drive from (0, 0) straight to the decoy at (3, -2): it is in the way
        heading = math.atan2(-2.0, 3.0)
        command = Command(1.0, 0.0, 0.0)
        episode.base.reset(0.0, 0.0, heading, 1.0)
        while not episode.done and episode.collisions == 0:
            episode.step(command)
        assert episode.collisions == 1
        assert episode.truth().min_clearance <= 0.0
    finally:
        episode.close()


def test_a_decoy_that_cannot_be_placed_is_one_line():
    with pytest.raises(ScenarioError, match=r"world\.decoys.*could not place 3 decoys"):
        scenario = _scenario({**LINE, "x": [0.0, 0.0], "y": [0.0, 0.0]})
        scenario_decoys(scenario, ())


@pytest.mark.parametrize(
    ("value", "problem"),
    [
        ("{count: 0, x: [0, 1], y: [0, 1]}", "count"),
        ("{count: 1, x: [0, 1], y: [0, 1], motion: {type: fly}}", "motion"),
        ("{count: 1, x: [0, 1], y: [0, 1], color: blue}", "color"),
        ("{count: 1, x: [1, 0], y: [0, 1]}", "x"),
    ],
)
def test_a_wrong_decoy_key_is_named(value, problem):
    key, parsed = parse_override(f"world.decoys={value}")
    with pytest.raises(ScenarioError) as caught:
        load_scenario("chase_vision", {key: parsed})
    assert f"world.decoys.{problem}" in str(caught.value)


@pytest.fixture(scope="module")
def decoy_run(world, tmp_path_factory):
    """A short run with two decoys in view, with its dataset written."""
    from pbtrack.output.dataset import Coco, DatasetLog

    root = tmp_path_factory.mktemp("decoys")
    coco = Coco("decoys")
    scenario = _scenario(
        {"count": 2, "x": [6.0, 10.0], "y": [2.0, 6.0], "motion": {"type": "line", "speed": 0.3}},
        **{"world.duration": 1.0},
    )
    logs = [lambda episode: DatasetLog(root, "run", coco, episode)]
    result = run_scenario(scenario, world, logs=logs)
    return scenario, result, coco


def test_decoys_are_in_the_trajectory_and_the_coco_export(decoy_run):
    _, result, coco = decoy_run
    trajectory = result.trajectory
    assert {"decoy0_x", "decoy0_y", "decoy1_x", "decoy1_y"} <= set(trajectory)
    names = {c["id"]: c["name"] for c in coco.data["categories"]}
    assert names == {1: "goal", 2: "decoy"}
    per_image: dict[int, int] = {}
    for a in coco.data["annotations"]:
        if a["category_id"] == 2:
            per_image[a["image_id"]] = per_image.get(a["image_id"], 0) + 1
            assert a["area"] > 0 and "centre" not in a
    assert per_image and max(per_image.values()) == 2  # both in view, each its own box
    json.dumps(coco.data)  # serialisable


def test_decoys_are_drawn_in_the_top_view(decoy_run):
    scenario, result, _ = decoy_run
    trajectory = result.trajectory
    top = TopDown(scenario)
    from pbtrack.actuation.base import BaseState
    from pbtrack.goal.motion import GoalState

    state = BaseState(0.0, 0.0, 0.0, 0.0, 0.0)
    goal = GoalState(float(trajectory["goal_x"][-1]), float(trajectory["goal_y"][-1]), 0.0, 0.0)
    decoys = [
        GoalState(float(trajectory[f"decoy{k}_x"][-1]), float(trajectory[f"decoy{k}_y"][-1]), 0, 0)
        for k in range(2)
    ]
    top.record(state, goal, "navigate", decoys)
    image = top.draw(state, goal, 0.0, None, 1.0, "navigate")
    ringed = np.all(image == np.array(DECOY, np.uint8), axis=2)
    rows, cols = np.nonzero(ringed)
    radius = scenario.goal.radius * top.scale + 4  # the ring, outside the ball
    for d in decoys:
        u, v = top.to_pixels(np.array([d.x, d.y]))[0]
        near = np.hypot(cols - u, rows - (v + HEADER)) <= radius
        assert near.sum() >= 10  # a ring around each decoy


def test_decoys_are_in_the_mcap_log(world, tmp_path):
    pytest.importorskip("foxglove", reason="the mcap extra is not installed")
    reader = pytest.importorskip("mcap.reader", reason="the mcap reader is not installed")
    decoder = pytest.importorskip("mcap_protobuf.decoder", reason="mcap-protobuf-support missing")
    from pbtrack.output.mcap_log import McapLog

    path = tmp_path / "run.mcap"
    scenario = _scenario(**{"world.duration": 0.5})
    result = run_scenario(scenario, world, logs=[lambda episode: McapLog(path, episode)])
    with open(path, "rb") as f:
        messages = reader.make_reader(f, decoder_factories=[decoder.DecoderFactory()])
        tf = [d for _, c, _, d in messages.iter_decoded_messages(topics=["/tf"])]
    assert len(tf) == len(result.trajectory["t"])
    for i, decoded in enumerate(tf):
        frames = {t.child_frame_id: t.translation for t in decoded.transforms}
        for k in range(3):
            where = frames[f"decoy{k}"]
            assert where.x == pytest.approx(result.trajectory[f"decoy{k}_x"][i], abs=1e-9)
            assert where.y == pytest.approx(result.trajectory[f"decoy{k}_y"][i], abs=1e-9)


def test_decoys_around_the_goal_start_beside_it():
    decoys = {"count": 2, "around": "goal", "x": [-2.0, 2.0], "y": [-2.0, 2.0], "keep_clear": 0.5}
    scenario = _scenario(decoys)
    goal = scenario.goal
    for d in scenario_decoys(scenario, ()):
        start = d.state(0.0)
        assert abs(start.x - goal.x) <= 2.0 and abs(start.y - goal.y) <= 2.0
        assert math.hypot(start.x - goal.x, start.y - goal.y) >= 0.5 + goal.radius
