"""Recording a vision run: the onboard view, the top view, the replay that puts both side
by side over a strip of σ̂ against σ and r̂ against r, and PNG frames.

Each writer receives every camera frame, and every video runs at the camera's rate. Videos
are H.264 MP4 (yuv420p, which ordinary players open), encoded by ffmpeg through
imageio-ffmpeg. Every file is written under a temporary name and renamed into place only
when complete.
"""

from __future__ import annotations

import contextlib
import errno
import math
import os
import queue
import threading
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Protocol

import cv2
import imageio_ffmpeg
import numpy as np

from pbtrack.angles import wrap_to_pi
from pbtrack.config.schema import Scenario
from pbtrack.output import style
from pbtrack.output.draw import (
    WHITE,
    darken,
    dashed_rectangle,
    nice_step,
    polylines_finite,
    spans,
    text,
    text_width,
)
from pbtrack.output.ending import closing_frame, held_frames
from pbtrack.output.files import atomic_open
from pbtrack.output.topview import TopDown, estimated_goal
from pbtrack.perception.estimate import LosEstimate

if TYPE_CHECKING:
    from pbtrack.perception.blob import Blob
    from pbtrack.sensors.frame import Frame, Window
    from pbtrack.sensors.intrinsics import Intrinsics
    from pbtrack.sim.sinks import Ending, FrameContext

ESTIMATE, TRUTH = style.rgb(style.ESTIMATE), style.rgb(style.TRUTH)
WINDOW, LIGHT = style.rgb(style.WINDOW), (235, 235, 235)
ON_BAND = tuple(round(c + 0.5 * (255 - c)) for c in ESTIMATE)  # the estimate's green, as text


class Mp4Writer:
    """Frames in, an H.264 MP4 out; the file appears under its name only when closed.

    Frames go to ffmpeg from a thread of the writer's own, so that the run goes on while the
    pipe drains; a frame once written must not be changed. Nothing here waits without a
    bound when the run is stopped: Ctrl-C can land anywhere in the main thread, inside a
    queue's own locking too, so the thread polls its queue, and :meth:`close` with
    ``keep=False`` gives it a deadline and kills ffmpeg.
    """

    POLL = 0.1
    """How often the thread looks whether the writer was abandoned [s]."""
    ABANDON_WAIT = 2.0
    """How long an abandoned writer waits for its thread [s]."""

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
            output_params=["-f", "mp4", "-preset", "veryfast"],  # 40 % less time, same size
            ffmpeg_log_level="error",
        )
        self._writer.send(None)  # ffmpeg starts, in a process group of its own (no Ctrl-C)
        self._queue: queue.Queue[np.ndarray | None] = queue.Queue(maxsize=4)
        self._error: OSError | None = None
        self._abandoned = threading.Event()
        self._thread = threading.Thread(target=self._drain, name=path.name, daemon=True)
        self._thread.start()

    def _drain(self) -> None:
        while not self._abandoned.is_set():
            try:
                frame = self._queue.get(timeout=self.POLL)
            except queue.Empty:
                continue
            if frame is None:
                return
            if self._error is None:
                try:
                    self._writer.send(frame)
                except Exception as exc:  # ffmpeg stopped (a full disk): the run is told
                    self._error = OSError(errno.EIO, f"the encoder stopped ({exc})", str(self.path))

    def write(self, rgb: np.ndarray) -> None:
        """Append one frame, which must be ``size`` (a frame of another size would shear
        this one and shift every later one)."""
        if rgb.shape != (self.size[1], self.size[0], 3):
            raise ValueError(f"{self.path.name}: a {rgb.shape} frame in a {self.size} video")
        self._put(np.ascontiguousarray(rgb))
        self.frames += 1

    def _put(self, item: np.ndarray | None) -> None:
        """Into the queue, waiting while it is full, as long as the thread lives."""
        while True:
            if self._error is not None:
                raise self._error
            try:
                self._queue.put(item, timeout=self.POLL)
                return
            except queue.Full:
                if not self._thread.is_alive():
                    raise OSError(errno.EIO, "the encoder's thread ended", str(self.path)) from None

    def close(self, keep: bool = True) -> None:
        """Finish the file (``keep``) or abandon it: a run that failed or was stopped leaves
        no file, and takes at most :attr:`ABANDON_WAIT` seconds here."""
        if not keep:
            self._abandon()
            return
        try:
            self._put(None)
            self._thread.join()
            self._writer.close()
        except OSError as exc:
            self._abandon()
            if exc is self._error:
                raise
            raise OSError(errno.EIO, f"the encoder failed ({exc})", str(self.path)) from None
        if self._error is not None:
            self._partial.unlink(missing_ok=True)
            raise self._error
        if self.frames:
            os.replace(self._partial, self.path)
        else:
            self._partial.unlink(missing_ok=True)

    def _abandon(self) -> None:
        """Stop the thread, kill ffmpeg and remove the partial file, within a deadline."""
        self._abandoned.set()
        self._thread.join(self.ABANDON_WAIT)
        if not self._thread.is_alive():  # the generator is free: tell it to kill ffmpeg
            with contextlib.suppress(BaseException):
                self._writer.throw(KeyboardInterrupt)
        self._partial.unlink(missing_ok=True)


class ShownFrame(Protocol):
    """A camera frame to draw, with what the tracker made of it: a tick's
    :class:`~pbtrack.sim.tick.CameraView`, or what
    :meth:`~pbtrack.tracker.vision.VisionPerception.shown` gives."""

    @property
    def image(self) -> Frame | None: ...
    @property
    def detection(self) -> Blob | None: ...
    @property
    def window(self) -> Window | None: ...
    @property
    def intrinsics(self) -> Intrinsics: ...


def annotate_camera(
    shown: ShownFrame,
    estimate: LosEstimate | None,
    t: float,
    mode: str | None = None,
    truth: tuple[float, float, float, float] | None = None,
    size: tuple[int, int] | None = None,
) -> np.ndarray:
    """The onboard view, optionally scaled to ``size`` (width, height) [px], with what the
    tracker made of it: the predicted detection window (dashed), the detected blob's box and
    centre, the goal's true centre (a ring), the crosshair, and on a translucent band the
    time, the mode, σ̂ against σ and r̂ against r. ``truth`` is (σ [rad], r [m], u, v [px]):
    the true line of sight and range, and where the goal's centre truly projects."""
    frame = shown.image
    assert frame is not None
    h, w = frame.rgb.shape[:2]
    image = (
        frame.rgb.copy()
        if size is None
        else cv2.resize(frame.rgb, size, interpolation=cv2.INTER_LINEAR)
    )
    kx, ky = image.shape[1] / w, image.shape[0] / h

    def px(u: float, v: float) -> tuple[int, int]:
        return round((u + 0.5) * kx - 0.5), round((v + 0.5) * ky - 0.5)

    k = image.shape[1] / 320.0  # sizes are set for a 320-px-wide view
    detection = shown.detection
    arm = max(4, round(8 * k))
    if shown.window is not None and shown.window != (0, h, 0, w):
        top, bottom, left, right = shown.window
        dashed_rectangle(image, (*px(left, top), *px(right - 1, bottom - 1)), WINDOW, 4 * k)
    if detection is not None:
        x, y, bw, bh = detection.bbox
        cv2.rectangle(image, px(x - 2, y - 2), px(x + bw + 1, y + bh + 1), ESTIMATE, 1)
    if image.shape[1] >= 240:  # narrower, the text could not be read (the replay has it)
        _camera_band(image, estimate, t, mode, truth, detection is not None, k)  # over boxes
    cx, cy = px(shown.intrinsics.cx, shown.intrinsics.cy)  # the points over the band
    cv2.line(image, (cx - arm, cy), (cx + arm, cy), WHITE, 1)
    cv2.line(image, (cx, cy - arm), (cx, cy + arm), WHITE, 1)
    if detection is not None:
        cv2.drawMarker(image, px(detection.u, detection.v), ESTIMATE, cv2.MARKER_CROSS, arm, 1)
    if truth is not None and math.isfinite(truth[2]) and math.isfinite(truth[3]):
        cv2.circle(image, px(truth[2], truth[3]), max(3, round(4 * k)), WHITE, 1, cv2.LINE_AA)
    return image


def _camera_band(
    image: np.ndarray,
    estimate: LosEstimate | None,
    t: float,
    mode: str | None,
    truth: tuple[float, float, float, float] | None,
    detected: bool,
    k: float,
) -> None:
    """The onboard view's two lines of text, on a band darkened at the bottom of the view
    (where the robot's own chassis is)."""
    k = min(k, 1.8)  # a bigger view gets bigger text, up to a point
    scale, line, pad = max(0.3, 0.38 * k), round(15 * k), round(5 * k)
    h, w = image.shape[:2]
    darken(image, h - 2 * line - pad, h)
    first = [(f"t {t:6.2f} s  ", WHITE)]
    if mode:
        first.append((mode.upper(), style.mode_rgb(mode, light=True)))
    first.append(("  blob" if detected else "  no blob", ON_BAND if detected else LIGHT))
    spans(image, first, (pad, h - line - pad), scale)
    key = [("vision", ON_BAND), (" / true", LIGHT)]
    spans(image, key, (w - pad - text_width("vision / true", scale), h - line - pad), scale)
    second: list[tuple[str, tuple[int, int, int]]] = []
    if estimate is None:
        second.append(("no estimate: searching", LIGHT))
    else:
        second += [("LOS ", WHITE), (f"{math.degrees(estimate.los):.2f}", ON_BAND)]
        if truth is not None:
            second.append((f" / {math.degrees(truth[0]):.2f}", LIGHT))
        second += [(" deg   r ", WHITE), (f"{estimate.range:.2f}", ON_BAND)]
        if truth is not None:
            second.append((f" / {truth[1]:.2f}", LIGHT))
        second.append((" m", WHITE))
    spans(image, second, (pad, h - pad), scale)


class Strip:
    """σ̂ against σ and r̂ against r up to the current time, as two small plots side by side,
    the time axis out to at most ``duration`` [s], the stretches of search shaded."""

    def __init__(self, width: int, height: int, duration: float = math.inf) -> None:
        self.size = (width, height)
        self._rows = np.empty((256, 6))  # t, σ, σ̂ [deg] (σ unwrapped, σ̂ beside it), r, r̂, search
        self._count = 0
        half = width // 2
        self._panels = (
            _Panel(half, height, "LOS [deg]:", duration),
            _Panel(width - half, height, "range [m]:", duration, floor=0.0),
        )

    def add(
        self, t: float, los: float, los_hat: float, r: float, r_hat: float, search: bool = False
    ) -> None:
        """Add an instant (angles in rad; σ̂ and r̂ nan while there is no estimate;
        ``search``: the tracker is searching)."""
        if self._count == len(self._rows):
            self._rows = np.concatenate((self._rows, np.empty_like(self._rows)))
        sigma = math.degrees(los)
        if self._count:  # unwrapped: continuous through ±180°
            previous = self._rows[self._count - 1, 1]
            sigma += 360.0 * round((previous - sigma) / 360.0)
        sigma_hat = sigma + math.degrees(wrap_to_pi(los_hat - los))
        self._rows[self._count] = (t, sigma, sigma_hat, r, r_hat, float(search))
        self._count += 1

    def draw(self) -> np.ndarray:
        t, sigma, sigma_hat, r, r_hat, search = self._rows[: self._count].T
        searching = search > 0.5
        return np.hstack(
            (
                self._panels[0].draw(t, (sigma, sigma_hat), searching),
                self._panels[1].draw(t, (r, r_hat), searching),
            )
        )


class _Panel:
    """One small line plot, the truth and the estimate against time since 0. Its axes change
    only in whole grid steps; between changes only the newest stretch of line is drawn."""

    GRID, LABEL = (226, 226, 226), (110, 110, 110)
    SHADE = tuple(round(c + 0.8 * (250 - c)) for c in style.mode_rgb("search"))

    def __init__(
        self, width: int, height: int, title: str, duration: float, floor: float | None = None
    ) -> None:
        self.image = np.empty((height, width, 3), np.uint8)
        self._title = title
        self._duration, self._floor = duration, floor
        self._box = (46, width - 12, 20, height - 22)  # left, right, top, bottom [px]
        self._axes: tuple[float, float, float] | None = None  # time span, lo, hi
        self._low, self._high = math.inf, -math.inf
        self._drawn = 0

    def draw(
        self, t: np.ndarray, series: tuple[np.ndarray, np.ndarray], searching: np.ndarray
    ) -> np.ndarray:
        count = len(t)
        for values in series:
            new = values[self._drawn : count]
            new = new[np.isfinite(new)]
            if len(new):
                self._low = min(self._low, float(new.min()))
                self._high = max(self._high, float(new.max()))
        axes = self._axes_now(float(t[-1]) if count else 0.0)
        if axes != self._axes:
            self._axes, start = axes, 0
            self._background()
        else:
            start = max(0, self._drawn - 1)
        left, right, top, bottom = self._box
        span, lo, hi = axes
        u = left + t[start:count] / span * (right - left)
        columns = np.round(u).astype(int)
        for j in np.flatnonzero(searching[start:count]):  # shaded under the lines
            self.image[top + 1 : bottom, columns[max(j - 1, 0)] + 1 : columns[j] + 1] = self.SHADE
        for values, color, width in zip(series[::-1], (ESTIMATE, TRUTH), (3, 1), strict=True):
            v = bottom - (values[start:count] - lo) / (hi - lo) * (bottom - top)
            polylines_finite(self.image, np.column_stack((u, v)), color, width)
        self._drawn = count
        return self.image

    def _axes_now(self, end: float) -> tuple[float, float, float]:
        span = max(5.0, end)
        span = math.ceil(span / nice_step(span, 5)) * nice_step(span, 5)
        span = max(end, min(span, self._duration))  # not past the run's longest
        low, high = (self._low, self._high) if self._low <= self._high else (0.0, 1.0)
        step = nice_step(max(high - low, 1.0), 4)
        lo, hi = math.floor(low / step - 0.1) * step, math.ceil(high / step + 0.1) * step
        if self._floor is not None:
            lo = max(lo, self._floor)  # a range is never negative
        return span, lo, hi

    def _background(self) -> None:
        assert self._axes is not None
        span, lo, hi = self._axes
        panel, (left, right, top, bottom) = self.image, self._box
        panel[:] = style.rgb("#fafafa")
        step = nice_step(hi - lo, 5)
        value = math.ceil(lo / step - 1e-9) * step
        while value <= hi + 1e-9:
            v = round(bottom - (value - lo) / (hi - lo) * (bottom - top))
            cv2.line(panel, (left, v), (right, v), self.GRID, 1)
            words = f"{value:g}"
            text(panel, words, (left - 6 - text_width(words, 0.35), v + 4), 0.35, self.LABEL)
            value += step
        step = nice_step(span, 6)
        value = 0.0
        while value <= span + 1e-9:
            u = round(left + value / span * (right - left))
            cv2.line(panel, (u, top), (u, bottom), self.GRID, 1)
            words = f"{value:g}"
            width = text_width(words, 0.35)
            text(panel, words, (min(u - width // 2, right - width), bottom + 14), 0.35, self.LABEL)
            value += step
        text(panel, "t [s]", (4, bottom + 14), 0.35, self.LABEL)
        cv2.rectangle(panel, (left, top), (right, bottom), (180, 180, 180), 1)
        x = text(panel, self._title, (left, 14), 0.42, TRUTH) + 8
        spans(panel, [("truth", TRUTH), ("   vision's estimate", ESTIMATE)], (x, 14), 0.42)


def _even(n: float) -> int:
    return 2 * max(1, round(n / 2))


class Recording:
    """The sinks that ``--video`` and ``--frames`` ask for, as one context manager.

    A run that fails or is interrupted leaves no MP4 behind (only complete files are kept);
    PNG frames already written stay, each complete.
    """

    STRIP = 190  # the replay's strip of plots [px]

    def __init__(self, out_dir: Path, scenario: Scenario, video: bool, frames: bool) -> None:
        self._writers: list[Mp4Writer] = []
        self._topdown: TopDown | None = None
        self._frames_dir = out_dir / "frames" if frames else None
        self._view = (scenario.camera.height, scenario.camera.width, 3)
        self._count = 0
        fps = scenario.camera.rate_hz
        self._held = held_frames(fps)  # how many times each video writes its closing frame
        self._last: tuple[np.ndarray, ...] = ()  # each video's last frame
        if video:
            size = (scenario.camera.width, scenario.camera.height)
            self._topdown = top = TopDown(scenario)
            height, top_width = top.shape[:2]
            self._onboard = (_even(size[0] * height / size[1]), height)  # the replay's
            self._strip = Strip(self._onboard[0] + top_width, self.STRIP, scenario.world.duration)
            sizes = {
                "camera.mp4": size,
                "topdown.mp4": (top_width, height),
                "replay.mp4": (self._onboard[0] + top_width, height + self.STRIP),
            }
            try:  # each writer as it is made: a Ctrl-C among them leaves none running
                for name, frame_size in sizes.items():
                    self._writers.append(Mp4Writer(out_dir / name, frame_size, fps))
            except BaseException:
                self._close(keep=False)
                raise
        if self._frames_dir is not None:
            self._frames_dir.mkdir(parents=True, exist_ok=True)

    def write(self, frame: FrameContext) -> None:
        annotated = self._draw(frame)
        if self._frames_dir is not None:
            if annotated.shape != self._view:
                raise ValueError(f"frame {self._count}: {annotated.shape}, not {self._view}")
            encoded, png = cv2.imencode(".png", cv2.cvtColor(annotated, cv2.COLOR_RGB2BGR))
            if not encoded:
                raise ValueError(f"frame {self._count} could not be encoded as PNG")
            with atomic_open(self._frames_dir / f"{self._count:06d}.png", "wb") as f:
                f.write(png.tobytes())
        self._count += 1

    def finish(self, ending: Ending) -> None:
        """Each video's end: the final tick where no camera frame showed it, then its last
        frame held (:data:`~pbtrack.output.ending.HOLD`), darkened, under how the run ended."""
        if ending.final is not None and self._writers:
            self._draw(ending.final)
        for writer, last in zip(self._writers, self._last, strict=False):
            closing = closing_frame(last, ending)
            for _ in range(self._held):
                writer.write(closing)

    def _draw(self, frame: FrameContext) -> np.ndarray:
        """The onboard view of ``frame``, annotated; with videos, it goes to camera.mp4, and
        the top view and the replay are drawn and written beside it."""
        view, state, goal, estimate = frame.camera, frame.state, frame.goal, frame.estimate
        distance = math.hypot(goal.x - state.x, goal.y - state.y)
        los = math.atan2(goal.y - state.y, goal.x - state.x)
        truth = (los, distance, frame.record.u_true, frame.record.v_true)
        annotated = annotate_camera(view, estimate, frame.t, frame.mode, truth)
        if self._topdown is not None:
            camera, topdown, replay = self._writers
            camera.write(annotated)
            self._topdown.record(state, goal, frame.mode, frame.decoys)
            guess = estimated_goal(estimate, frame.odometry, state)
            top = self._topdown.draw(
                state, goal, view.pan, guess, frame.t, frame.mode, frame.circles, frame.odometry
            )
            topdown.write(top)
            self._strip.add(
                frame.t,
                los,
                math.nan if estimate is None else estimate.los,
                distance,
                math.nan if estimate is None else estimate.range,
                frame.mode == "search",
            )
            onboard = annotate_camera(view, estimate, frame.t, frame.mode, truth, self._onboard)
            both = np.vstack((np.hstack((onboard, top)), self._strip.draw()))
            replay.write(both)
            self._last = (annotated, top, both)
        return annotated

    def __enter__(self) -> Recording:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._close(keep=exc_type is None)

    def _close(self, keep: bool) -> None:
        """Close every writer; once one fails (or the run did), the others are abandoned."""
        failure: BaseException | None = None
        for writer in self._writers:
            try:
                writer.close(keep=keep and failure is None)
            except BaseException as exc:  # a full disk, or Ctrl-C while the files are finished
                failure = failure or exc
        if failure is not None:
            raise failure
