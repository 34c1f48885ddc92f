"""Evaluation of a tracker against the truth, outside perception: what each camera frame
saw against where the goal was, and fitted obstacle circles against the true cylinders."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pbtrack.actuation.base import BaseState
from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
from pbtrack.goal.motion import GoalState
from pbtrack.perception.obstacles import Circle
from pbtrack.perception.pixels import project
from pbtrack.sensors.camera import Intrinsics
from pbtrack.tracker.frames import FrameSeen
from pbtrack.world import World
from pbtrack.world.bullet import pb


@dataclass(frozen=True, slots=True)
class FrameRecord:
    """What one camera frame saw, against the truth (for metrics and ``frames.csv``)."""

    t: float
    visible: bool  # the goal's centre is in the image and not hidden
    candidates: int  # blobs of the goal's colour found
    detected: bool  # a blob was found
    accepted: bool  # ... and taken as a measurement of the goal
    false_detection: bool  # a blob was taken that was not the goal
    u: float  # blob centroid [px] (nan if none)
    v: float
    u_true: float  # the goal centre's true projection [px] (nan if behind the camera)
    v_true: float
    area: float  # [px]
    range_depth: float  # range from the depth buffer [m]
    range_size: float  # range from the blob's apparent size [m]
    los_measured: float  # [rad]
    range_true: float  # [m]
    pan: float  # pan-joint angle [rad]
    rendered: float  # pixels rendered for detection, over the whole image's


COLUMNS = tuple(FrameRecord.__slots__)


class FrameJudge:
    """Turns what perception saw in a frame into a :class:`FrameRecord`, with the truth."""

    def __init__(self, world: World, scenario: Scenario) -> None:
        self._world = world
        self._scenario = scenario
        self._intrinsics = Intrinsics.from_config(scenario.camera)
        self.records: list[FrameRecord] = []

    def judge(
        self,
        seen: FrameSeen,
        goal: GoalState,
        state: BaseState,
        camera_pose: tuple[np.ndarray, np.ndarray],
        keep: bool = True,
    ) -> FrameRecord:
        """The frame ``seen``, against the goal, the robot's true state and the camera's true
        pose when it was taken (``seen`` holds the pose the robot believed); ``keep``: one of
        the run's frames, kept in :attr:`records` (False: a video's view, not the run's)."""
        truth_u, truth_v, visible, truth_radius = self._truth_in_image(camera_pose, goal)
        false_detection = False
        if seen.accepted:  # a blob taken that is not on the goal (a partly hidden goal counts)
            offset = math.hypot(seen.u - truth_u, seen.v - truth_v)
            false_detection = not offset <= max(3.0, 1.5 * truth_radius)
        record = FrameRecord(
            seen.t,
            visible,
            seen.candidates,
            seen.detected,
            seen.accepted,
            false_detection,
            seen.u,
            seen.v,
            truth_u,
            truth_v,
            seen.area,
            seen.range_depth,
            seen.range_size,
            seen.los_measured,
            math.hypot(goal.x - state.x, goal.y - state.y),
            seen.pan,
            seen.rendered,
        )
        if keep:
            self.records.append(record)
        return record

    def _truth_in_image(
        self, pose: tuple[np.ndarray, np.ndarray], goal: GoalState
    ) -> tuple[float, float, bool, float]:
        radius = self._scenario.goal.radius
        centre = np.array([goal.x, goal.y, radius])
        projected = project(pose, centre, self._intrinsics, self._scenario.camera.near, radius)
        if projected is None:
            return math.nan, math.nan, False, 0.0
        u, v, apparent = projected
        k = self._intrinsics
        inside = 0.0 <= u < k.width and 0.0 <= v < k.height
        if not inside:
            return u, v, False, apparent
        hit = pb.rayTest(pose[0].tolist(), centre.tolist(), physicsClientId=self._world.client)[0]
        return u, v, hit[0] in (-1, self._world.goal_id), apparent


def frame_columns(frames: Sequence[FrameRecord]) -> dict[str, np.ndarray]:
    """Frame records as one array per column."""
    if not frames:
        return {name: np.empty(0) for name in COLUMNS}
    return {name: np.array([getattr(f, name) for f in frames], dtype=float) for name in COLUMNS}


def in_true_world(circles: Sequence[Circle], odometry: BaseState, base: BaseState) -> list[Circle]:
    """Circles found in the world as the odometry has it, put where they are in the true
    world: relative to the robot as the tracker saw them, around its true pose."""
    turn = base.yaw - odometry.yaw
    cos, sin = math.cos(turn), math.sin(turn)
    moved = []
    for c in circles:
        dx, dy = c.x - odometry.x, c.y - odometry.y
        moved.append(Circle(base.x + cos * dx - sin * dy, base.y + sin * dx + cos * dy, c.radius))
    return moved


class FitJudge:
    """Fitted circles against the true cylinders they stand for (within 6 m of the robot)."""

    def __init__(self, obstacles: Sequence[CylinderObstacle | BoxObstacle]) -> None:
        self._true = obstacles
        self.errors: list[tuple[float, float]] = []  # (centre, radius) error per fit [m]

    def judge(self, circles: Sequence[Circle], x: float, y: float) -> None:
        for o in self._true:
            if not isinstance(o, CylinderObstacle) or math.hypot(o.x - x, o.y - y) > 6.0:
                continue
            fits = [c for c in circles if math.hypot(c.x - o.x, c.y - o.y) < o.radius + 0.5]
            if fits:
                best = min(fits, key=lambda c: math.hypot(c.x - o.x, c.y - o.y))
                self.errors.append((math.hypot(best.x - o.x, best.y - o.y), best.radius - o.radius))

    def metrics(self) -> dict[str, float | None]:
        if not self.errors:
            return {"circle_fit_centre_rmse": None, "circle_fit_radius_rmse": None}
        errors = np.array(self.errors)
        return {
            "circle_fit_centre_rmse": float(np.sqrt(np.mean(errors[:, 0] ** 2))),
            "circle_fit_radius_rmse": float(np.sqrt(np.mean(errors[:, 1] ** 2))),
        }
