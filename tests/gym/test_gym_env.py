"""pbtrack/Track-v0: Gymnasium's checker, spaces, seeding, the end of an episode, the rewards,
and PN through the environment against ``pbtrack run``."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="the gym extra is not installed")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import pbtrack  # noqa: E402
from pbtrack.errors import ScenarioError  # noqa: E402
from pbtrack.gym import ENV_ID, RandomPolicy, TrackEnv, TrackerPolicy  # noqa: E402
from pbtrack.gym.rewards import (  # noqa: E402
    CAPTURE_BONUS,
    COLLISION,
    TIME,
    StepOutcome,
    capture_reward,
    capture_terms,
    follow_reward,
    follow_terms,
)
from pbtrack.output.topview import TopDown  # noqa: E402
from pbtrack.sim.runner import run_scenario  # noqa: E402

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

NEAR = {
    "goal.x": 4.0,
    "goal.y": 2.0,
    "goal.motion.speed": 0.25,
    "camera.width": 160,
    "camera.height": 120,
}
"""chase_vision with the goal 4.5 m away: caught in about 5 s."""
SMALL = {"camera.width": 64, "camera.height": 48}


def make_env(*args, **kwargs):
    """An environment of the scenario's own start (the geometry a test sets up)."""
    kwargs.setdefault("starts", "scenario")
    return TrackEnv(*args, **kwargs)


def _episode(env, policy, seed=0, limit=100_000):
    """Run one episode; the last step's (observation, reward, terminated, truncated, info),
    the steps and the sum of the rewards."""
    observation, info = env.reset(seed=seed)
    total, steps = 0.0, 0
    while steps < limit:
        observation, reward, terminated, truncated, info = env.step(policy(observation, info))
        total += reward
        steps += 1
        if terminated or truncated:
            break
    return (observation, reward, terminated, truncated, info), steps, total


# -- Gymnasium's own checks ---------------------------------------------------------------
CHECKED = [
    ("chase_vision", None),
    ("chase_vision", ("image", "state")),
    ("chase_vision", ("image", "depth", "state")),
    ("clutter_random", ("image", "state")),
    ("clutter_random", ("image", "depth", "lidar", "state", "estimate")),
    ("paper/ex1_stationary", None),
]


@pytest.mark.parametrize(("name", "observations"), CHECKED)
def test_check_env_passes_with_no_warning(name, observations):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(ENV_ID, scenario=name, observations=observations)
        check_env(env.unwrapped)
        env.close()
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize(("name", "observations"), CHECKED[1:5])
def test_stable_baselines3_check_env_passes_with_no_warning(name, observations):
    sb3_checker = pytest.importorskip(
        "stable_baselines3.common.env_checker", reason="the rl extra is not installed"
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(
            ENV_ID, scenario=name, observations=observations, overrides={"world.duration": 2.0}
        )
        sb3_checker.check_env(env.unwrapped)
        env.close()
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize(
    "imports",
    [
        "import pbtrack, sys; assert 'gymnasium' not in sys.modules; import gymnasium as gym",
        "import gymnasium as gym, pbtrack",
    ],
    ids=["pbtrack first, without importing gymnasium", "gymnasium first"],
)
def test_import_pbtrack_registers_the_environment(imports):
    code = (
        f"{imports}\n"
        "env = gym.make('pbtrack/Track-v0', scenario='paper/ex1_stationary')\n"
        "print(sorted(env.observation_space.spaces))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=False, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "['estimate', 'state']"


# -- spaces -------------------------------------------------------------------------------
def test_the_spaces_follow_the_scenario():
    vision = TrackEnv("chase_vision", SMALL)
    assert set(vision.observation_space.spaces) == {"image", "state"}  # no depth unless asked
    assert vision.observation_space["image"].shape == (48, 64, 3)
    assert vision.action_space.shape == (2,)
    assert np.all(vision.action_space.low == -1) and np.all(vision.action_space.high == 1)
    for depth, dtype, high in (
        ("dm", np.uint8, 255),
        ("mm", np.uint16, 65535),
        ("m", np.float32, 60),
    ):
        rgbd = TrackEnv("chase_vision", SMALL, observations=("depth", "state"), depth=depth)
        space = rgbd.observation_space["depth"]
        assert space.shape == (48, 64, 1) and space.dtype == dtype and space.high.max() == high
        assert "image" not in rgbd.observation_space.spaces
    oracle = TrackEnv("paper/ex1_stationary")
    assert set(oracle.observation_space.spaces) == {"state", "estimate"}
    clutter = TrackEnv("clutter_random", SMALL)
    assert set(clutter.observation_space.spaces) == {"image", "lidar", "state"}
    assert clutter.observation_space["lidar"].shape == (360,)
    assert clutter.observation_space["lidar"].high.max() == 1.0  # normalized: range / 8 m
    raw = TrackEnv("clutter_random", SMALL, normalize=False)
    assert raw.observation_space["lidar"].high.max() == pytest.approx(8.0)
    assert raw.observation_space["state"].high[0] == pytest.approx(2 * raw.scenario.robot.max_speed)
    assert np.all(clutter.observation_space["state"].high == 1.0)
    mono = TrackEnv(
        "chase_vision",
        {**SMALL, "perception.range": "size"},
        observations=("image", "state", "estimate"),
    )
    assert set(mono.observation_space.spaces) == {"image", "state", "estimate"}
    blind = TrackEnv("chase_vision", SMALL, observations=("state", "estimate"))
    assert set(blind.observation_space.spaces) == {"state", "estimate"}
    assert not blind._has_image  # the camera renders only the tracker's window
    pan_only = TrackEnv("chase_vision", {**SMALL, "camera.tilt_rate": 0.0}, control_head=True)
    assert pan_only.action_space.shape == (3,)
    tilting = TrackEnv("chase_vision", SMALL, control_head=True)  # the tilt head by default
    assert tilting.action_space.shape == (4,)
    pillar = [{"type": "cylinder", "x": 3.0, "y": 3.0, "radius": 0.5, "height": 1.0}]
    oracle_obstacles = TrackEnv(  # its own lidar
        "paper/ex3_obstacle_los", {"obstacles": pillar}, normalize=False, starts="scenario"
    )
    observation, _ = oracle_obstacles.reset(seed=0)
    origin = oracle_obstacles._own_lidar.scan().origin
    # the ray nearest the pillar's centre hits its surface, radius short of the centre
    assert observation["lidar"].min() == pytest.approx(
        math.dist(origin, (3.0, 3.0)) - 0.5, abs=0.05
    )
    for env in (vision, oracle, clutter, raw, mono, blind, pan_only, tilting, oracle_obstacles):
        env.close()


def test_the_observation_keys_are_checked():
    for wrong, match in (
        (("image", "sonar"), "distinct keys"),
        (("state", "state"), "distinct keys"),
        ((), "distinct keys"),
        ("image", "a sequence of keys"),
    ):
        with pytest.raises(ValueError, match=match):
            TrackEnv("chase_vision", SMALL, observations=wrong)
    with pytest.raises(ValueError, match="'image' needs a camera"):
        TrackEnv("paper/ex1_stationary", observations=("image", "state"))
    with pytest.raises(ValueError, match="'lidar' needs obstacles"):
        TrackEnv("chase_vision", SMALL, observations=("lidar", "state"))
    with pytest.raises(ValueError, match="depth must be one of"):
        TrackEnv("chase_vision", SMALL, depth="cm")


def test_normalized_observations_are_the_raw_ones_scaled():
    pillar = [{"type": "cylinder", "x": 0.0, "y": 4.0, "radius": 0.5}]
    overrides = {**SMALL, "world.duration": 1.5, "goal.x": 5.0, "goal.y": 2.0, "obstacles": pillar}
    keys = ("image", "depth", "lidar", "state", "estimate")
    envs = [
        TrackEnv("chase_vision", overrides, observations=keys, normalize=n, depth=d)
        for n, d in ((True, "dm"), (False, "m"), (False, "mm"))
    ]
    steps = [env.reset(seed=5)[0] for env in envs]
    robot = envs[0].scenario.robot
    state_scale = np.array([2 * robot.max_speed, 2 * robot.max_yaw_rate, math.pi, math.pi / 2])
    estimate_scale = np.array([math.pi, robot.max_yaw_rate, 25.5, 1.0])
    seen = 0
    for _ in range(80):
        for env, observation in zip(envs, steps, strict=True):
            assert env.observation_space.contains(observation)
        norm, raw, mm = steps
        assert np.array_equal(norm["image"], raw["image"])
        np.testing.assert_allclose(norm["state"], raw["state"] / state_scale, rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(norm["lidar"], raw["lidar"] / 8.0, rtol=1e-6)
        expected = np.clip(raw["estimate"] / estimate_scale, [-1, -1, 0, 0], 1)
        np.testing.assert_allclose(norm["estimate"], expected, rtol=1e-5, atol=1e-7)
        metres = raw["depth"]
        assert np.array_equal(norm["depth"], np.rint(np.minimum(metres * 10, 255)).astype(np.uint8))
        assert np.array_equal(mm["depth"], np.rint(metres * 1000).astype(np.uint16))
        seen += int(raw["estimate"][3])
        action = envs[1]._tracker_action  # the same command in all three
        steps = [env.step(action)[0] for env in envs]
    assert seen > 10  # the goal was detected: the estimate's scaling was checked on values
    for env in envs:
        env.close()


def test_every_observation_lies_in_its_space_and_is_what_the_sensors_gave():
    env = TrackEnv("clutter_random", {**SMALL, "world.duration": 2.0}, normalize=False)
    observation, info = env.reset(seed=0)
    space = env.observation_space
    policy = TrackerPolicy()
    seen_image = False
    while True:
        assert space.contains(observation), {k: (v.min(), v.max()) for k, v in observation.items()}
        seen_image |= bool(observation["image"].any())
        tracker = env._tracker
        scan = tracker.obstacles.last_scan
        if scan is not None:  # the lidar key is the last scan's ranges
            assert np.array_equal(observation["lidar"], scan.ranges.astype(np.float32))
        odometry = env._observation.odometry
        assert observation["state"][0] == np.float32(odometry.speed)
        assert observation["state"][1] == np.float32(odometry.yaw_rate)
        observation, _, terminated, truncated, info = env.step(policy(observation, info))
        if terminated or truncated:
            break
    assert seen_image
    assert truncated and info["end_reason"] == "timeout"
    env.close()


# -- seeding and determinism ----------------------------------------------------------------
def test_a_seeded_reset_repeats_the_episode_bit_for_bit():
    env = TrackEnv("chase_vision", {**SMALL, "world.duration": 3.0})
    runs = []
    for seed in (7, 7, 8):
        observation, info = env.reset(seed=seed)
        policy = RandomPolicy(env.action_space, seed=1)
        frames = [observation]
        while True:
            observation, _, terminated, truncated, info = env.step(policy(observation, info))
            frames.append(observation)
            if terminated or truncated:
                break
        runs.append((frames, env.result.trajectory))
    (a, ta), (b, tb), (_, tc) = runs
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        for key in x:
            assert np.array_equal(x[key], y[key]), key
    for key in ("robot_x", "robot_y", "goal_x", "goal_y", "los_est"):
        assert np.array_equal(ta[key], tb[key], equal_nan=True), key
    assert not np.array_equal(ta["goal_x"], tc["goal_x"])  # another seed, another goal path
    env.close()


def _start(scenario):
    return (scenario.robot.yaw, scenario.goal.x, scenario.goal.y, scenario.goal.motion.heading)


def test_a_seeded_reset_draws_its_start_within_the_ranges_and_repeats_it():
    env = TrackEnv("chase_vision", SMALL)
    own = pbtrack.load_scenario("chase_vision", SMALL)
    starts = {}
    for seed in (0, 1, 2, 3, 0):
        first, _ = env.reset(seed=seed)
        scenario = env.unwrapped.scenario
        yaw, x, y, heading = _start(scenario)
        assert abs(yaw - own.robot.yaw) <= 0.5 and abs(heading - own.goal.motion.heading) <= 0.5
        assert abs(x - own.goal.x) <= 2.0 and abs(y - own.goal.y) <= 2.0
        # the draw is pbtrack run --vary-start's, and a suite's per_seed of these ranges
        same = {**SMALL, "camera.render_window": False}  # what the env detects in: its image
        assert scenario == pbtrack.load_scenario("chase_vision", same, seed=seed, vary_start=True)
        if seed in starts:
            assert _start(scenario) == starts[seed][0]
            for key in first:
                assert np.array_equal(first[key], starts[seed][1][key]), key
        starts[seed] = (_start(scenario), first)
    assert len({start for start, _ in starts.values()}) == 4
    # ranges the scenario declares, or the caller gives
    declared = {**SMALL, "per_seed": {"goal.x": {"uniform": [5.0, 6.0]}}}
    env.close()
    env = TrackEnv("chase_vision", declared)
    env.reset(seed=4)
    assert 5.0 <= env.scenario.goal.x <= 6.0 and env.scenario.goal.y == own.goal.y
    env.close()
    env = TrackEnv("chase_vision", SMALL, starts={"goal.y": {"choice": [1.0, 2.0]}})
    env.reset(seed=4)
    assert env.scenario.goal.y in (1.0, 2.0) and env.scenario.goal.x == own.goal.x
    # an episode's own overrides, after the draw; not what makes the spaces
    env.reset(seed=4, options={"overrides": {"goal.y": 7.5}})
    assert env.scenario.goal.y == 7.5
    with pytest.raises(ValueError, match=re.escape("may not change world.duration")):
        env.reset(seed=4, options={"overrides": {"world.duration": 5.0}})
    with pytest.raises(ValueError, match="only 'overrides'"):
        env.reset(seed=4, options={"goal.x": 1.0})
    with pytest.raises(ValueError, match=re.escape("starts['goal.x']")):
        TrackEnv("chase_vision", SMALL, starts={"goal.x": {"uniform": [2.0, 1.0]}})
    env.close()
    kept = TrackEnv("chase_vision", SMALL, starts="scenario")
    kept.reset(seed=9)
    assert _start(kept.scenario) == _start(own) and kept.scenario.seed == 9
    kept.close()


NEAR_VIEW = {"camera.width": 160, "camera.height": 120}
"""Images in which the goal, 14 to 18 m away, covers a few pixels that move with its range."""
CLOSE = {"goal.x": 4.0, "goal.y": 2.0}
"""The goal in view from the start (the drawn heading moves it in the image)."""


def test_unseeded_resets_and_vector_workers_differ():
    """The goal's start drawn (± 2 m), seen from 14 to 18 m: its image differs with its
    range, whichever seeds the operating system gives."""
    seen = {**NEAR_VIEW, "world.duration": 1.0}
    firsts = []
    for _ in range(2):
        env = TrackEnv("chase_vision", seen)
        observation, info = env.reset()
        firsts.append((env.scenario.seed, info["range"], observation["image"]))
        env.close()
    (seed_a, range_a, image_a), (seed_b, range_b, image_b) = firsts
    assert seed_a != seed_b and range_a != range_b
    assert not np.array_equal(image_a, image_b)
    envs = gym.make_vec(
        ENV_ID, num_envs=2, vectorization_mode="sync", scenario="chase_vision", overrides=seen
    )
    observation, info = envs.reset()  # no seed: each worker its own
    assert info["range"][0] != info["range"][1]
    assert not np.array_equal(observation["image"][0], observation["image"][1])
    envs.close()


def test_the_spec_holds_the_horizon_and_a_truncation_keeps_the_metrics():
    env = gym.make(ENV_ID, scenario="paper/ex1_stationary", overrides={"world.duration": 0.5})
    assert env.spec.max_episode_steps == 31 == env.unwrapped.max_episode_steps  # ticks 0 … 30
    assert gym.make(ENV_ID, scenario="chase_vision").spec.max_episode_steps == 7201
    limited = gym.wrappers.TimeLimit(env, env.spec.max_episode_steps)
    (_, _, terminated, truncated, info), steps, _ = _episode(limited, lambda o, i: np.zeros(2))
    assert truncated and not terminated and steps == 31
    assert info["end_reason"] == "timeout" and info["metrics"]["end_reason"] == "timeout"
    env.close()
    split = gym.make("pbtrack/Track-Occluded-v0", overrides=SMALL)
    assert split.spec.max_episode_steps == 3601  # the benchmark's 60 s
    split.close()


def test_a_split_is_the_benchmarks_episode_of_the_seed():
    from pbtrack.eval.suite import load_suite

    suite = load_suite("benchmark")
    for split, env_id in (
        ("ambiguous", "pbtrack/Track-Ambiguous-v0"),
        ("distracted", "pbtrack/Track-Distracted-v0"),
    ):
        env = gym.make(env_id)
        for seed in (1000, 1003):
            env.reset(seed=seed)
            (episode,) = [
                e for e in suite.episodes if e.id == f"{split}/tracker=default/seed={seed}"
            ]
            overrides = {**episode.overrides, "camera.render_window": False}  # its image
            expected = pbtrack.load_scenario(episode.base, overrides, seed=seed)
            assert env.unwrapped.scenario == expected
        env.close()


def test_copies_and_pickles_are_made_again_or_refused_at_once():
    import copy
    import pickle

    env = TrackEnv("chase_vision", SMALL, observations=("state", "estimate"))
    fresh = pickle.loads(pickle.dumps(env))  # before a reset: made again from its arguments
    twin = copy.deepcopy(env)
    for made in (fresh, twin):
        assert made.observation_space == env.observation_space and made.world is None
        a, _ = made.reset(seed=2)
        b, _ = TrackEnv("chase_vision", SMALL, observations=("state", "estimate")).reset(seed=2)
        assert all(np.array_equal(a[k], b[k]) for k in a)
        made.close()
    env.reset(seed=0)
    for copier in (copy.deepcopy, pickle.dumps, copy.copy):
        with pytest.raises(TypeError, match="cannot be copied or pickled once reset"):
            copier(gym.wrappers.TimeLimit(env, 10) if copier is copy.deepcopy else env)
    env.close()


def test_metadata_and_an_unclosed_environment():
    assert TrackEnv.metadata["render_fps"] == 60  # the default world.control_hz
    env = TrackEnv("paper/ex1_stationary", {"world.control_hz": 30, "lidar.rate_hz": 10})
    assert env.metadata["render_fps"] == 30 and env.dt == 1 / 30
    env.reset(seed=0)
    assert env.world._folder is None  # the model files are gone once the world is built
    code = (
        "import gc, warnings\n"
        "warnings.simplefilter('error', ResourceWarning)\n"
        "from pbtrack.gym import TrackEnv\n"
        "env = TrackEnv('clutter_random', {'world.ground.texture': 'checker'})\n"
        "env.reset(seed=0)\n"
        "del env; gc.collect(); print('collected')\n"
    )
    out = subprocess.run(
        [sys.executable, "-X", "dev", "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "collected" and "ResourceWarning" not in out.stderr
    env.close()


def test_an_observed_image_is_rendered_once_a_frame(monkeypatch):
    from pbtrack.world.bullet import pb

    renders = []
    render = pb.getCameraImage

    def counted(*args, **kwargs):
        renders.append(args[:2])
        return render(*args, **kwargs)

    monkeypatch.setattr(pb, "getCameraImage", counted)
    for observations, window in ((("image", "state"), False), (("state", "estimate"), True)):
        env = TrackEnv(
            "chase_vision", {**SMALL, **CLOSE, "world.duration": 2.0}, observations=observations
        )
        assert env.scenario.camera.render_window is window  # the tracker detects in the image
        renders.clear()
        _episode(env, TrackerPolicy())
        frames = len(env.result.frames["t"])
        assert env.result.frames["detected"].sum() > 20  # it tracked the goal
        if window:  # windows while tracking, the whole image now and then
            assert len(renders) >= frames and any(size != (64, 48) for size in renders)
        else:
            assert renders == [(64, 48)] * frames
        env.close()
    kept = TrackEnv("chase_vision", {**SMALL, "camera.render_window": True})  # asked for
    assert kept.scenario.camera.render_window
    kept.close()
    as_set = TrackEnv("chase_vision", ["camera.width=64", "camera.height=48"])  # --set's form
    assert not as_set.scenario.camera.render_window
    as_set.reset(seed=1, options={"overrides": {"goal.y": 7.5, "goal.motion.speed": 0.25}})
    assert as_set.scenario.goal.y == 7.5 and as_set.scenario.goal.motion.speed == 0.25
    as_set.close()


# -- PN through the environment is pbtrack run ---------------------------------------------
@pytest.mark.parametrize(
    ("name", "overrides", "kwargs"),
    [
        ("chase_vision", NEAR, {}),
        (
            "chase_vision",
            {**NEAR, "robot.odometry_noise": {"speed": 0.02}},
            {"observations": ("state", "estimate")},
        ),
        ("paper/ex1_stationary", {}, {}),
        (
            "clutter_random",
            {
                "goal.x": 9.0,
                "goal.y": 7.0,
                "obstacle_field.x": [2.0, 12.0],
                "obstacle_field.y": [-4.0, 10.0],
                "obstacle_field.count": 5,
                "camera.width": 160,
                "camera.height": 120,
            },
            {"end_on_collision": False, "observations": ("lidar", "state", "estimate")},
        ),
    ],
)
def test_the_tracker_through_the_env_is_pbtrack_run_bit_for_bit(name, overrides, kwargs, world):
    # pbtrack run --vary-start --seed 5: the start the environment draws from seed 5; with
    # the image observed, the tracker detects in it (camera.render_window false)
    ran = dict(overrides)
    if "observations" not in kwargs and name != "paper/ex1_stationary":
        ran["camera.render_window"] = False
    scenario = pbtrack.load_scenario(name, ran, seed=5, vary_start=True)
    expected = run_scenario(scenario, world)
    env = gym.make(ENV_ID, scenario=name, overrides=overrides, **kwargs)
    (_, _, terminated, _, info), steps, _ = _episode(env, TrackerPolicy(), seed=5)
    got = env.unwrapped.result
    env.close()
    assert expected.metrics["captured"], "the case must end in a capture"
    assert info["end_reason"] == expected.metrics["end_reason"] == "captured" and terminated
    assert info["metrics"]["capture_time"] == expected.metrics["capture_time"]
    assert steps == len(expected.trajectory["t"])
    for key, column in expected.trajectory.items():
        assert np.array_equal(column, got.trajectory[key], equal_nan=column.dtype.kind == "f"), key
    if expected.frames is not None:
        for key, column in expected.frames.items():
            assert np.array_equal(column, got.frames[key], equal_nan=column.dtype.kind == "f"), key


# -- how an episode ends ----------------------------------------------------------------------
def test_a_capture_terminates_with_its_bonus():
    env = make_env("paper/ex1_stationary", {"goal.x": 3.0, "goal.y": 1.0})
    (_, reward, terminated, truncated, info), _, _ = _episode(env, TrackerPolicy())
    assert terminated and not truncated and info["end_reason"] == "captured"
    assert info["range"] <= env.scenario.world.capture_radius
    # the step that ends the episode moves nothing: only the bonus is paid
    assert info["reward_terms"] == {
        "closing": 0.0,
        "time": -0.0,
        "capture": CAPTURE_BONUS,
        "collision": -0.0,
    }
    assert reward == CAPTURE_BONUS
    env.close()


def test_the_scenario_duration_truncates():
    env = make_env("paper/ex1_stationary", {"world.duration": 0.5})
    (_, _, terminated, truncated, info), steps, _ = _episode(env, lambda o, i: np.zeros(2))
    assert truncated and not terminated and info["end_reason"] == "timeout"
    assert steps == 0.5 * env.scenario.world.control_hz + 1  # ticks 0 … 30, the last one ends
    env.close()


def test_escaping_the_goal_terminates():
    env = make_env(
        "paper/ex1_stationary",
        {"world.escape_range": 6.0, "goal.x": 5.0, "goal.y": 0.0, "robot.yaw": 0.0},
    )
    backwards = np.array([-1.0, 0.0], np.float32)
    (_, _, terminated, _, info), _, _ = _episode(env, lambda o, i: backwards)
    assert terminated and info["end_reason"] == "escaped" and info["range"] > 6.0
    env.close()


COLLIDE = {
    "goal.x": 8.0,
    "goal.y": 0.0,
    "robot.yaw": 0.0,
    "obstacles": [{"type": "cylinder", "x": 3.0, "y": 0.0, "radius": 0.4}],
}


def test_a_collision_terminates_and_is_paid_for():
    env = make_env("paper/ex1_stationary", COLLIDE)
    ahead = np.array([1.0, 0.0], np.float32)
    (_, _, terminated, _, info), _, _ = _episode(env, lambda o, i: ahead)
    assert terminated and info["end_reason"] == "collision" and info["collisions"] == 1
    assert info["reward_terms"]["collision"] == -COLLISION
    assert info["metrics"]["end_reason"] == "collision" and not info["metrics"]["captured"]
    # driven straight at 1 m/s from 0 until the footprint meets the cylinder's surface
    t = info["t"]
    assert 1.6 < t < 2.7
    env.close()
    kept = make_env(
        "paper/ex1_stationary", {**COLLIDE, "world.duration": 4.0}, end_on_collision=False
    )
    (_, _, _, truncated, info), _, _ = _episode(kept, lambda o, i: ahead)
    assert truncated and info["collisions"] >= 1
    kept.close()


def test_a_goal_never_seen_is_lost():
    overrides = {
        **SMALL,
        "camera.far": 2.0,
        "perception.lost_after": 0.5,
        "perception.search_after": 0.2,
    }
    env = make_env("chase_vision", overrides)
    (_, _, terminated, _, info), _, _ = _episode(env, lambda o, i: np.zeros(2, np.float32))
    assert terminated and info["end_reason"] == "lost"
    assert info["t"] == pytest.approx(0.5 + 1 / 60, abs=1e-9)  # the first tick past lost_after
    env.close()


def test_a_finished_or_unstarted_episode_refuses_a_step():
    env = make_env("paper/ex1_stationary", {"world.duration": 0.1})
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2))
    _episode(env, lambda o, i: np.zeros(2))
    with pytest.raises(RuntimeError, match="over"):
        env.step(np.zeros(2))
    env.close()
    env.close()  # twice is fine


def test_bad_arguments_and_actions_are_refused_clearly():
    with pytest.raises(ValueError, match="reward must be one of"):
        make_env("paper/ex1_stationary", reward="speed")
    with pytest.raises(ValueError, match="control_head needs a camera"):
        make_env("paper/ex1_stationary", control_head=True)
    with pytest.raises(ScenarioError, match=r"guidance\.Nx"):
        make_env("paper/ex1_stationary", {"guidance.Nx": 3})
    for flag in ("normalize", "record", "end_on_collision"):
        with pytest.raises(ValueError, match=f"{flag} must be True or False"):
            make_env("paper/ex1_stationary", **{flag: "no"})
    for wrong in ("camera.width=84", 5, [1, 2]):
        with pytest.raises(ValueError, match="overrides must map dotted keys"):
            TrackEnv("paper/ex1_stationary", wrong)
    with pytest.raises(ValueError, match="is its own scenario"):
        gym.make("pbtrack/Track-Distracted-v0", scenario="chase_vision")
    seeded = make_env("paper/ex1_stationary")
    with pytest.raises(ValueError, match="may not set seed"):
        seeded.reset(seed=0, options={"overrides": {"seed": 5}})
    seeded.close()
    with pytest.raises(ValueError, match="starts must be drawn, scenario or ranges"):
        TrackEnv("paper/ex1_stationary", starts="random")
    for distance in (0, -1.0, math.inf, True, "2"):
        with pytest.raises(ValueError, match="follow_distance"):
            make_env("paper/ex1_stationary", follow_distance=distance)
    env = make_env("paper/ex1_stationary")
    env.reset()
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.0]))
    for wrong in (None, ["a", "b"], {"speed": 1}, ["0.5", "0.5"], [1j, 0]):
        with pytest.raises(ValueError, match="the action must be 2 real numbers"):
            env.step(wrong)
    for seed in (-1, 2**63, 1.5, True):
        with pytest.raises(ValueError, match="seed must be an integer"):
            env.reset(seed=seed)
    env.close()


def test_actions_beyond_the_box_are_clipped_and_overrides_may_be_strings():
    runs = []
    for action, overrides in (
        ([1.0, -1.0], {"world.duration": 1.0}),
        ([1e40, -7], ["world.duration=1.0"]),
    ):
        env = make_env("paper/ex1_stationary", overrides)
        env.reset()
        while True:
            *_, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                break
        runs.append(env.result.trajectory)
        env.close()
    for key in ("robot_x", "robot_y", "robot_yaw"):
        assert np.array_equal(runs[0][key], runs[1][key]), key


# -- the head -------------------------------------------------------------------------------
def test_the_policy_turns_the_head_at_the_pan_rate():
    env = make_env(
        "chase_vision",
        {**SMALL, "camera.initial_pan": 0.0, "camera.tilt_rate": 0.0},  # the pan alone
        control_head=True,
    )
    observation, _info = env.reset()
    rate, dt = env.scenario.camera.pan_rate, env.dt
    for _ in range(10):
        observation, *_ = env.step(np.array([0.0, 0.0, 0.5], np.float32))
    assert env._episode.pan == pytest.approx(10 * 0.5 * rate * dt, rel=1e-6)
    assert observation["state"][2] * math.pi == pytest.approx(10 * 0.5 * rate * dt, rel=1e-5)
    env.close()


# -- rewards ----------------------------------------------------------------------------------
def test_capture_reward_terms_on_constructed_steps():
    step = StepOutcome(10.0, 9.25, 0.3, 1 / 60, False, 0)
    terms = capture_terms(step)
    assert terms == {"closing": 0.75, "time": -TIME / 60, "capture": 0.0, "collision": -0.0}
    assert capture_reward(step) == pytest.approx(0.75 - TIME / 60)
    assert capture_reward(StepOutcome(5.0, 5.5, 0.0, 0.1, False, 2)) == pytest.approx(
        -0.5 - TIME * 0.1 - 2 * COLLISION
    )
    assert capture_reward(StepOutcome(0.4, 0.4, 0.0, 0.0, True, 0)) == CAPTURE_BONUS


def test_follow_reward_terms_on_constructed_steps():
    dt = 0.05
    assert follow_reward(StepOutcome(2.0, 2.0, 0.0, dt, False, 0), 2.0) == pytest.approx(dt)
    # half the distance off and the goal 45° off the heading: a quarter and a half lost
    terms = follow_terms(StepOutcome(3.0, 3.0, -math.pi / 4, dt, False, 0), 2.0)
    assert terms["distance"] == pytest.approx(-0.5 * dt)
    assert terms["centring"] == pytest.approx(-0.5 * dt)
    # far off and abeam: −1 a second, the floor
    assert follow_reward(StepOutcome(9.0, 9.0, math.pi / 2, dt, False, 0), 2.0) == pytest.approx(
        -dt
    )
    assert follow_reward(StepOutcome(9.0, 9.0, math.pi, dt, False, 1), 2.0) == pytest.approx(
        -dt - COLLISION
    )


def test_the_env_pays_the_chosen_reward_and_the_closing_term_telescopes():
    env = make_env("paper/ex1_stationary", {"world.duration": 3.0}, reward="capture")
    _observation, info = env.reset()
    start = info["range"]
    closing = 0.0
    while True:
        _, reward, terminated, truncated, info = env.step(info["tracker_action"])
        assert reward == info["rewards"]["capture"] == math.fsum(info["reward_terms"].values())
        closing += info["reward_terms"]["closing"]
        if terminated or truncated:
            break
    assert closing == pytest.approx(start - info["range"], abs=1e-9)  # Σ (ρk − ρk+1) = ρ0 − ρn
    env.close()
    follow = make_env(
        "paper/ex1_stationary", {"world.duration": 0.5}, reward="follow", follow_distance=3.0
    )
    follow.reset()
    _, reward, *_, info = follow.step(np.zeros(2, np.float32))
    expected = follow_reward(
        StepOutcome(0, info["range"], info["bearing"], follow.dt, False, 0), 3.0
    )
    assert reward == pytest.approx(expected)
    follow.close()
    own = make_env("paper/ex1_stationary", reward=lambda o: -o.range_after)
    own.reset()
    _, reward, *_, info = own.step(np.zeros(2, np.float32))
    assert reward == -info["range"] and info["reward_terms"] == {}
    own.close()


# -- render and vectors -------------------------------------------------------------------------
def test_render_gives_the_top_view_or_the_onboard_view():
    top = make_env("chase_vision", SMALL, render_mode="rgb_array")
    top.reset()
    assert top.render().shape == TopDown(top.scenario).shape == (558, 480, 3)
    onboard = make_env("chase_vision", SMALL, render_mode="rgb_array", render_view="onboard")
    onboard.reset()
    frame = onboard.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    assert make_env("chase_vision", SMALL).render() is None  # no render_mode
    for env in (top, onboard):
        env.close()


def test_the_top_view_draws_every_tick_however_seldom_it_is_rendered():
    final = []
    for every in (1, 1000):
        env = make_env("paper/ex1_stationary", {"world.duration": 4.0}, render_mode="rgb_array")
        _, info = env.reset()
        steps = 0
        while True:
            _, _, terminated, truncated, info = env.step(info["tracker_action"])
            steps += 1
            if steps % every == 0:
                env.render()
            if terminated or truncated:
                break
        final.append(env.render())
        env.close()
    assert np.array_equal(*final)


def test_async_vector_envs_step_in_parallel_processes():
    envs = gym.make_vec(
        ENV_ID,
        num_envs=2,
        vectorization_mode="async",
        scenario="chase_vision",
        overrides={**SMALL, "world.duration": 1.0},
    )
    observation, info = envs.reset(seed=0)
    assert observation["image"].shape == (2, 48, 64, 3)
    policy = TrackerPolicy()
    for _ in range(5):
        observation, reward, *_, info = envs.step(policy(observation, info))
    assert reward.shape == (2,) and info["tracker_action"].shape == (2, 2)
    assert not np.array_equal(info["range"][0], info["range"][1])  # seeds 0 and 1
    envs.close()
