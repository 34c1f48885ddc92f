"""The ``camera`` section: the image, the head, the lens, the sensor and the delays."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import (
    Field,
    StrictBool,
    model_validator,
)

from pbtrack.config.primitives import (
    MAX_TURN_RATE,
    Angle,
    Finite,
    KeyedError,
    Length,
    Section,
    TurnRate,
    _real,
    angle,
)


class CameraNoise(Section):
    shot: _real(ge=0.0, le=1.0) = 0.0
    """Shot noise: σ at full intensity, in linear intensity (σ² grows with the signal)."""
    read: _real(ge=0.0, le=1.0) = 0.0
    """Read noise: σ at every intensity, in linear intensity."""


MOUNT_TILT = 0.2617994
"""The camera's pitch down on its mount [rad] (15°, urdf/husky.urdf's ``camera_joint``): the
tilt of a fixed head, and where a pan-tilt head's tilt is measured from."""

REALISTIC_CAMERA: dict[str, Any] = {
    "noise": {"shot": 0.02, "read": 0.005},
    "jpeg_quality": 85,
    "distortion": [-0.1, 0.02, 0.0, 0.0, 0.0],
    "latency": 0.06,
    "jitter": 0.01,
    "drop_rate": 0.02,
    "depth_noise": 0.0015,
    "exposure": 0.01,
}
"""``camera.preset: realistic``: a small USB or RGB-D camera on a robot. Sensor noise of a
small CMOS sensor, a JPEG stream at 85, a mild wide-angle barrel, 60 ms from exposure to
the tracker with 10 ms of jitter, 2 % of frames lost, depth σ = 1.5 mm · d² [m] (6 mm at
2 m, 2.4 cm at 4 m, as a structured-light sensor), and a 10 ms exposure (motion blur)."""


class CameraConfig(Section):
    preset: Literal["ideal", "realistic"] = "ideal"
    """``realistic`` sets every defect key not written to :data:`REALISTIC_CAMERA`'s value
    (see docs/user-guide.md); ``ideal`` leaves them at their defaults (none)."""
    width: Annotated[int, Field(strict=True, ge=16, le=4096)] = 320
    """Image width [px]."""
    height: Annotated[int, Field(strict=True, ge=16, le=4096)] = 240
    """Image height [px]."""
    hfov: angle(gt=0.05, lt=3.0) = math.radians(60.0)
    """*Horizontal* field of view [rad]; the vertical one follows from the aspect ratio."""
    near: Length = 0.05
    """Near clipping distance [m]; less than ``far``."""
    far: Length = 60.0
    """Far clipping distance [m]: nothing farther is seen."""
    rate_hz: Annotated[int, Field(strict=True, gt=0, le=1000)] = 15
    """Frame rate [Hz]; must divide world.control_hz."""
    renderer: Literal["tiny", "egl"] = "tiny"
    """``tiny``: PyBullet's CPU TinyRenderer; ``egl``: its EGL plugin (GPU), where available."""
    render_window: StrictBool = True
    """While tracking, render only the detection window around the predicted blob (see
    ``perception.detection_window``), and the whole image only when the goal is not found
    there. TinyRenderer's cost falls with the pixel count; the window's pixels are the whole
    image's. Needs ``perception.detection_window``."""
    pan_rate: TurnRate = 3.0
    """Fastest pan-joint rate [rad/s]."""
    tilt_rate: _real(ge=0.0, le=MAX_TURN_RATE) = 1.0
    """Fastest tilt rate of the pan-tilt head [rad/s]; the tracker tilts the camera to keep
    the goal centred vertically (a far goal under a narrow field of view stays in it). 0:
    the tilt is fixed at the mount's 15° down."""
    tilt_limits: Annotated[
        tuple[angle(ge=-1.5, le=1.5), angle(ge=-1.5, le=1.5)], Field(strict=False)
    ] = (-0.35, 0.8)
    """The tilt head's range as pitch down [rad], (highest, lowest): −20° to 46°; it holds
    the mount's 15°."""
    exposure: _real(ge=0.0, le=0.1) = 0.0
    """Exposure time [s]: each frame integrates the scene over the exposure, centred on the
    frame's time (motion blur from the camera's own motion and the goal's). 0: instantaneous."""
    latency: _real(ge=0.0, le=2.0) = 0.0
    """Time from a frame's capture to its delivery to the tracker [s], rounded to control
    ticks; the tracker fuses it at its capture time (``perception.latency_compensation``)."""
    jitter: _real(ge=0.0, le=1.0) = 0.0
    """Extra delivery delay, uniform in [0, jitter] per frame [s], seeded; a frame that
    arrives after a later one is dropped."""
    drop_rate: _real(ge=0.0, lt=1.0) = 0.0
    """Share of frames that never arrive, drawn per frame from the seed."""
    distortion: (
        Annotated[tuple[Finite, Finite, Finite, Finite, Finite], Field(strict=False)] | None
    ) = None
    """Lens distortion, OpenCV's (k1, k2, p1, p2, k3), applied to the image; the tracker
    undistorts with it (its calibration). None: an ideal pinhole."""
    gain: _real(gt=0.0, le=100.0) = 1.0
    """Exposure times gain: scales the linear intensity before the noise (saturating at 1)."""
    auto_exposure: StrictBool = True
    """Adjust the gain frame by frame (on top of ``gain``) so that the middle of the image
    (its central half each way, less the pixels the scene clips, as a white sky) reads
    mid-grey (0.18 linear): metered on each whole image rendered, applied from the next
    frame, at most ×2 or ÷2 a frame and within 1/16–16. On by default, as on a real camera:
    it rescues a dark scene and leaves the default light's runs as they are; false: the
    gain is ``gain`` alone."""
    jpeg_quality: Annotated[int, Field(strict=True, ge=1, le=100)] | None = None
    """JPEG-compress each image at this quality (1–100), as a compressed stream; None: raw."""
    depth_noise: _real(ge=0.0, le=1.0) = 0.0
    """Depth noise of an RGB-D camera: σ = depth_noise · d² [1/m] (structured light), seeded
    per frame."""
    noise: CameraNoise | None = None
    """The image sensor's noise, in linear intensity [0, 1], seeded per frame from ``seed``;
    none by default (an ideal image). E.g. ``{shot: 0.02, read: 0.005}``."""
    initial_pan: Angle | Literal["goal"] = "goal"
    """Pan angle at the start [rad], or ``goal``: pointed at the goal, as a tracker is
    started with its target in view. Otherwise the robot searches for it first."""

    @model_validator(mode="before")
    @classmethod
    def _preset(cls, data: object) -> object:
        if isinstance(data, dict) and data.get("preset") == "realistic":
            return {**REALISTIC_CAMERA, **data}
        return data

    @model_validator(mode="after")
    def _exposure_within_a_frame(self) -> CameraConfig:
        if self.exposure > 1.0 / self.rate_hz:
            raise KeyedError(
                "camera.exposure",
                f"{self.exposure:g} s is longer than a frame at camera.rate_hz {self.rate_hz} "
                f"({1.0 / self.rate_hz:.4g} s)",
            )
        return self

    @model_validator(mode="after")
    def _tilt_range_holds_the_mount(self) -> CameraConfig:
        low, high = self.tilt_limits
        if not low < MOUNT_TILT < high:
            raise KeyedError(
                "camera.tilt_limits",
                f"must be (highest, lowest) pitch down around the mount's {MOUNT_TILT:.4g} rad "
                f"(15°), got ({low:.4g}, {high:.4g})",
            )
        return self

    @model_validator(mode="after")
    def _lens_does_not_fold(self) -> CameraConfig:
        """The radial map r ↦ r(1 + k1 r² + k2 r⁴ + k3 r⁶) must grow over the whole view, or
        the image folds onto itself and nothing can undo it."""
        if self.distortion is None:
            return self
        k1, k2, _, _, k3 = self.distortion
        across = math.tan(0.5 * self.hfov)
        corner = across * math.hypot(1.0, self.height / self.width)
        for step in range(1, 201):
            r2 = (corner * step / 200) ** 2
            if 1.0 + 3.0 * k1 * r2 + 5.0 * k2 * r2**2 + 7.0 * k3 * r2**3 <= 0.0:
                raise KeyedError(
                    "camera.distortion",
                    f"folds the image: the radial map stops growing at {math.sqrt(r2):.3g} "
                    f"of the focal length, inside the view's corner at {corner:.3g}",
                )
        return self
