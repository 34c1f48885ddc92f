"""pbtrack/Track-v0: Gymnasium's checker, spaces, seeding, the end of an episode, the rewards,
and PN through the environment against ``pbtrack run``."""

from __future__ import annotations

import math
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


def _episode(env, policy, seed=None, limit=100_000):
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
@pytest.mark.parametrize("name", ["chase_vision", "clutter_random", "paper/ex1_stationary"])
def test_check_env_passes_with_no_warning(name):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(ENV_ID, scenario=name)
        check_env(env.unwrapped)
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
    assert set(vision.observation_space.spaces) == {"image", "depth", "state"}
    assert vision.observation_space["image"].shape == (48, 64, 3)
    assert vision.observation_space["depth"].shape == (48, 64, 1)
    assert vision.action_space.shape == (2,)
    assert np.all(vision.action_space.low == -1) and np.all(vision.action_space.high == 1)
    oracle = TrackEnv("paper/ex1_stationary")
    assert set(oracle.observation_space.spaces) == {"state", "estimate"}
    clutter = TrackEnv("clutter_random", SMALL)
    assert clutter.observation_space["lidar"].shape == (360,)
    assert clutter.observation_space["lidar"].high.max() == pytest.approx(8.0)
    mono = TrackEnv("chase_vision", {**SMALL, "perception.range": "size"}, estimate=True)
    assert set(mono.observation_space.spaces) == {"image", "state", "estimate"}
    blind = TrackEnv("chase_vision", SMALL, image=False)
    assert set(blind.observation_space.spaces) == {"state", "estimate"}
    pan_only = TrackEnv("chase_vision", {**SMALL, "camera.tilt_rate": 0.0}, control_head=True)
    assert pan_only.action_space.shape == (3,)
    tilting = TrackEnv("chase_vision", SMALL, control_head=True)  # the tilt head by default
    assert tilting.action_space.shape == (4,)
    pillar = [{"type": "cylinder", "x": 3.0, "y": 3.0, "radius": 0.5, "height": 1.0}]
    oracle_obstacles = TrackEnv("paper/ex3_obstacle_los", {"obstacles": pillar})  # its own lidar
    observation, _ = oracle_obstacles.reset()
    origin = oracle_obstacles._own_lidar.scan().origin
    # the ray nearest the pillar's centre hits its surface, radius short of the centre
    assert observation["lidar"].min() == pytest.approx(
        math.dist(origin, (3.0, 3.0)) - 0.5, abs=0.05
    )
    for env in (vision, oracle, clutter, mono, blind, pan_only, tilting, oracle_obstacles):
        env.close()


def test_every_observation_lies_in_its_space_and_is_what_the_sensors_gave():
    env = TrackEnv("clutter_random", {**SMALL, "world.duration": 2.0})
    observation, info = env.reset()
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


def test_the_first_reset_without_a_seed_is_the_scenario_seed():
    env = TrackEnv("chase_vision", SMALL)
    first, _ = env.reset()
    again, _ = env.reset(seed=env.scenario.seed)
    assert env.scenario.seed == 3
    for key in first:
        assert np.array_equal(first[key], again[key])
    env.close()


# -- PN through the environment is pbtrack run ---------------------------------------------
@pytest.mark.parametrize(
    ("name", "overrides", "kwargs"),
    [
        ("chase_vision", NEAR, {}),
        ("chase_vision", {**NEAR, "robot.odometry_noise": {"speed": 0.02}}, {"image": False}),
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
            {"end_on_collision": False, "image": False},
        ),
    ],
)
def test_the_tracker_through_the_env_is_pbtrack_run_bit_for_bit(name, overrides, kwargs, world):
    scenario = pbtrack.load_scenario(name, overrides)
    expected = run_scenario(scenario, world)
    env = gym.make(ENV_ID, scenario=name, overrides=overrides, **kwargs)
    (_, _, terminated, _, info), steps, _ = _episode(env, TrackerPolicy())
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
    env = TrackEnv("paper/ex1_stationary", {"goal.x": 3.0, "goal.y": 1.0})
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
    env = TrackEnv("paper/ex1_stationary", {"world.duration": 0.5})
    (_, _, terminated, truncated, info), steps, _ = _episode(env, lambda o, i: np.zeros(2))
    assert truncated and not terminated and info["end_reason"] == "timeout"
    assert steps == 0.5 * env.scenario.world.control_hz + 1  # ticks 0 … 30, the last one ends
    env.close()


def test_escaping_the_goal_terminates():
    env = TrackEnv(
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
    env = TrackEnv("paper/ex1_stationary", COLLIDE)
    ahead = np.array([1.0, 0.0], np.float32)
    (_, _, terminated, _, info), _, _ = _episode(env, lambda o, i: ahead)
    assert terminated and info["end_reason"] == "collision" and info["collisions"] == 1
    assert info["reward_terms"]["collision"] == -COLLISION
    assert info["metrics"]["end_reason"] == "collision" and not info["metrics"]["captured"]
    # driven straight at 1 m/s from 0 until the footprint meets the cylinder's surface
    t = info["t"]
    assert 1.6 < t < 2.7
    env.close()
    kept = TrackEnv(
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
    env = TrackEnv("chase_vision", overrides)
    (_, _, terminated, _, info), _, _ = _episode(env, lambda o, i: np.zeros(2, np.float32))
    assert terminated and info["end_reason"] == "lost"
    assert info["t"] == pytest.approx(0.5 + 1 / 60, abs=1e-9)  # the first tick past lost_after
    env.close()


def test_a_finished_or_unstarted_episode_refuses_a_step():
    env = TrackEnv("paper/ex1_stationary", {"world.duration": 0.1})
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2))
    _episode(env, lambda o, i: np.zeros(2))
    with pytest.raises(RuntimeError, match="over"):
        env.step(np.zeros(2))
    env.close()
    env.close()  # twice is fine


def test_bad_arguments_and_actions_are_refused_clearly():
    with pytest.raises(ValueError, match="reward must be one of"):
        TrackEnv("paper/ex1_stationary", reward="speed")
    with pytest.raises(ValueError, match="control_head needs a camera"):
        TrackEnv("paper/ex1_stationary", control_head=True)
    with pytest.raises(ScenarioError, match=r"guidance\.Nx"):
        TrackEnv("paper/ex1_stationary", {"guidance.Nx": 3})
    for flag in ("image", "estimate", "record"):
        with pytest.raises(ValueError, match=f"{flag} must be True or False"):
            TrackEnv("paper/ex1_stationary", **{flag: "no"})
    for distance in (0, -1.0, math.inf, True, "2"):
        with pytest.raises(ValueError, match="follow_distance"):
            TrackEnv("paper/ex1_stationary", follow_distance=distance)
    env = TrackEnv("paper/ex1_stationary")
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
        env = TrackEnv("paper/ex1_stationary", overrides)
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
    env = TrackEnv(
        "chase_vision",
        {**SMALL, "camera.initial_pan": 0.0, "camera.tilt_rate": 0.0},  # the pan alone
        control_head=True,
    )
    observation, _info = env.reset()
    rate, dt = env.scenario.camera.pan_rate, env.dt
    for _ in range(10):
        observation, *_ = env.step(np.array([0.0, 0.0, 0.5], np.float32))
    assert env._episode.pan == pytest.approx(10 * 0.5 * rate * dt, rel=1e-6)
    assert observation["state"][2] == pytest.approx(10 * 0.5 * rate * dt, rel=1e-5)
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
    env = TrackEnv("paper/ex1_stationary", {"world.duration": 3.0}, reward="capture")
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
    follow = TrackEnv(
        "paper/ex1_stationary", {"world.duration": 0.5}, reward="follow", follow_distance=3.0
    )
    follow.reset()
    _, reward, *_, info = follow.step(np.zeros(2, np.float32))
    expected = follow_reward(
        StepOutcome(0, info["range"], info["bearing"], follow.dt, False, 0), 3.0
    )
    assert reward == pytest.approx(expected)
    follow.close()
    own = TrackEnv("paper/ex1_stationary", reward=lambda o: -o.range_after)
    own.reset()
    _, reward, *_, info = own.step(np.zeros(2, np.float32))
    assert reward == -info["range"] and info["reward_terms"] == {}
    own.close()


# -- render and vectors -------------------------------------------------------------------------
def test_render_gives_the_top_view_or_the_onboard_view():
    top = TrackEnv("chase_vision", SMALL, render_mode="rgb_array")
    top.reset()
    assert top.render().shape == TopDown(top.scenario).shape == (558, 480, 3)
    onboard = TrackEnv("chase_vision", SMALL, render_mode="rgb_array", render_view="onboard")
    onboard.reset()
    frame = onboard.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    assert TrackEnv("chase_vision", SMALL).render() is None  # no render_mode
    for env in (top, onboard):
        env.close()


def test_the_top_view_draws_every_tick_however_seldom_it_is_rendered():
    final = []
    for every in (1, 1000):
        env = TrackEnv("paper/ex1_stationary", {"world.duration": 4.0}, render_mode="rgb_array")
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
