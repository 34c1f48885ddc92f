"""The ``perception`` and ``lidar`` sections."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import (
    Field,
    StrictBool,
)

from pbtrack.config.primitives import Duration, Length, NonNegativeFloat, Section, _real, angle


class PerceptionConfig(Section):
    mode: Literal["oracle", "vision"] = "oracle"
    """``oracle``: σ, σ̇ and range from ground truth (assumption A4); ``vision``: the camera."""
    detector: Annotated[str, Field(min_length=1, max_length=200)] = "hsv_blob"
    """The goal detector of ``vision``: ``hsv_blob`` (pbtrack's own), a registered name
    (``pbtrack.register("detector", ...)``, a ``pbtrack.detectors`` entry point), or
    ``module:attribute`` naming a factory that ``detector_options`` are passed to; see
    docs/user-guide.md."""
    detector_options: dict[str, Any] = {}
    """Keyword arguments of the detector's factory (``hsv_blob`` takes its own from this
    section and the goal's colour)."""

    hue_tolerance: _real(gt=0.0, le=90.0) = 10.0
    """Half-width of the accepted hue band around the goal's hue [OpenCV hue units, 0–180]."""
    min_saturation: Annotated[int, Field(strict=True, ge=0, le=255)] = 120
    """Least saturation of a goal pixel [0–255]."""
    min_value: Annotated[int, Field(strict=True, ge=0, le=255)] = 60
    """Least brightness of a goal pixel [0–255]."""
    min_area: Annotated[int, Field(strict=True, ge=1)] = 4
    """Smallest blob kept [px]; at most the image's pixel count."""
    los_noise: _real(gt=0.0, le=math.pi) = math.radians(0.1)
    """Standard deviation of one LOS measurement, for the filter [rad]."""
    los_accel_noise: _real(gt=0.0, le=1000.0) = 0.2
    """Process noise of the LOS filter: white LOS acceleration density [rad/s²/√Hz]."""
    range: Literal["depth", "size"] = "depth"
    """Where the range comes from: ``depth``, the camera's depth image (RGB-D); ``size``,
    the blob's apparent size against the goal's known radius (monocular: no depth is read,
    detectors get None)."""
    depth_from: Literal["blob", "interior"] = "interior"
    """Which of the detection's pixels give its nearest depth: ``interior``, those off its
    rim (the rim's anti-aliased pixels can show the ground in front of the ball and bias the
    range short near the goal); ``blob``, all of them (the behaviour before the default
    changed)."""
    consistency_gate: StrictBool = True
    """Take only blobs that could be the goal's ball: not elongated, not filling their box
    (a disc fills π/4 of it), of the size a ball of its radius has at the blob's depth (the
    range estimate when monocular), and at a range the range filter admits; on a first
    sighting or a reacquisition, prefer the blob nearest where the goal should be. False:
    the best-scoring blob the LOS filter admits (a same-hue look-alike can take the
    track)."""
    association: StrictBool = True
    """Keep the goal's identity among look-alikes (``consistency_gate`` on): a blob inside a
    lidar circle that has stood still is not the goal, nor is that circle dropped from the
    obstacles as the goal's; a reacquisition takes only a blob the goal could have reached
    since it was last seen (at ``goal_max_speed``); a blob of the goal's colour that fails
    the ball's shape is split by depth and its parts judged. False: none of these (a look-
    alike can take the track, and the robot drives into it)."""
    twins: StrictBool = True
    """With ``association``, keep the goal's identity beside a twin too: the other blobs that
    could be the goal followed in the world as look-alikes, the filters coasting while one
    is together with the goal, the admitted blob nearest the prediction taken (not the
    detector's best), a blob of two balls side by side parted into two discs. False: the
    detector's best admitted blob taken (a twin beside the goal can take the track)."""
    undistort: StrictBool = True
    """Undo the lens with ``camera.distortion`` (a calibrated camera); false: take the
    pixels as a pinhole's (an uncalibrated lens)."""
    latency_compensation: StrictBool = True
    """Fuse each frame's measurement at its capture time (the filter rewound and brought
    forward again); false: as if it were taken when it arrives."""
    detection_window: StrictBool = True
    """Look for the goal first in a window around its predicted pixel (4× its predicted
    radius each way, at least 24 px), and in the whole image only if it is not there."""
    goal_max_speed: _real(gt=0.0, le=100.0) = 2.0
    """The fastest the tracker expects the goal to move [m/s]: the range filter's rate is
    held within ``robot.max_speed`` plus this (a range cannot close faster than both can
    move, so one wrong depth cannot set it coasting into a capture that is not there). A
    goal whose motion is faster at any time of the run (measured from its positions) is
    refused at load."""
    search_after: Duration = 1.5
    """After this long without a detection the robot searches [s]."""
    search_horizon: Duration | None = 5.0
    """The search drives to where the goal would be at most this long after its last
    sighting [s] (a goal gone for longer has stopped: it hides); none: as far as its fitted
    velocity carries it, however long it has been gone."""
    lost_after: Duration = 30.0
    """After this long without a detection the run ends as ``lost`` [s]."""


class LidarConfig(Section):
    rays: Annotated[int, Field(strict=True, ge=8, le=20_000)] = 360
    """Rays per scan."""
    fov: angle(gt=0.0, le=2 * math.pi + 1e-9) = 2 * math.pi
    """Angular field of the scan, centred on the robot's heading [rad]."""
    range: Length = 8.0
    """Longest range, the paper's view range R_view [m]."""
    rate_hz: Annotated[int, Field(strict=True, gt=0, le=1000)] = 10
    """Scans per second [Hz]; must divide world.control_hz."""
    noise: NonNegativeFloat = 0.01
    """Standard deviation of the range noise [m]."""
