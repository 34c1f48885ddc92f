"""A planar lidar on the robot's ``lidar_link``, cast with ``rayTestBatch``.

The rays are cast from the lidar's true pose (physics); the scan is given in the world as
the robot believes it, from its odometry (the truth when the odometry is).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pbtrack.actuation.base import BaseState
from pbtrack.angles import rotation_from_quaternion, yaw_from_quaternion
from pbtrack.config.schema import LidarConfig
from pbtrack.sensors.odometry import believed_pose
from pbtrack.world import World
from pbtrack.world.bullet import pb

OPTICAL_HEIGHT = 0.03
"""The scan plane's height above the lidar link's origin [m] (the middle of its housing)."""
_ray_threads = 0


def set_ray_threads(threads: int) -> None:
    """Threads for ``rayTestBatch`` in this process: 0 (the default) for all cores, 1 where
    other processes already use them (an evaluation's workers). The returns are the same
    either way (tested); only the time differs: a 360-ray scan in the corridor scenario costs
    about 1.0 ms on one thread and 0.7 ms on this project's 2 cores (``benchmarks/lidar.py``)."""
    global _ray_threads
    _ray_threads = threads


@dataclass(frozen=True)
class Scan:
    """One scan, in the world frame as the robot believes it (from its odometry)."""

    origin: np.ndarray  # (x, y) of the scanner [m], believed
    angles: np.ndarray  # ray directions [rad], believed
    ranges: np.ndarray  # measured ranges, noise included; ``range`` where nothing was hit [m]
    hit: np.ndarray  # bool: the ray hit something within range
    body: np.ndarray  # PyBullet body id hit (−1 for none): for evaluation only

    def points(self) -> np.ndarray:
        """Hit points (n × 2) [m] of the rays that hit."""
        r = self.ranges[self.hit]
        a = self.angles[self.hit]
        return np.column_stack([self.origin[0] + r * np.cos(a), self.origin[1] + r * np.sin(a)])


class Lidar:
    """Casts ``rays`` rays over ``fov`` in the horizontal plane of the lidar link."""

    def __init__(self, world: World, config: LidarConfig, rng: np.random.Generator) -> None:
        self._world = world
        self.config = config
        self._rng = rng
        self._link = world.links["lidar_link"]
        self._odometry: BaseState | None = None
        full_circle = config.fov >= 2 * math.pi - 1e-9
        count = config.rays
        self._offsets = (
            np.arange(count) * (2 * math.pi / count) - math.pi
            if full_circle
            else np.linspace(-config.fov / 2, config.fov / 2, count)
        )

    @property
    def offsets(self) -> np.ndarray:
        """Each ray's direction off the heading [rad], in scan order."""
        return self._offsets

    def set_odometry(self, odometry: BaseState | None) -> None:
        """The robot's odometry now; None: it is the truth, and so are the scans' poses."""
        self._odometry = odometry

    def scan(self) -> Scan:
        state = pb.getLinkState(
            self._world.robot_id,
            self._link,
            computeForwardKinematics=True,
            physicsClientId=self._world.client,
        )
        x, y, z = state[4]
        qx, qy, qz, qw = state[5]
        yaw = yaw_from_quaternion(qx, qy, qz, qw)
        angles = yaw + self._offsets
        reach = self.config.range
        z += OPTICAL_HEIGHT
        starts = np.empty((len(angles), 3))
        starts[:] = (x, y, z)
        ends = np.column_stack(
            [x + reach * np.cos(angles), y + reach * np.sin(angles), np.full(len(angles), z)]
        )
        results = pb.rayTestBatch(
            starts, ends, numThreads=_ray_threads, physicsClientId=self._world.client
        )
        body = np.array([r[0] for r in results], dtype=int)
        fraction = np.array([r[2] for r in results])
        hit = body >= 0
        ranges = np.where(hit, fraction * reach, reach)
        if self.config.noise > 0:
            ranges = ranges + np.where(
                hit, self._rng.normal(0.0, self.config.noise, len(ranges)), 0
            )
        ranges = np.clip(ranges, 0.0, reach)
        if self._odometry is None:
            return Scan(np.array([x, y]), angles, ranges, hit, body)
        pose = (np.array(state[4]), rotation_from_quaternion(qx, qy, qz, qw))
        position, rotation = believed_pose(pose, self._world.base_pose(), self._odometry)
        believed_yaw = math.atan2(rotation[1, 0], rotation[0, 0])
        return Scan(position[:2], believed_yaw + self._offsets, ranges, hit, body)
