"""The two-agent environment: PettingZoo's Parallel API, exact repeats, and the built-in
tracker against a random evader catching it as often as ``pbtrack run`` does."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
from pettingzoo.test import parallel_api_test

import pbtrack
from pbtrack.multiagent import EVADER, PURSUER, RandomEvader, parallel_env

SHORT = {"world.duration": 5.0}
HARD = {  # a quick evader that turns hard: some escape until the time runs out
    "world.duration": 30.0,
    "robot.yaw": 1.5,
    "goal.motion.speed": 0.8,
    "goal.motion.min_turn_radius": 2.0,
}


def test_the_parallel_api_test_passes():
    env = parallel_env("chase_random", overrides=SHORT)
    parallel_api_test(env, num_cycles=400)
    env.close()


def test_the_parallel_api_test_passes_under_vision():
    env = parallel_env("chase_vision", overrides={"world.duration": 1.0, "camera.width": 64,
                                                  "camera.height": 48})  # fmt: skip
    parallel_api_test(env, num_cycles=100)
    env.close()


def rollout(seed: int) -> list[tuple]:
    env = parallel_env("chase_random", overrides=SHORT)
    observations, _ = env.reset(seed=seed)
    for agent in env.possible_agents:
        env.action_space(agent).seed(seed)
    steps = [(observations[PURSUER]["state"].tobytes(), observations[EVADER].tobytes())]
    while env.agents:
        actions = {a: env.action_space(a).sample() for a in env.agents}
        observations, rewards, _, _, infos = env.step(actions)
        steps.append(
            (observations[PURSUER]["state"].tobytes(), observations[EVADER].tobytes(),
             rewards[PURSUER], infos[EVADER]["x"], infos[EVADER]["y"])
        )  # fmt: skip
    env.close()
    return steps


def test_the_same_seed_and_actions_give_the_same_rollout_bit_for_bit():
    first = rollout(4)
    assert first == rollout(4)
    assert first != rollout(5)
    assert len(first) == 1 + 5 * 60 + 1  # the reset, then steps to the horizon: no capture


def play(seed: int) -> dict:
    """The built-in tracker drives the pursuer, the random evader the goal."""
    env = parallel_env("chase_random", overrides=HARD, starts="scenario", evader_turn_rate=0.4)
    _, infos = env.reset(seed=seed)
    evader = RandomEvader(seed, speed=0.8, min_turn_radius=2.0)
    t = 0.0
    while env.agents:
        speed, yaw_rate = evader(t)
        action = np.array([2.0 * speed / env.evader_speed - 1.0, yaw_rate / env.evader_turn_rate])
        _, rewards, _, _, infos = env.step({PURSUER: env.tracker_action(infos), EVADER: action})
        t += 1.0 / env.scenario.world.control_hz
    assert rewards[PURSUER] == -rewards[EVADER]  # zero-sum
    assert rewards[PURSUER] == (1.0 if env.result.metrics["captured"] else 0.0)
    metrics = env.result.metrics
    env.close()
    return metrics


def test_the_tracker_catches_a_random_evader_as_often_as_pbtrack_run_catches_random_manoeuvres():
    caught = {"env": [], "run": []}
    for seed in range(10):
        env = play(seed)
        run = pbtrack.run(pbtrack.load_scenario("chase_random", HARD, seed=seed)).metrics
        caught["env"].append(env["captured"])
        caught["run"].append(run["captured"])
        if env["captured"] and run["captured"]:  # the same manoeuvres, held a tick at a time
            assert env["capture_time"] == pytest.approx(run["capture_time"], abs=0.5)
    assert caught["env"] == caught["run"]
    assert 2 <= sum(caught["run"]) <= 8  # a test that can tell: some caught, some not


def test_the_evader_observes_the_pursuer_as_it_sees_it():
    env = parallel_env("chase_random", overrides=SHORT, normalize=False, starts="scenario")
    observations, _ = env.reset(seed=0)
    range_, bearing, aspect, speed, pursuer_speed = observations[EVADER]
    assert range_ == pytest.approx(math.hypot(15.0, 10.0), rel=1e-6)  # robot (0, 0), goal (15, 10)
    heading = math.pi / 2.0  # the scenario goal's
    assert bearing == pytest.approx(math.atan2(-10.0, -15.0) - heading + 2 * math.pi, abs=1e-6)
    assert aspect == pytest.approx(0.0 - math.atan2(10.0, 15.0), abs=1e-6)  # the robot faces +x
    assert speed == 0.0 and pursuer_speed == pytest.approx(0.0)
    env.close()


def test_bad_arguments_and_actions_are_one_line_errors():
    with pytest.raises(ValueError, match="evader_speed"):
        parallel_env("chase_random", evader_speed=-1.0)
    with pytest.raises(ValueError, match="reward"):
        parallel_env("chase_random", reward="win")
    env = parallel_env("chase_random", overrides=SHORT)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="none for evader"):
        env.step({PURSUER: env.action_space(PURSUER).sample()})
    with pytest.raises(ValueError, match="2 finite numbers"):
        env.step({PURSUER: env.action_space(PURSUER).sample(), EVADER: [np.nan, 0.0]})
    with pytest.raises(KeyError, match="no agent"):
        env.observation_space("robot")
    env.close()
