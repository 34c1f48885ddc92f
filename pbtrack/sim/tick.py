"""One control tick as the observers of a run see it: a single typed record, built once a
tick by the run's loop, after the tracker has acted and before the episode steps.

Every observer of a run (the trajectory recorder, the videos, the MCAP and Rerun logs,
the dataset, the Gymnasium env's render) reads this record, never a tracker's or an
episode's internals: what the tracker saw and decided, the command the robot is given,
and the truth beside it, judged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pbtrack.env.types import Command, Observation, Truth
from pbtrack.perception.blob import Blob
from pbtrack.perception.obstacles import Circle
from pbtrack.sensors.frame import Frame, Window
from pbtrack.sensors.intrinsics import Intrinsics
from pbtrack.sensors.lidar import Scan
from pbtrack.sim.judges import FrameRecord
from pbtrack.tracker.frames import FrameSeen
from pbtrack.tracker.tracker import Decision


@dataclass(frozen=True, slots=True)
class CameraView:
    """The camera frame delivered this tick, as pbtrack's tracker took it."""

    image: Frame | None  # the pixels it rendered last (the whole view where one is asked)
    seen: FrameSeen  # what perception made of the frame
    detection: Blob | None  # the blob taken for the goal (None: none was)
    window: Window | None  # where it looked first (None: the whole image)
    intrinsics: Intrinsics
    pan: float  # the pan it asks of the head now [rad]
    record: FrameRecord  # the frame against the truth (``frames.csv``'s row)


@dataclass(frozen=True, slots=True)
class ObstacleModelView:
    """pbtrack's tracker's obstacle model this tick."""

    fitted: bool  # its circles were fitted to a lidar scan this tick
    circles: tuple[Circle, ...]  # where the tracker has them (its odometry's world)
    circles_in_world: tuple[Circle, ...]  # moved to where they lie in the true world
    gammas: np.ndarray  # the polar histogram's angles [rad] (38)
    histogram: np.ndarray  # H(γ) (39)
    scan: Scan | None  # its last lidar scan


@dataclass(frozen=True, slots=True)
class Tick:
    """One control tick of a run."""

    observation: Observation  # what the tracker was given
    command: Command  # what the robot is given (the tracker's own, or a policy's)
    truth: Truth  # the world's state, for evaluation only
    decision: Decision | None  # pbtrack's tracker's (None: a tracker of one's own)
    camera: CameraView | None = None  # a camera frame delivered this tick
    obstacles: ObstacleModelView | None = None  # where the scenario has obstacles

    @property
    def t(self) -> float:
        """[s]"""
        return self.observation.t


class Observer(Protocol):
    """Watches a run from outside: told of each tick, then closed when the run ends,
    however it ends."""

    def on_tick(self, tick: Tick) -> None: ...

    def close(self) -> None: ...
