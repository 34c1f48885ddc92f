"""Stable-Baselines3's PPO learns to catch the goal on ``pbtrack/Track-v0``, on the CPU.

    pip install -e '.[rl]'                      # Stable-Baselines3 (and PyTorch)
    python examples/train_ppo.py --out runs/ppo  # 100k steps: about 5 min on 2 cores

The policy sees ``state`` and ``estimate`` (pbtrack's own estimate of the goal from the
camera: bearing, LOS rate, range, detected; normalized) and sets the robot's speed and yaw
rate; pbtrack's stack still points the head and claims the capture, as in ``pbtrack run``.
Each reset draws its start from its seed (the scenario's default ranges), the training
episodes from seeds of their own. Then the trained policy, PN (pbtrack's tracker) and a
random policy run the same held-out seeds.

Written to ``--out`` (new; a folder appears only when complete): ``model.zip``,
``episodes.csv`` (each training episode: its last step, return, end), ``learning_curve.png``
and ``evaluation.json`` (each policy's catches on the held-out seeds).
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import signal
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if importlib.util.find_spec("stable_baselines3") is None:  # the message is the point
    sys.exit("train_ppo.py needs Stable-Baselines3: pip install -e '.[rl]'")
if TYPE_CHECKING:  # imported by train(): PyTorch takes 3 s, after the arguments are checked
    from stable_baselines3 import PPO

import gymnasium as gym

import pbtrack  # noqa: F401  (registers pbtrack/Track-v0)
from pbtrack.errors import ScenarioError
from pbtrack.gym import ENV_ID, RandomPolicy, TrackerPolicy
from pbtrack.output.files import save_figure, write_columns_csv, write_json
from pbtrack.output.folders import StagedFolder
from pbtrack.output.style import pyplot, styled

SCENARIO = "chase_vision"
DURATION = 40.0
"""An episode's length [s]: chase_vision's goal starts about 16 m away, and PN catches it
in about 20 s."""
ENV_KWARGS: dict[str, Any] = {
    "scenario": SCENARIO,
    "overrides": {"world.duration": DURATION},
    "observations": ("state", "estimate"),
}
HELD_OUT = range(500, 510)
"""The seeds the policies are scored on; training draws its own, never these by design
(2**63 of them, drawn at random from the training seed)."""


class Episodes:
    """Each finished training episode: the step it ended at, its return, how it ended (fed
    by :func:`callback`)."""

    def __init__(self) -> None:
        self.rows: dict[str, list[Any]] = {"timestep": [], "return": [], "end_reason": []}
        self._returns: np.ndarray | None = None

    def step(self, steps: int, rewards: np.ndarray, dones: np.ndarray, infos: list) -> None:
        if self._returns is None:
            self._returns = np.zeros(len(rewards))
        self._returns += rewards
        for k in np.flatnonzero(dones):
            self.rows["timestep"].append(steps)
            self.rows["return"].append(float(self._returns[k]))
            self.rows["end_reason"].append(infos[k].get("end_reason") or "")
            self._returns[k] = 0.0


def callback(episodes: Episodes) -> Any:
    """An SB3 callback that feeds ``episodes`` at every step."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Feed(BaseCallback):
        def _on_step(self) -> bool:
            local = self.locals
            episodes.step(self.num_timesteps, local["rewards"], local["dones"], local["infos"])
            return True

    return Feed()


def make_env() -> gym.Env:
    return gym.make(ENV_ID, **ENV_KWARGS)


def train(steps: int, seed: int, envs: int) -> tuple[PPO, Episodes]:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import SubprocVecEnv

    torch.set_num_threads(1)  # the environments have the other cores
    vec = make_vec_env(make_env, n_envs=envs, seed=seed, vec_env_cls=SubprocVecEnv)
    model = PPO(
        "MultiInputPolicy",
        vec,
        n_steps=1024,
        batch_size=256,
        n_epochs=10,
        gamma=0.995,
        learning_rate=3e-4,
        seed=seed,
        verbose=0,
        device="cpu",
    )
    model.set_logger(Logger(folder=None, output_formats=[]))  # SB3's own makes a /tmp folder
    episodes = Episodes()
    model.learn(
        total_timesteps=steps, callback=callback(episodes), progress_bar=sys.stderr.isatty()
    )
    vec.close()
    return model, episodes


def evaluate(policy: Any, seeds: range) -> dict[str, Any]:
    """One episode per seed; a policy is called with (observation, info)."""
    env = make_env()
    ends, times = [], []
    for seed in seeds:
        observation, info = env.reset(seed=seed)
        while True:
            observation, _, terminated, truncated, info = env.step(policy(observation, info))
            if terminated or truncated:
                break
        ends.append(info["end_reason"])
        times.append(info["metrics"]["capture_time"])
    env.close()
    caught = [t for e, t in zip(ends, times, strict=True) if e == "captured"]
    return {
        "seeds": list(seeds),
        "caught": len(caught),
        "episodes": len(ends),
        "end_reasons": ends,
        "capture_time_median_s": float(np.median(caught)) if caught else None,
    }


@styled
def plot_curve(path: Path, rows: dict[str, list[Any]], scores: dict[str, dict[str, Any]]) -> None:
    """The catch rate of the training episodes (a moving window) and their returns."""
    plt = pyplot()
    t = np.array(rows["timestep"])
    caught = np.array([r == "captured" for r in rows["end_reason"]], float)
    window = max(1, min(10, len(t)))
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 5.2), sharex=True)
    if len(t):
        rate = np.convolve(caught, np.ones(window) / window, mode="valid")
        top.plot(t[window - 1 :], rate, color="#1f77b4", label=f"PPO, last {window} episodes")
    ppo = scores["ppo"]
    end = t[-1] if len(t) else 0
    top.plot([end], [ppo["caught"] / ppo["episodes"]], "o", color="#1f77b4", label="PPO (held out)")
    for name, color in (("tracker", "#303030"), ("random", "#7f7f7f")):
        score = scores[name]
        top.axhline(
            score["caught"] / score["episodes"], color=color, ls="--", label=f"{name} (held out)"
        )
    top.set_ylabel("episodes ending in a catch")
    top.set_ylim(-0.05, 1.05)
    top.legend(loc="lower right")
    bottom.plot(t, rows["return"], ".", ms=3, color="#1f77b4")
    bottom.set_xlabel("training steps")
    bottom.set_ylabel("episode return (capture reward)")
    figure.suptitle(f"PPO on {SCENARIO} (state + estimate)")
    save_figure(path, figure)
    plt.close(figure)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000, help="training steps (100000)")
    parser.add_argument("--seed", type=int, default=0, help="training seed (0)")
    parser.add_argument("--envs", type=int, default=2, help="environments in parallel (2)")
    parser.add_argument("--eval-seeds", type=int, default=len(HELD_OUT), help="held-out seeds")
    parser.add_argument("--duration", type=float, default=DURATION, help="episode length [s]")
    parser.add_argument("--out", type=Path, required=True, help="output folder (new)")
    args = parser.parse_args()
    if args.steps < 1 or args.envs < 1 or not 1 <= args.eval_seeds <= len(HELD_OUT):
        parser.error("--steps and --envs must be positive, --eval-seeds 1 to 10")
    if not 0 < args.duration <= 120:
        parser.error("--duration must be in (0, 120] seconds")
    if not 0 <= args.seed < 2**32:
        parser.error("--seed must be in [0, 2**32)")
    ENV_KWARGS["overrides"] = {"world.duration": args.duration}  # pickled with make_env
    try:  # a taken folder: now, in one line, not after the training
        staged = StagedFolder(args.out)
    except ScenarioError as exc:
        print(f"train_ppo.py: {exc}", file=sys.stderr)
        return 2
    signal.signal(signal.SIGTERM, _interrupt)  # a killed job leaves no half folder either
    try:
        return _train(args, staged)
    except KeyboardInterrupt:
        print("train_ppo.py: interrupted; nothing written", file=sys.stderr)
        return 130


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _train(args: argparse.Namespace, staged: StagedFolder) -> int:
    with staged as folder:
        start = time.perf_counter()
        model, episodes = train(args.steps, args.seed, args.envs)
        trained_s = time.perf_counter() - start
        model.save(folder.staging / "model.zip")
        seeds = HELD_OUT[: args.eval_seeds]

        def trained(observation: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
            return model.predict(observation, deterministic=True)[0]

        probe = make_env()
        random_policy = RandomPolicy(probe.action_space, seed=0)
        probe.close()
        scores = {
            "ppo": evaluate(trained, seeds),
            "tracker": evaluate(TrackerPolicy(), seeds),
            "random": evaluate(random_policy, seeds),
        }
        rows = episodes.rows
        write_columns_csv(
            folder.staging / "episodes.csv", {k: np.array(v) for k, v in rows.items()}
        )
        plot_curve(folder.staging / "learning_curve.png", rows, scores)
        write_json(
            folder.staging / "evaluation.json",
            {"steps": int(model.num_timesteps), "seed": args.seed, "envs": args.envs,
             "train_s": trained_s, "training_episodes": len(rows["timestep"]),
             "env": ENV_KWARGS, **scores},
        )  # fmt: skip
    for name, score in scores.items():
        time_s = score["capture_time_median_s"]
        median = "" if time_s is None or math.isnan(time_s) else f", median {time_s:.1f} s"
        print(f"{name}: caught {score['caught']} of {score['episodes']} held-out seeds{median}")
    steps = int(model.num_timesteps)  # whole rollouts of 1024 steps an environment
    print(f"trained {steps} steps in {trained_s:.0f} s; outputs in {folder.path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
