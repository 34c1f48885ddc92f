"""Vision perception: the onboard camera, colour-blob detection, and the LOS filter.

Each camera frame: point the pan head, render, find the goal's blob, turn its pixel and the depth
under it into a 3-D goal position (the pixel's ray, rotated by the camera's pose from odometry and
pan encoder), and from there the LOS angle and range *from the robot's reference point*. Kalman
filters give σ̂, σ̂̇ and r̂ each tick, coasting between frames and through missed detections.
"""

from __future__ import annotations

import math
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
    NearestDepths,
    apparent_radius,
    detection_window,
    in_whole_image,
    project,
)
from pbtrack.sensors.camera import MOUNT_TILT, Camera, Frame, Intrinsics, Window
from pbtrack.sensors.head import tilt_step, tilt_toward
from pbtrack.stopwatch import Stopwatch
from pbtrack.tracker.frames import FrameSeen, Shown
from pbtrack.tracker.identity import Sightings, StaticObjects, Together, reachable, split_blob
from pbtrack.tracker.shape import JUDGED_RADIUS, ball_sized, cut, round_shape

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
SIGHTING_WINDOW = 2.0
"""The goal's world velocity is fitted to its measured positions over this long [s]."""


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
        kept = round(longest / self._dt) + self.frame_every + 2  # [ticks]
        late = (self._los, self._range) if longest > 0.0 else ()  # kept for late frames
        self._histories = tuple(FilterHistory(k, kept) for k in late)
        self.pan = 0.0
        self.tilt = MOUNT_TILT
        """The tilt head's angle, pitch down [rad] (it moves with ``camera.tilt_rate``)."""
        self.last_detection_time: float | None = None
        self.cue: tuple[float, float] | None = None
        """Where the goal is said to start [m], searched for until it is first seen."""
        self._sightings = Sightings(SIGHTING_WINDOW, p.search_after)
        self.static: StaticObjects | None = None
        """The fixed objects the lidar has seen (``perception.association``; None: not
        kept), handed over by the tracker."""
        self._associates = p.association and p.consistency_gate
        self._twins = self._associates and p.twins
        self._range_gate = RANGE_GATE_SIGMAS if self._associates else GATE_SIGMAS
        self._depth_noise = scenario.camera.depth_noise
        self._measured_centre = (math.nan, math.nan)
        interior = p.depth_from == "interior"
        self._nearest = NearestDepths(self.intrinsics, interior)  # this frame's candidates'
        self._together = Together(SIGHTING_WINDOW, p.goal_max_speed)
        self._merged: set[int] = set()  # ids of this frame's blobs that are two balls in one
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
        if not self._sightings.seen:
            return self.cue  # never seen
        return self._sightings.predicted(t, self._scenario.perception.search_horizon)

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
        """Fold in the candidate that the filters' gates admit: the first in the detector's
        order; with ``perception.twins`` while tracking, the one :class:`Together` chooses
        (none: coast). The detection (the best candidate when none is admitted), whether
        it was, and its measured LOS and ranges (by depth, by size; else NaN)."""
        admitted: list[tuple[bool, float, Blob, tuple[float, ...], tuple[float, float]]] = []
        seen: list[tuple[float, float]] = []  # the centres of ball-sized blobs: look-alikes
        tracking = not self._restarts(t)
        self._merged.clear()
        self._nearest.clear()
        for candidate in self._judged(candidates, frame, state, tracking):
            measured = self._measure(candidate, frame, state)
            if self._associates and not self._may_be_goal(t):
                continue
            small = candidate.radius < JUDGED_RADIUS  # noise, under a noisy sensor
            seen += [] if small else [self._measured_centre]
            cost = self._gate(t, measured[0], measured[1], candidate.radius)
            if cost is not None:  # ball-sized first, then by the filters' innovations
                admitted.append((small, cost, candidate, measured, self._measured_centre))
                if not self._twins or cost < 0.0:  # the first admitted, or a (re)start
                    break
        if not admitted:
            return (candidates[0] if candidates else None), False, (math.nan,) * 3
        admitted.sort(key=lambda item: item[:2])
        index: int | None = 0
        if self._twins and tracking:
            r, los = self._range.value, self._los.value
            goal = (state.x + r * math.cos(los), state.y + r * math.sin(los))
            merged = [id(item[2]) in self._merged for item in admitted]
            index = self._together.choose(t, goal, [a[4] for a in admitted], merged, seen)
        if index is None:  # the goal or its twin: coast, the goal still in sight
            self.last_detection_time = t
            return admitted[0][2], False, (math.nan,) * 3
        _, _, detection, measured, centre = admitted[index]
        self._fold_in(t, measured[0], measured[1], detection.radius)
        self.last_detection_time = t
        self._sightings.remember(t, *centre)
        return detection, True, measured

    def _judged(
        self, candidates: list[Blob], frame: Frame, state: BaseState, tracking: bool
    ) -> Iterator[Blob]:
        """The candidates that could be the goal's ball (all of them without
        ``perception.consistency_gate``), best first; with ``perception.association``, a
        blob of its own pixels that is two things (:func:`split_blob`) is judged by its
        parts."""
        if not self._scenario.perception.consistency_gate:
            yield from candidates
            return
        for candidate in candidates:
            parts = [candidate]
            if self._associates and candidate.own_pixels and not self._monocular:
                values = frame.depth_at(candidate.rows, candidate.cols)
                inside = frame.depth_at(*candidate.interior)
                ball = (self._scenario.goal.radius, self.intrinsics.fx, self._depth_noise)
                parts = split_blob(candidate, values, inside, ball, tracking and self._twins)
                if not parts:  # two balls, one behind the other: neither can be measured
                    self._merged.add(id(candidate))
                    parts = [candidate]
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
        if self._sightings.seen:
            seen_t, *seen = self._sightings.seen[-1]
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
        """The nearest valid depth on the blob [m] (:func:`nearest_depth`); None when
        monocular (no depth is read)."""
        if self._monocular:
            return None
        return self._nearest.of(blob, frame, (state.x, state.y, state.yaw))

    def _plausible(self, blob: Blob, frame: Frame, state: BaseState) -> bool:
        """Whether a blob could be the goal's ball: :func:`round_shape`, and as big as a ball
        of the goal's radius at its distance (its depth, or the range estimate when
        monocular). A blob cut by the image's edge is not judged."""
        if cut(blob, frame.window):
            return True
        if not round_shape(blob):
            return False
        distance = blob.range
        nearest = None if distance is not None else self._nearest_depth(blob, frame, state)
        if nearest is not None:
            distance = nearest + self._scenario.goal.radius
        elif distance is None and self._monocular and self._range.initialised:
            distance = max(self._range.value, 0.5)
        if distance is None or blob.radius < JUDGED_RADIUS:
            return True
        return ball_sized(blob.radius, distance, self.intrinsics.fx, self._scenario.goal.radius)

    def _noises(self, range_measured: float, radius_px: float) -> tuple[float, float]:
        """The standard deviations of one LOS [rad] and one range [m] measurement: from
        depth, 5 cm + 3 % of the range; from the apparent size, a quarter of a pixel on the
        blob's radius."""
        if self._monocular:
            range_std = 0.05 + range_measured * 0.25 / max(radius_px, 0.5)
        else:
            range_std = 0.05 + 0.03 * range_measured
        return self._scenario.perception.los_noise, range_std

    def _restarts(self, t: float) -> bool:
        """Whether a measurement now (re)starts the filters: never seen, or lost too long."""
        lost_for = self.time_since_detection(t)
        return not self._los.initialised or lost_for > self._scenario.perception.search_after

    def _gate(
        self, t: float, los_measured: float, range_measured: float, radius_px: float
    ) -> float | None:
        """None where the filters' gates reject the measurement; else its squared
        innovations in σ summed (LOS, and range under the consistency gate), −1 where it
        would (re)start them."""
        if self._restarts(t):
            return -1.0
        los_noise, range_std = self._noises(range_measured, radius_px)
        los_sigmas = self._los.innovation_sigmas(
            unwrap_next(self._los.value, los_measured), los_noise
        )
        if los_sigmas > GATE_SIGMAS:
            return None
        if not self._scenario.perception.consistency_gate:
            return los_sigmas**2
        range_sigmas = self._range.innovation_sigmas(range_measured, range_std)
        if range_sigmas > self._range_gate:  # a pillar in front is not it
            return None
        return los_sigmas**2 + range_sigmas**2

    def _fold_in(
        self, t: float, los_measured: float, range_measured: float, radius_px: float
    ) -> None:
        """Fold in a measurement that :meth:`_gate` admitted."""
        noise, range_std = self._noises(range_measured, radius_px)
        if self._restarts(t):  # (re)acquisition: start afresh from this measurement
            self._los.reset(t, los_measured, noise, 0.0, 0.2)
            self._range.reset(t, range_measured, range_std, 0.0, 1.0)
            return
        self._los.update(unwrap_next(self._los.value, los_measured), noise)
        self._range.update(range_measured, range_std)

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
