"""The Gymnasium environment's observation: its keys, its space, and each step's values.

``normalize`` (the default) scales ``lidar``, ``state`` and ``estimate`` into [-1, 1] by
fixed, documented factors; without it they are in metres, radians and seconds. The depth
image comes as uint8 decimetres (a CNN policy's input), uint16 millimetres or float32 metres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from pbtrack.angles import wrap_to_pi
from pbtrack.config.schema import Scenario
from pbtrack.env.types import Observation
from pbtrack.perception.estimate import LosEstimate

KEYS = ("image", "depth", "lidar", "state", "estimate")
"""The observation's keys."""
DEPTH_FORMATS = ("dm", "mm", "m")
"""``depth``: uint8 decimetres (what CNN policies take), uint16 millimetres, float32 metres."""
LOS_RATE_BOUND = 4.0 * math.pi
"""The raw ``estimate`` observation's LOS rate is clipped to ± this [rad/s]."""
RANGE_SCALE = 25.5
"""With ``normalize``, the estimate's range reads r̂ / this, 1 from here on [m] (as far as
the ``dm`` depth image reads: 255 dm)."""


def chosen_keys(scenario: Scenario, observations: Sequence[str] | None) -> tuple[str, ...]:
    """The keys asked for, checked against the scenario (None: ``image`` and ``state``
    under vision, ``estimate`` and ``state`` under the oracle, ``lidar`` where there are
    obstacles), in :data:`KEYS`' order."""
    vision = scenario.perception.mode == "vision"
    if observations is None:
        chosen = ["image"] if vision else ["estimate"]
        chosen += ["lidar"] if scenario.has_obstacles else []
        chosen.append("state")
    elif isinstance(observations, str) or not isinstance(observations, Sequence):
        raise ValueError(
            f"observations must be a sequence of keys of {', '.join(KEYS)}, got {observations!r}"
        )
    else:
        chosen = list(observations)
    unknown = [key for key in chosen if key not in KEYS]
    if unknown or not chosen or len(set(chosen)) < len(chosen):
        raise ValueError(
            f"observations must be distinct keys of {', '.join(KEYS)}, got {observations!r}"
        )
    for key in ("image", "depth"):
        if key in chosen and not vision:
            raise ValueError(f"observation {key!r} needs a camera (perception.mode: vision)")
    if "lidar" in chosen and not scenario.has_obstacles:
        raise ValueError("observation 'lidar' needs obstacles: the scenario has none")
    return tuple(key for key in KEYS if key in chosen)


class Observations:
    """The observation of one environment: its space and the conversions into it."""

    def __init__(
        self, scenario: Scenario, keys: tuple[str, ...], normalize: bool, depth: str
    ) -> None:
        if depth not in DEPTH_FORMATS:
            raise ValueError(f"depth must be one of {', '.join(DEPTH_FORMATS)}, got {depth!r}")
        self.keys, self.normalize, self.depth_format = keys, normalize, depth
        robot = scenario.robot
        self._far = np.float32(scenario.camera.far)
        self._lidar_scale = scenario.lidar.range if normalize else 1.0
        self._state_high = np.array(
            [2.0 * robot.max_speed, 2.0 * robot.max_yaw_rate, math.pi, 0.5 * math.pi], np.float32
        )
        self._estimate_scales = (math.pi, robot.max_yaw_rate, RANGE_SCALE, 1.0)
        if normalize:
            self._estimate_low = np.array([-1, -1, 0, 0], np.float32)
            self._estimate_high = np.ones(4, np.float32)
        else:
            reach = scenario.world.escape_range
            self._estimate_low = np.array([-math.pi, -LOS_RATE_BOUND, 0.0, 0.0], np.float32)
            self._estimate_high = np.array([math.pi, LOS_RATE_BOUND, reach, 1.0], np.float32)
        self.space = self._space(scenario)

    def _space(self, s: Scenario) -> spaces.Dict:
        parts: dict[str, spaces.Space[Any]] = {}
        shape = (s.camera.height, s.camera.width)
        if "image" in self.keys:
            parts["image"] = spaces.Box(0, 255, (*shape, 3), np.uint8)
        if "depth" in self.keys:
            parts["depth"] = {
                "dm": spaces.Box(0, 255, (*shape, 1), np.uint8),
                "mm": spaces.Box(0, 65535, (*shape, 1), np.uint16),
                "m": spaces.Box(0.0, s.camera.far, (*shape, 1), np.float32),
            }[self.depth_format]
        if "lidar" in self.keys:
            reach = 1.0 if self.normalize else s.lidar.range
            parts["lidar"] = spaces.Box(0.0, reach, (s.lidar.rays,), np.float32)
        if "state" in self.keys:
            high = np.ones(4, np.float32) if self.normalize else self._state_high
            parts["state"] = spaces.Box(-high, high, (4,), np.float32)
        if "estimate" in self.keys:
            parts["estimate"] = spaces.Box(
                self._estimate_low, self._estimate_high, (4,), np.float32
            )
        return spaces.Dict(parts)

    def depth(self, depth: np.ndarray) -> np.ndarray:
        """A frame's depth [m] in the observation's form (H×W×1)."""
        metres = np.minimum(depth, self._far)[:, :, np.newaxis]  # the rasteriser's far plane
        if self.depth_format == "m":  # is a hair beyond camera.far
            return metres
        if self.depth_format == "mm":
            return np.rint(metres * np.float32(1000.0)).astype(np.uint16)
        return np.rint(np.minimum(metres * np.float32(10.0), np.float32(255.0))).astype(np.uint8)

    def empty_depth(self, shape: tuple[int, int]) -> np.ndarray:
        return np.zeros((*shape, 1), self.space["depth"].dtype)

    def lidar(self, ranges: np.ndarray) -> np.ndarray:
        """A scan's ranges [m]: over ``lidar.range`` when normalized."""
        return (ranges / self._lidar_scale).astype(np.float32)

    def state(self, observation: Observation) -> np.ndarray:
        """Odometry speed and yaw rate (clipped to twice their limits), pan (wrapped), tilt:
        over those bounds when normalized."""
        odometry, high = observation.odometry, self._state_high
        values = [odometry.speed, odometry.yaw_rate, wrap_to_pi(observation.pan), observation.tilt]
        state = np.minimum(np.maximum(np.array(values, np.float32), -high), high)  # a clip
        return state / high if self.normalize else state

    def estimate(self, estimate: LosEstimate | None, yaw: float) -> np.ndarray:
        """σ̂ − ψ, σ̂̇, r̂, detected (zeros before the goal was seen); normalized: over π,
        ``robot.max_yaw_rate`` and ``RANGE_SCALE``, clipped."""
        values = [0.0, 0.0, 0.0, 0.0]
        if estimate is not None:
            bearing = wrap_to_pi(estimate.los - yaw)
            values = [bearing, estimate.los_rate, estimate.range, float(estimate.detected)]
            if self.normalize:
                values = [v / k for v, k in zip(values, self._estimate_scales, strict=True)]
        low, high = self._estimate_low, self._estimate_high
        return np.minimum(np.maximum(np.array(values, np.float32), low), high)  # a clip
