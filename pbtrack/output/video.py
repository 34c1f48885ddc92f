"""Recording a vision run: the onboard view, a top view, and PNG frames.

Each writer receives every camera frame. Videos are H.264 MP4 (yuv420p, which ordinary
players open), encoded by ffmpeg through imageio-ffmpeg. Every file is written under a
temporary name and renamed into place only when complete.
"""

from __future__ import annotations

import errno
import math
import os
from pathlib import Path
from types import TracebackType

import cv2
import imageio_ffmpeg
import numpy as np

from pbtrack import footprint
from pbtrack.actuation.base import BaseState
from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
from pbtrack.env.episode import scenario_obstacles
from pbtrack.goal.motion import GoalState
from pbtrack.output.files import atomic_open
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.vision import VisionPerception

GREEN, WHITE, YELLOW = (40, 220, 40), (255, 255, 255), (255, 220, 0)


class Mp4Writer:
    """Frames in, an H.264 MP4 out; the file appears under its name only when closed."""

    def __init__(self, path: Path, size: tuple[int, int], fps: float) -> None:
        self.path = path
        self.size = size  # (width, height) [px]
        self.frames = 0
        path.parent.mkdir(parents=True, exist_ok=True)
        self._partial = path.with_name(f".{path.stem}.partial{path.suffix}")
        self._writer = imageio_ffmpeg.write_frames(
            str(self._partial),
            size,
            fps=fps,
            codec="libx264",
            pix_fmt_in="rgb24",
            pix_fmt_out="yuv420p",
            macro_block_size=2,
            output_params=["-f", "mp4"],
            ffmpeg_log_level="error",
        )
        self._writer.send(None)

    def write(self, rgb: np.ndarray) -> None:
        """Append one frame, which must be ``size`` (a frame of another size would shear
        this one and shift every later one)."""
        if rgb.shape != (self.size[1], self.size[0], 3):
            raise ValueError(f"{self.path.name}: a {rgb.shape} frame in a {self.size} video")
        try:
            self._writer.send(np.ascontiguousarray(rgb))
        except OSError as exc:  # ffmpeg stopped (a full disk): not a closed pipe of ours
            raise OSError(errno.EIO, f"the encoder stopped ({exc})", str(self.path)) from None
        self.frames += 1

    def close(self, keep: bool = True) -> None:
        try:
            self._writer.close()
        except OSError as exc:
            self._partial.unlink(missing_ok=True)
            if keep:
                raise OSError(errno.EIO, f"the encoder failed ({exc})", str(self.path)) from None
            return
        if keep and self.frames:
            os.replace(self._partial, self.path)
        else:
            self._partial.unlink(missing_ok=True)


def annotate_camera(vision: VisionPerception, estimate: LosEstimate | None, t: float) -> np.ndarray:
    """The onboard view with the detected blob, the crosshair and σ̂ drawn on it."""
    frame = vision.last_frame
    assert frame is not None
    image = frame.rgb.copy()
    h, w = image.shape[:2]
    cx, cy = w // 2, h // 2
    arm = max(4, w // 40)
    cv2.line(image, (cx - arm, cy), (cx + arm, cy), WHITE, 1)
    cv2.line(image, (cx, cy - arm), (cx, cy + arm), WHITE, 1)
    detection = vision.last_detection
    if detection is not None:
        x, y, bw, bh = detection.bbox
        cv2.rectangle(image, (x - 2, y - 2), (x + bw + 1, y + bh + 1), GREEN, 1)
        cv2.drawMarker(
            image, (round(detection.u), round(detection.v)), GREEN, cv2.MARKER_CROSS, arm, 1
        )
    if estimate is None:
        text = f"t={t:5.1f}s  searching"
    else:
        text = f"t={t:5.1f}s  los={math.degrees(estimate.los):7.2f} deg  r={estimate.range:5.1f} m"
    scale = max(0.3, w / 900)
    cv2.putText(
        image,
        text,
        (4, max(12, round(h * 0.06))),
        cv2.FONT_HERSHEY_SIMPLEX,
        scale,
        YELLOW if detection is None else GREEN,
        1,
        cv2.LINE_AA,
    )
    return image


class TopDown:
    """A top view of robot, goal, their paths, obstacles and the camera's field of view."""

    def __init__(self, scenario: Scenario, goal_path: np.ndarray, size: int = 480) -> None:
        points = [goal_path, np.array([[scenario.robot.x, scenario.robot.y]])]
        self._obstacles = scenario_obstacles(scenario)  # a random field's too
        points += [np.array([[o.x, o.y]]) for o in self._obstacles]
        allpts = np.vstack(points)
        lo, hi = allpts.min(axis=0) - 4.0, allpts.max(axis=0) + 4.0
        span = float(max(hi - lo))
        self._origin = (lo + hi) / 2.0 - span / 2.0
        self._scale = size / span
        self._size = size
        self._scenario = scenario
        self._robot_trail: list[tuple[int, int]] = []
        self._goal_trail: list[tuple[int, int]] = []
        self._background = self._draw_background()

    def _px(self, x: float, y: float) -> tuple[int, int]:
        u = (x - self._origin[0]) * self._scale
        v = self._size - (y - self._origin[1]) * self._scale
        return round(u), round(v)

    def _draw_background(self) -> np.ndarray:
        image = np.full((self._size, self._size, 3), 245, np.uint8)
        step = 5.0  # grid every 5 m
        span = self._size / self._scale
        for axis in (0, 1):
            value = math.floor(self._origin[axis] / step) * step
            while value <= self._origin[axis] + span:
                ends = (
                    ((value, self._origin[1]), (value, self._origin[1] + span))
                    if axis == 0
                    else ((self._origin[0], value), (self._origin[0] + span, value))
                )
                cv2.line(image, self._px(*ends[0]), self._px(*ends[1]), (225, 225, 225), 1)
                value += step
        for o in self._obstacles:
            if isinstance(o, CylinderObstacle):
                cv2.circle(
                    image,
                    self._px(o.x, o.y),
                    max(1, round(o.radius * self._scale)),
                    (150, 150, 150),
                    -1,
                )
            elif isinstance(o, BoxObstacle):
                box = ((o.x, o.y), (o.size[0], o.size[1]), math.degrees(o.yaw))
                corners = np.array([self._px(*c) for c in cv2.boxPoints(box)], np.int32)
                cv2.fillPoly(image, [corners], (150, 150, 150))
        return image

    def render(
        self,
        state: BaseState,
        goal: GoalState,
        pan: float,
        hfov: float,
        estimate: LosEstimate | None,
        t: float,
    ) -> np.ndarray:
        """Add this instant to the paths and draw the view."""
        self.record(state, goal)
        return self.draw(state, goal, pan, hfov, estimate, t)

    def record(self, state: BaseState, goal: GoalState) -> None:
        """Add an instant to the robot's and the goal's paths, without drawing."""
        self._robot_trail.append(self._px(state.x, state.y))
        self._goal_trail.append(self._px(goal.x, goal.y))

    def draw(
        self,
        state: BaseState,
        goal: GoalState,
        pan: float,
        hfov: float,
        estimate: LosEstimate | None,
        t: float,
    ) -> np.ndarray:
        """The view now, with the paths recorded so far."""
        image = self._background.copy()
        cv2.polylines(image, [np.array(self._goal_trail, np.int32)], False, (220, 60, 60), 1)
        cv2.polylines(image, [np.array(self._robot_trail, np.int32)], False, (40, 90, 220), 2)
        # camera field of view
        heading = state.yaw + pan
        reach = 6.0
        apex = (state.x, state.y)
        left = (
            state.x + reach * math.cos(heading + hfov / 2),
            state.y + reach * math.sin(heading + hfov / 2),
        )
        right = (
            state.x + reach * math.cos(heading - hfov / 2),
            state.y + reach * math.sin(heading - hfov / 2),
        )
        wedge = np.array([self._px(*apex), self._px(*left), self._px(*right)], np.int32)
        overlay = image.copy()
        cv2.fillPoly(overlay, [wedge], (255, 230, 120))
        image = cv2.addWeighted(overlay, 0.4, image, 0.6, 0)
        body = ((state.x, state.y), (footprint.LENGTH, footprint.WIDTH), math.degrees(state.yaw))
        corners = np.array([self._px(*c) for c in cv2.boxPoints(body)], np.int32)
        cv2.fillPoly(image, [corners], (230, 180, 20))
        tip = (state.x + 0.7 * math.cos(state.yaw), state.y + 0.7 * math.sin(state.yaw))
        cv2.line(image, self._px(state.x, state.y), self._px(*tip), (40, 40, 40), 2)
        cv2.circle(
            image,
            self._px(goal.x, goal.y),
            max(3, round(self._scenario.goal.radius * self._scale)),
            tuple(round(255 * c) for c in self._scenario.goal.color),
            -1,
        )
        if estimate is not None:
            ex = state.x + estimate.range * math.cos(estimate.los)
            ey = state.y + estimate.range * math.sin(estimate.los)
            cv2.drawMarker(image, self._px(ex, ey), (0, 0, 0), cv2.MARKER_TILTED_CROSS, 10, 1)
        cv2.putText(
            image, f"t={t:5.1f}s", (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA
        )
        return image


class Recording:
    """The sinks that ``--video`` and ``--frames`` ask for, as one context manager.

    A run that fails or is interrupted leaves no MP4 behind (only complete files are kept);
    PNG frames already written stay, each complete.
    """

    def __init__(
        self,
        out_dir: Path,
        scenario: Scenario,
        goal_path: np.ndarray | None,
        video: bool,
        frames: bool,
    ) -> None:
        self._camera = self._topdown_video = None
        self._topdown: TopDown | None = None
        self._frames_dir = out_dir / "frames" if frames else None
        self._view = (scenario.camera.height, scenario.camera.width, 3)
        self._count = 0
        fps = scenario.camera.rate_hz
        self._hfov = scenario.camera.hfov
        if video:
            assert goal_path is not None, "a video's top view draws the goal's path"
            size = (scenario.camera.width, scenario.camera.height)
            self._camera = Mp4Writer(out_dir / "camera.mp4", size, fps)
            self._topdown = TopDown(scenario, goal_path)
            self._topdown_video = Mp4Writer(out_dir / "topdown.mp4", (480, 480), fps)
        if self._frames_dir is not None:
            self._frames_dir.mkdir(parents=True, exist_ok=True)

    def write(
        self,
        t: float,
        vision: VisionPerception,
        state: BaseState,
        goal: GoalState,
        estimate: LosEstimate | None,
    ) -> None:
        annotated = annotate_camera(vision, estimate, t)
        if self._camera is not None:
            self._camera.write(annotated)
        if self._topdown is not None and self._topdown_video is not None:
            self._topdown_video.write(
                self._topdown.render(state, goal, vision.pan, self._hfov, estimate, t)
            )
        if self._frames_dir is not None:
            if annotated.shape != self._view:
                raise ValueError(f"frame {self._count}: {annotated.shape}, not {self._view}")
            encoded, png = cv2.imencode(".png", cv2.cvtColor(annotated, cv2.COLOR_RGB2BGR))
            if not encoded:
                raise ValueError(f"frame {self._count} could not be encoded as PNG")
            with atomic_open(self._frames_dir / f"{self._count:06d}.png", "wb") as f:
                f.write(png.tobytes())
        self._count += 1

    def __enter__(self) -> Recording:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        for writer in (self._camera, self._topdown_video):
            if writer is not None:
                writer.close(keep=exc_type is None)
