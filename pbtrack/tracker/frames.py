"""What the camera pipeline made of a frame: records for evaluation and for drawing."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pbtrack.perception.blob import Blob
from pbtrack.sensors.camera import Frame, Intrinsics, Window


@dataclass(frozen=True, slots=True)
class FrameSeen:
    """What perception made of one camera frame (no truth: evaluation adds it)."""

    t: float
    candidates: int  # blobs of the goal's colour found
    detected: bool  # a blob was found
    accepted: bool  # ... and taken as a measurement of the goal
    u: float  # blob centroid [px] (nan if none)
    v: float
    area: float  # [px]
    range_depth: float  # range from the depth buffer [m]
    range_size: float  # range from the blob's apparent size [m]
    los_measured: float  # [rad]
    pan: float  # pan-joint angle [rad]
    rendered: float  # pixels rendered for detection, over the whole image's
    position: np.ndarray  # the camera's optical centre when the frame was taken [m], believed
    rotation: np.ndarray  # world-from-optical rotation then, believed (from the odometry)


@dataclass(frozen=True, slots=True)
class Shown:
    """The frame taken last, as a video draws it: its pixels, the blob taken for the goal,
    the window looked in first, and the calibration."""

    image: Frame | None
    detection: Blob | None
    window: Window | None
    intrinsics: Intrinsics
