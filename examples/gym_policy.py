"""A policy of your own on ``pbtrack/Track-v0``: pure pursuit from the camera's pixels.

It finds the goal's red pixels in the image, turns their mean column into a bearing off the
robot's heading (the head's pan angle, from ``state``, plus the pixel's angle off the
optical axis) and steers toward it at full speed; it stops when it sees nothing. A stand-in
for a learned policy: it reads only the observation.

Evaluate it on a suite beside PN (``tracker``) and a random policy::

    python -m pbtrack.gym.evaluate examples.gym_policy:make_policy \\
        benchmarks/suites/gym_small.yaml --image --out runs/gym/pixels

(run from the repository's root, so that ``examples`` imports), or drive it yourself::

    import gymnasium as gym, pbtrack
    from examples.gym_policy import make_policy
    env = gym.make("pbtrack/Track-v0", scenario="chase_vision")
    policy = make_policy(env.unwrapped)
    observation, info = env.reset(seed=0)
    while True:
        observation, reward, terminated, truncated, info = env.step(policy(observation, info))
        if terminated or truncated:
            break
    print(info["end_reason"], info["metrics"]["capture_time"])
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pbtrack.sensors.intrinsics import Intrinsics

GAIN = 2.0
"""Yaw rate per radian of bearing [1/s]."""


def make_policy(env: Any) -> Any:
    if "image" not in env.observation_space.spaces:
        raise ValueError("this policy needs the camera image: a vision scenario, with --image")
    intrinsics = Intrinsics.from_config(env.scenario.camera)
    fx, cx = intrinsics.fx, intrinsics.cx  # focal length, principal point's column [px]
    max_yaw_rate = env.scenario.robot.max_yaw_rate

    def policy(observation: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        rgb = observation["image"].astype(np.int16)
        red = (rgb[..., 0] > 120) & (rgb[..., 1] < 60) & (rgb[..., 2] < 60)
        if not red.any():
            return np.zeros(2, np.float32)
        column = float(np.nonzero(red)[1].mean())
        pan = float(observation["state"][2]) * (math.pi if env.normalize else 1.0)
        bearing = pan - math.atan((column - cx) / fx)  # left of the heading is positive
        yaw_rate = max(-1.0, min(1.0, GAIN * bearing / max_yaw_rate))
        return np.array([1.0, yaw_rate], np.float32)

    return policy
