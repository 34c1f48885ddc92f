"""Vision perception: the onboard camera, colour-blob detection, and the LOS filter.

Each camera frame: point the pan head, render, find the goal's blob, turn its pixel and the
depth under it into a 3-D goal position (pixel ray from the intrinsics, rotated by the
camera's pose, which comes from the odometry and the pan encoder), and from there the LOS
angle and range *from the robot's reference point*. Kalman filters give σ̂, σ̂̇ and r̂ at
every control tick, coasting between frames and through missed detections.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from pbtrack.actuation.base import BaseState
from pbtrack.angles import unwrap_next, wrap_to_pi
from pbtrack.config.schema import Scenario
from pbtrack.env.types import Observation
from pbtrack.perception.blob import Blob
from pbtrack.perception.detector import ScenarioDetector
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.kalman import ConstantRateKalman, FilterHistory
from pbtrack.perception.pixels import (
    apparent_radius,
    blob_interior,
    detection_window,
    in_whole_image,
    off_the_robot,
    project,
)
from pbtrack.sensors.camera import MOUNT_TILT, Camera, Frame, Intrinsics, Window
from pbtrack.sensors.head import tilt_step, tilt_toward
from pbtrack.stopwatch import Stopwatch
from pbtrack.tracker.frames import FrameSeen, Shown
from pbtrack.tracker.identity import StaticObjects, depth_apart, reachable, split_by_depth

GATE_SIGMAS = 6.0
"""A detection whose LOS is farther than this many standard deviations from the filter's
prediction is rejected (not the goal)."""
RANGE_GATE_SIGMAS = 4.0
"""... and, with ``perception.association``, one whose range is farther than this many from
the range filter's (a look-alike nearer or farther along the same LOS)."""
RANGE_ACCEL_NOISE = 0.5
"""Process noise of the range filter [m/s²/√Hz]."""
RELATIVE_ACCEL_NOISE = 1.0
"""Process noise of the goal's acceleration relative to the robot, across the LOS
[m/s²/√Hz]; divided by the range, it adds to ``perception.los_accel_noise``."""
MAX_ELONGATION = 2.2
"""A blob longer than this times its width is not a ball (a half-hidden ball is 2)."""
MAX_FILL = 0.9
"""A blob that fills more than this share of its bounding box is not a ball (a disc fills
π/4 = 0.79 of it, a half-hidden one as much; an upright cylinder's side nearly all)."""
SIZE_RATIO = (0.5, 2.0)
"""A ball's blob radius over the radius a ball of the goal's size has at its distance."""
SIGHTING_WINDOW = 2.0
"""The goal's world velocity is fitted to its measured positions over this long [s]."""


def range_noise(range_: float) -> float:
    """Standard deviation assumed for one range measurement from depth [m]."""
    return 0.05 + 0.03 * range_


def size_range_noise(range_: float, radius_px: float) -> float:
    """... from the apparent size [m]: a quarter of a pixel on the blob's radius."""
    return 0.05 + range_ * 0.25 / max(radius_px, 0.5)


class VisionPerception:
    """The camera pipeline for one run."""

    def __init__(self, scenario: Scenario, stopwatch: Stopwatch | None = None) -> None:
        self._stopwatch = stopwatch or Stopwatch()
        self._scenario = scenario
        self.camera: Camera | None = None  # the robot's, handed over by each observation
        self.intrinsics = Intrinsics.from_config(scenario.camera)
        if not scenario.perception.undistort:  # uncalibrated: the lens taken for a pinhole
            self.intrinsics = replace(self.intrinsics, distortion=None)
        self.frame_every = scenario.world.control_hz // scenario.camera.rate_hz
        p = scenario.perception
        self._detector = ScenarioDetector(scenario, self.intrinsics.fx)
        self._monocular = p.range == "size"
        self._frame_pan = 0.0
        self._los = ConstantRateKalman(p.los_accel_noise)
        self._range = ConstantRateKalman(
            RANGE_ACCEL_NOISE, scenario.robot.max_speed + p.goal_max_speed
        )
        self._dt = 1.0 / scenario.world.control_hz
        camera = scenario.camera
        longest = camera.latency + camera.jitter  # [s]
        self._histories = (
            tuple(
                FilterHistory(k, round(longest / self._dt) + self.frame_every + 2)
                for k in (self._los, self._range)
            )
            if longest > 0.0
            else ()
        )
        self.pan = 0.0
        self.tilt = MOUNT_TILT
        """The tilt head's angle, pitch down [rad] (it moves with ``camera.tilt_rate``)."""
        self.last_detection_time: float | None = None
        self.cue: tuple[float, float] | None = None
        """Where the goal is said to start [m], searched for until it is first seen."""
        self._sightings: deque[tuple[float, float, float]] = deque()
        self.static: StaticObjects | None = None
        """The fixed objects the lidar has seen (``perception.association``; None: not
        kept), handed over by the tracker."""
        self._associates = p.association and p.consistency_gate
        self._range_gate = RANGE_GATE_SIGMAS if self._associates else GATE_SIGMAS
        self._depth_noise = scenario.camera.depth_noise
        self._measured_centre = (math.nan, math.nan)
        self.frames: list[FrameSeen] = []
        self.last_frame: Frame | None = None
        self.last_detection: Blob | None = None
        self.last_window: Window | None = None
        """The detection window of the last frame (top, bottom, left, right) [px], where the
        goal was predicted; None when the whole image was searched."""
        self.whole_frames = False
        """Keep the whole image in ``last_frame`` (for a video) even when only a window of
        it was rendered for detection."""

    # -- the pan-tilt head ---------------------------------------------------------------
    def point(
        self, state: BaseState, sweep: bool, target: tuple[float, float] | None = None
    ) -> None:
        """Move the head one control tick toward ``target`` [m] (the estimated goal when
        None), or sweep: pan toward its bearing, tilt (``camera.tilt_rate``) toward its
        centre's elevation, both rate-limited; a sweep pans on and tilts back to the mount."""
        camera = self._scenario.camera
        step = camera.pan_rate * self._dt
        if target is None and self._los.initialised:
            target = (
                state.x + self._range.value * math.cos(self._los.value),
                state.y + self._range.value * math.sin(self._los.value),
            )
        assert self.camera is not None
        camera_position = self.camera.believed_position()
        if camera.tilt_rate > 0.0:
            self._tilt_toward(camera_position, None if sweep else target)
        if sweep or target is None:
            self.pan += 0.5 * step
            return
        goal_x, goal_y = target
        azimuth = math.atan2(goal_y - camera_position[1], goal_x - camera_position[0])
        error = wrap_to_pi(azimuth - state.yaw - self.pan)
        self.pan += max(-step, min(step, error))

    def _tilt_toward(self, camera: np.ndarray, target: tuple[float, float] | None) -> None:
        """One control tick of the tilt toward the goal's centre above ``target`` [m] (the
        mount's pitch if None), within the head's rate and limits."""
        config = self._scenario.camera
        wanted = MOUNT_TILT
        if target is not None:
            wanted = tilt_toward(camera, target, self._scenario.goal.radius)
        self.tilt = tilt_step(self.tilt, wanted, config.tilt_limits, config.tilt_rate * self._dt)

    def predicted_goal(self, t: float) -> tuple[float, float] | None:
        """Where the goal should be at ``t`` [m], for the search: its last measured position
        moved on (for at most ``perception.search_horizon``) at the world velocity fitted over
        the last ``SIGHTING_WINDOW`` of sightings (held if they span under a quarter of it)."""
        sightings = self._sightings
        if not sightings:
            return self.cue
        t_last, x_last, y_last = sightings[-1]
        if sightings[-1][0] - sightings[0][0] < 0.25 * SIGHTING_WINDOW:
            return x_last, y_last
        ts, xs, ys = (np.array(column) for column in zip(*sightings, strict=True))
        ts = ts - t_last
        vx, vy = (float(np.polyfit(ts, values, 1)[0]) for values in (xs, ys))
        horizon = self._scenario.perception.search_horizon  # None: no bound
        age = t - t_last if horizon is None else min(t - t_last, horizon)  # never seen: cue
        return x_last + vx * age, y_last + vy * age

    def shown(self) -> Shown:
        """The frame taken last, as a video draws it."""
        return Shown(self.last_frame, self.last_detection, self.last_window, self.intrinsics)

    def time_since_detection(self, t: float) -> float:
        """Time since the goal was last seen [s] (since the start, if never)."""
        return t - (self.last_detection_time or 0.0)

    # -- one control tick ----------------------------------------------------------------
    def observe(self, observation: Observation) -> LosEstimate | None:
        """σ̂, σ̂̇, r̂ at the observation's time; None until the goal has been seen once."""
        t, state = observation.t, observation.odometry
        assert observation.camera is not None
        self.camera = observation.camera
        # σ̈ is the two bodies' relative lateral acceleration over the range: near the goal
        # the LOS can turn fast, and the filter must expect it (or its gate rejects the goal)
        near = (
            RELATIVE_ACCEL_NOISE / max(self._range.value, 0.5) if self._range.initialised else 0.0
        )
        los_noise = math.hypot(self._scenario.perception.los_accel_noise, near)
        self._los.predict(t, los_noise)
        self._range.predict(t)
        for history, noise in zip(self._histories, (los_noise, None), strict=False):
            history.record(t, noise)
        accepted = False
        if observation.frame_due:
            taken, state = observation.capture()
            self._frame_pan = self.pan if observation.frame_pan is None else observation.frame_pan
            late = taken < t and self._scenario.perception.latency_compensation
            if late and all(h.rewind(taken) for h in self._histories):
                accepted = self._frame(taken, state, taken)  # fused when it was taken
                for history in self._histories:
                    history.replay()
            else:
                accepted = self._frame(t, state, taken)
        if not self._los.initialised:
            return None
        range_ = max(self._range.value, 0.0)
        return LosEstimate(self._los.value, self._los.rate, range_, accepted, self._range.value_std)

    def _frame(self, t: float, state: BaseState, taken: float) -> bool:
        """Render, detect and fuse the frame due now, taken at ``taken`` [s] from the robot's
        ``state`` then, as a measurement at ``t`` [s] (the filter is as it was then)."""
        watch = self._stopwatch
        watch.lap("perception")
        camera = self.camera
        assert camera is not None
        pose = camera.frame_pose()
        frame, window, candidates, rendered = self._look(t, state, pose)
        watch.lap("detect")
        detection, accepted, measured = self._fuse(t, state, frame, candidates)
        los_measured, range_depth, range_size = measured
        self.frames.append(
            FrameSeen(
                taken,
                len(candidates),
                detection is not None,
                accepted,
                detection.u if detection else math.nan,
                detection.v if detection else math.nan,
                float(detection.area) if detection else 0.0,
                range_depth,
                range_size,
                los_measured,
                self._frame_pan,
                rendered / (self.intrinsics.width * self.intrinsics.height),
                frame.position,
                frame.rotation,
            )
        )
        if self.whole_frames and not frame.whole:  # for the video: what the camera sees
            watch.lap("evaluation")
            frame = camera.render(None, pose, meter=False)
            watch.lap("video")
        self.last_frame, self.last_detection = frame, detection if accepted else None
        self.last_window = window
        return accepted

    def _look(
        self, t: float, state: BaseState, pose: tuple[np.ndarray, np.ndarray]
    ) -> tuple[Frame, Window | None, list[Blob], int]:
        """Render the window around the predicted blob (or the whole image) and find the
        candidates in it, the whole image next where the window has none: the frame, the
        window, the candidates best first and the pixels rendered."""
        camera, watch = self.camera, self._stopwatch
        assert camera is not None
        predicted = self._predicted_pixel(pose, state)
        tracking = predicted is not None and self.time_since_detection(t) <= 0.5
        window = None
        if tracking and self._scenario.perception.detection_window:
            assert predicted is not None
            window = detection_window(self.intrinsics, predicted)
        narrow = window is not None and self._scenario.camera.render_window
        frame = camera.render(window if narrow else None, pose)
        watch.lap("render")
        rendered = frame.rgb.shape[0] * frame.rgb.shape[1]
        candidates = self._detect(frame, predicted, window) if window else []
        if not candidates:
            if not frame.whole:  # not in the window: render the whole image
                watch.lap("detect")
                frame = camera.render(None, pose)
                watch.lap("render")
                rendered += frame.rgb.shape[0] * frame.rgb.shape[1]
            candidates = self._detect(frame, self._search_prior(pose, state, t, predicted), None)
        return frame, window, candidates, rendered

    def _fuse(
        self, t: float, state: BaseState, frame: Frame, candidates: list[Blob]
    ) -> tuple[Blob | None, bool, tuple[float, float, float]]:
        """Fold in the best-scoring candidate that the filter's gate admits: the detection
        (the best candidate when none is admitted), whether it was, and its measured LOS
        and ranges (by depth, by size; NaN when none was)."""
        accepted = False
        measured_then = (math.nan, math.nan, math.nan)
        detection = candidates[0] if candidates else None
        for candidate in self._judged(candidates, frame, state):
            measured = self._measure(candidate, frame, state)
            if self._associates and not self._may_be_goal(t):
                continue
            if self._fold_in(t, measured[0], measured[1], candidate.radius):
                detection, accepted = candidate, True
                measured_then = measured
                self.last_detection_time = t
                self._remember(t, *self._measured_centre)
                break
        return detection, accepted, measured_then

    def _judged(self, candidates: list[Blob], frame: Frame, state: BaseState) -> Iterator[Blob]:
        """The candidates that could be the goal's ball (all of them without
        ``perception.consistency_gate``), best first; with ``perception.association``, a
        blob of its own pixels whose depths fall in two classes apart is two things, and
        its parts are judged in its place."""
        if not self._scenario.perception.consistency_gate:
            yield from candidates
            return
        for candidate in candidates:
            parts = [candidate]
            if self._associates and candidate.own_pixels and not self._monocular:
                values = frame.depth_at(candidate.rows, candidate.cols)
                inside = frame.depth_at(*blob_interior(candidate))
                apart = depth_apart(inside, self._scenario.goal.radius, self._depth_noise)
                parts = split_by_depth(candidate, values, inside, apart) or parts
            yield from (part for part in parts if self._plausible(part, frame, state))

    def _may_be_goal(self, t: float) -> bool:
        """Whether the centre just measured may be the goal's: not inside a fixed object,
        and, on a (re)acquisition, where the goal could have gone since it was last seen
        (or since the start, from its cue)."""
        x, y = self._measured_centre
        if self.static is not None and self.static.holds(x, y):
            return False
        p = self._scenario.perception
        if self._los.initialised and self.time_since_detection(t) <= p.search_after:
            return True  # tracking: the filter's gates judge it
        if self._sightings:
            seen_t, *seen = self._sightings[-1]
        elif self.cue is not None:
            seen_t, seen = 0.0, list(self.cue)
        else:
            return True
        return reachable((x, y), (seen[0], seen[1]), t - seen_t, p.goal_max_speed)

    def _search_prior(
        self,
        pose: tuple[np.ndarray, np.ndarray],
        state: BaseState,
        t: float,
        predicted: tuple[float, float, float] | None,
    ) -> tuple[float, float, float] | None:
        """Where to expect the goal in a search of the whole image: the filter's prediction,
        or, with ``perception.consistency_gate``, on a first sighting or after
        ``search_after`` without one, where the goal should be by now (its announced start,
        or its last sightings moved on): the blob nearest it is preferred (a gated
        acquisition, not the first blob that scores)."""
        if not self._scenario.perception.consistency_gate:
            return predicted
        lost = self.time_since_detection(t) > self._scenario.perception.search_after
        if predicted is not None and not lost:
            return predicted
        where = self.predicted_goal(t)
        if where is None:
            return predicted
        point = np.array([where[0], where[1], self._scenario.goal.radius])
        return self._project(pose, point) or predicted

    def _remember(self, t: float, x: float, y: float) -> None:
        sightings = self._sightings
        if sightings and t - sightings[-1][0] > self._scenario.perception.search_after:
            sightings.clear()  # a new track: the old one says nothing of the goal's velocity
        sightings.append((t, x, y))
        while t - sightings[0][0] > SIGHTING_WINDOW:
            sightings.popleft()

    def _detect(
        self,
        frame: Frame,
        predicted: tuple[float, float, float] | None,
        window: Window | None,
    ) -> list[Blob]:
        """Blobs in the whole frame (``window`` None: only whole frames are searched so), or
        in ``window`` (top, bottom, left, right) [px] of the frame, in the whole image's pixel
        coordinates."""
        top, bottom, left, right = window or frame.window
        rows = slice(top - frame.window[0], bottom - frame.window[0])
        cols = slice(left - frame.window[2], right - frame.window[2])
        prior = (predicted[0] - left, predicted[1] - top, predicted[2]) if predicted else None
        depth = None if self._monocular else frame.depth[rows, cols]
        found = self._detector.detect(frame.rgb[rows, cols], depth, prior)
        if window is None:  # a whole frame: its coordinates are the whole image's
            return found
        return in_whole_image(found, (top, bottom, left, right))

    def _nearest_depth(self, blob: Blob, frame: Frame, state: BaseState) -> float | None:
        """The nearest valid depth on the blob [m] (a real sensor's depth has holes); None
        when monocular (no depth is read) or when no pixel has one."""
        if self._monocular:
            return None
        rows, cols = blob.rows, blob.cols
        if self._scenario.perception.depth_from == "interior":
            rows, cols = blob_interior(blob)
        depths = frame.depth_at(rows, cols)
        if not blob.own_pixels:  # a detector's disc or box: not what shows the robot itself
            base = (state.x, state.y, state.yaw)
            depths = depths[off_the_robot(rows, cols, depths, frame, self.intrinsics, base)]
        depths = depths[np.isfinite(depths)]
        return float(np.min(depths)) if depths.size else None

    def _plausible(self, blob: Blob, frame: Frame, state: BaseState) -> bool:
        """Whether a blob could be the goal's ball: not much longer than wide, not filling its
        bounding box, and as big as a ball of the goal's radius at its distance (its depth,
        or the range estimate when monocular). A blob cut by the image's edge is not judged,
        nor the fill of one under 8 px across."""
        x, y, w, h = blob.bbox
        top, bottom, left, right = frame.window
        if x <= left or y <= top or x + w >= right or y + h >= bottom:
            return True
        if min(w, h) >= 4 and max(w, h) > MAX_ELONGATION * min(w, h):
            return False
        if min(w, h) >= 8 and blob.area > MAX_FILL * w * h:
            return False
        distance = blob.range
        nearest = None if distance is not None else self._nearest_depth(blob, frame, state)
        if nearest is not None:
            distance = nearest + self._scenario.goal.radius
        elif distance is None and self._monocular and self._range.initialised:
            distance = max(self._range.value, 0.5)
        if distance is None or blob.radius < 2.0:
            return True
        ratio = blob.radius * distance / (self.intrinsics.fx * self._scenario.goal.radius)
        return SIZE_RATIO[0] <= ratio <= SIZE_RATIO[1]

    def _fold_in(
        self, t: float, los_measured: float, range_measured: float, radius_px: float
    ) -> bool:
        noise = self._scenario.perception.los_noise
        range_std = (
            size_range_noise(range_measured, radius_px)
            if self._monocular
            else range_noise(range_measured)
        )
        lost_for = self.time_since_detection(t)
        if not self._los.initialised or lost_for > self._scenario.perception.search_after:
            # (re)acquisition: start afresh from this measurement
            self._los.reset(t, los_measured, noise, 0.0, 0.2)
            self._range.reset(t, range_measured, range_std, 0.0, 1.0)
            return True
        los_measured = unwrap_next(self._los.value, los_measured)
        if self._los.innovation_sigmas(los_measured, noise) > GATE_SIGMAS:
            return False
        if (  # with the consistency gate, the range must agree too: a pillar in front is not it
            self._scenario.perception.consistency_gate
            and self._range.innovation_sigmas(range_measured, range_std) > self._range_gate
        ):
            return False
        self._los.update(los_measured, noise)
        self._range.update(range_measured, range_std)
        return True

    def _measure(
        self, detection: Blob, frame: Frame, state: BaseState
    ) -> tuple[float, float, float]:
        """LOS [rad, wrapped] and range [m] from the robot, and the range from apparent size."""
        intrinsics = self.intrinsics
        radius = self._scenario.goal.radius
        optical = intrinsics.ray(*intrinsics.undistort(detection.u, detection.v))  # calibrated
        ray = frame.rotation @ optical
        direction = ray / np.linalg.norm(ray)
        range_size = intrinsics.fx * radius / max(detection.radius, 0.5)
        nearest = (
            None if detection.range is not None else self._nearest_depth(detection, frame, state)
        )
        if detection.range is not None:  # the detector's own
            centre = frame.position + direction * detection.range
        elif nearest is None:  # from the apparent size
            centre = frame.position + direction * (
                intrinsics.fx * radius / max(apparent_radius(detection), 0.5)
            )
        else:  # nearest surface along the optical axis, as a distance along the centre ray
            distance = nearest * float(np.linalg.norm(optical))
            centre = frame.position + direction * (distance + radius)
        self._measured_centre = (float(centre[0]), float(centre[1]))
        los = math.atan2(centre[1] - state.y, centre[0] - state.x)  # (9)
        return los, math.hypot(centre[0] - state.x, centre[1] - state.y), range_size

    def _predicted_pixel(
        self, pose: tuple[np.ndarray, np.ndarray], state: BaseState
    ) -> tuple[float, float, float] | None:
        """Where the filter expects the goal from the camera at ``pose``: (u, v, radius) [px]."""
        if not self._los.initialised:
            return None
        r, los = self._range.value, self._los.value
        point = np.array(
            [state.x + r * math.cos(los), state.y + r * math.sin(los), self._scenario.goal.radius]
        )
        return self._project(pose, point)

    def _project(
        self, pose: tuple[np.ndarray, np.ndarray], point: np.ndarray
    ) -> tuple[float, float, float] | None:
        return project(
            pose, point, self.intrinsics, self._scenario.camera.near, self._scenario.goal.radius
        )
