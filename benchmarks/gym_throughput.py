"""``pbtrack/Track-v0``'s throughput: env steps per second, and its cost over PyBullet's own.

Run: ``python benchmarks/gym_throughput.py [--repeats 3] [--steps 1200] [--out gym.json]``.
Not part of the tests. Needs the ``gym`` extra.

For ``chase_vision`` at 84×84 and 320×240 (the image in the observation, PN driving through
``info["tracker_action"]``, so the robot chases as it does in ``pbtrack run``), medians over
the repetitions, after a warm-up:

- **in process**: one environment stepped ``--steps`` times; every ``getCameraImage``,
  ``rayTestBatch`` and ``stepSimulation`` call it makes is recorded and replayed on the same
  world with nothing else (the floor of ``benchmarks/run.py``), and the same steps are
  run again unrecorded for their wall time: the environment's wall time over that floor is
  what pbtrack and Gymnasium add to PyBullet. Beside it, ``pbtrack run``
  of the same scenario for as many ticks, over its own floor: what pbtrack's stack alone adds.
- **async, 1 and 2 environments**: ``gymnasium.make_vec(..., vectorization_mode="async",
  vector_kwargs={"context": "forkserver"})``, each environment stepped ``--steps`` times after
  50 to warm up; steps per second over all environments, and the speed-up of 2 over 1.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import pbtrack  # noqa: F401  (registers pbtrack/Track-v0)
from pbtrack.gym import ENV_ID, TrackerPolicy
from pbtrack.output.files import write_json
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run import CallLog

RESOLUTIONS = ((84, 84), (320, 240))


def _overrides(width: int, height: int) -> dict[str, Any]:
    return {"camera.width": width, "camera.height": height}


def _steps(env: gym.Env, policy: Any, steps: int, reset: Any = None) -> float:
    """``steps`` steps from ``reset(seed=0)`` (``reset`` called after it); their wall time."""
    observation, info = env.reset(seed=0)
    if reset is not None:
        reset()
    start = time.perf_counter()
    for _ in range(steps):
        observation, _, terminated, truncated, info = env.step(policy(observation, info))
        if terminated or truncated:  # the next episode as seeded in both passes
            observation, info = env.reset(seed=1)
    return time.perf_counter() - start


def in_process(width: int, height: int, steps: int) -> dict[str, float]:
    """One environment in this process: its steps per second, and its wall time over the
    floor of its PyBullet calls."""
    env = gym.make(ENV_ID, scenario="chase_vision", overrides=_overrides(width, height))
    policy = TrackerPolicy()
    env.reset(seed=0)  # builds the world: its client
    client = env.unwrapped.world.client
    with CallLog(client) as log:  # the calls, recorded (their wrappers cost time)
        _steps(env, policy, steps, log.mark)
    floor = log.replay()  # the reset's calls set the scene, untimed
    wall = _steps(env, policy, steps)  # the same steps, timed unwrapped
    # pbtrack run of the same scenario, as long, on the same world: its own wall over floor
    world = env.unwrapped.world
    hz = env.unwrapped.scenario.world.control_hz
    scenario = load_scenario(
        "chase_vision",
        {**_overrides(width, height), "world.duration": (steps - 1) / hz},
        seed=0,
        vary_start=True,  # the start the environment draws from seed 0
    )
    with CallLog(world.client) as run_log:
        run_scenario(scenario, world)
    run_floor = run_log.replay()
    run_wall = run_scenario(scenario, world).metrics["wall_time_s"]
    env.close()
    return {
        "steps_per_s": steps / wall,
        "wall_s": wall,
        "floor_s": floor,
        "ratio": wall / floor,
        "run_ratio": run_wall / run_floor,
    }


def vectorised(
    width: int, height: int, steps: int, num_envs: int, context: str = "forkserver"
) -> float:
    """Steps per second over ``num_envs`` asynchronous environments, their workers started by
    ``context`` (``forkserver``: a worker forked from this process, which has had a PyBullet
    world of its own, runs about 10 % slower)."""
    envs = gym.make_vec(
        ENV_ID,
        num_envs=num_envs,
        vectorization_mode="async",
        vector_kwargs={"context": context},
        scenario="chase_vision",
        overrides=_overrides(width, height),
    )
    policy = TrackerPolicy()
    observation, info = envs.reset(seed=0)
    for _ in range(50):  # the workers warm up
        observation, *_, info = envs.step(policy(observation, info))
    start = time.perf_counter()
    for _ in range(steps):
        observation, *_, info = envs.step(policy(observation, info))
    wall = time.perf_counter() - start
    envs.close()
    return num_envs * steps / wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--steps", type=int, default=1200, help="steps per environment")
    parser.add_argument("--out", default="gym.json")
    args = parser.parse_args()
    results: dict[str, Any] = {}
    print(
        "| image | in process [steps/s] | env / floor | pbtrack run / floor | async, 1 env "
        "[steps/s] | async, 2 envs [steps/s] | 2 over 1 |\n|---|---|---|---|---|---|---|"
    )
    for width, height in RESOLUTIONS:
        in_process(width, height, 200)  # warm-up
        local = [in_process(width, height, args.steps) for _ in range(args.repeats)]
        one = [vectorised(width, height, args.steps, 1) for _ in range(args.repeats)]
        two = [vectorised(width, height, args.steps, 2) for _ in range(args.repeats)]
        row = {
            "in_process_steps_per_s": statistics.median(r["steps_per_s"] for r in local),
            "env_over_floor": statistics.median(r["ratio"] for r in local),
            "run_over_floor": statistics.median(r["run_ratio"] for r in local),
            "async_1_steps_per_s": statistics.median(one),
            "async_2_steps_per_s": statistics.median(two),
            "runs": {"in_process": local, "async_1": one, "async_2": two},
        }
        row["speedup_2_over_1"] = row["async_2_steps_per_s"] / row["async_1_steps_per_s"]
        results[f"{width}x{height}"] = row
        print(
            f"| {width}×{height} | {row['in_process_steps_per_s']:.0f} | "
            f"{row['env_over_floor']:.3f} | {row['run_over_floor']:.3f} | "
            f"{row['async_1_steps_per_s']:.0f} | "
            f"{row['async_2_steps_per_s']:.0f} | {row['speedup_2_over_1']:.2f} |",
            flush=True,
        )
    results["_repeats"], results["_steps"] = args.repeats, args.steps
    results["_numpy"] = np.__version__
    write_json(Path(args.out), results)


if __name__ == "__main__":
    main()
