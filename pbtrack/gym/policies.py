"""Policies for ``pbtrack/Track-v0``: a policy maps a step's observation and info to an
action, for one environment or for a vector of them (batched along the first axis)."""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from gymnasium import spaces


class Policy(Protocol):
    """What :func:`pbtrack.gym.evaluate.evaluate_policy` drives an environment with."""

    def __call__(self, observation: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray: ...


class TrackerPolicy:
    """pbtrack's own tracker (PN) as a policy: the onboard stack's action, which the
    environment gives in ``info["tracker_action"]`` and applies exactly when given back."""

    def __call__(self, observation: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        return np.asarray(info["tracker_action"])


class RandomPolicy:
    """Uniform actions from the action space, seeded."""

    def __init__(self, action_space: spaces.Space[Any], seed: int | None = None) -> None:
        self._space = action_space
        self._space.seed(seed)

    def __call__(self, observation: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        return self._space.sample()
