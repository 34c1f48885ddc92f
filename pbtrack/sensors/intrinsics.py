"""The camera's pinhole intrinsics and its lens (OpenCV's distortion model).

Conventions: the optical frame is OpenCV's (x right, y down, z forward).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from pbtrack.config.schema import CameraConfig


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics derived from the image size and the horizontal field of view."""

    width: int  # [px]
    height: int  # [px]
    fx: float  # [px]
    fy: float  # [px]
    cx: float  # [px]
    cy: float  # [px]
    distortion: tuple[float, ...] | None = None  # OpenCV's (k1, k2, p1, p2, k3)

    @classmethod
    def from_config(cls, camera: CameraConfig) -> Intrinsics:
        fx = 0.5 * camera.width / math.tan(0.5 * camera.hfov)
        # Pixel coordinates are OpenCV's: a pixel's centre sits at its integer index. Where the
        # optical axis falls depends on the renderer. TinyRenderer puts it at column W/2 and
        # row H/2 − 1, at even and odd sizes alike (measured by rendering a small sphere at
        # known points: tests/sensors/test_principal_point.py); a pinhole's (W − 1)/2 and
        # (H − 1)/2 would bias every bearing by half a pixel and every elevation by half a
        # pixel the other way. OpenGL (the EGL renderer) samples pixel centres: (W − 1)/2,
        # (H − 1)/2.
        if camera.renderer == "tiny":
            cx, cy = 0.5 * camera.width, 0.5 * camera.height - 1.0
        else:
            cx, cy = 0.5 * (camera.width - 1), 0.5 * (camera.height - 1)
        return cls(
            camera.width,
            camera.height,
            fx,
            fx,
            cx,
            cy,
            tuple(camera.distortion) if camera.distortion and any(camera.distortion) else None,
        )

    @property
    def matrix(self) -> np.ndarray:
        """The camera matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def distort(self, u: float, v: float) -> tuple[float, float]:
        """Where the lens puts the ideal pixel (u, v) [px] (OpenCV's model)."""
        if self.distortion is None:
            return u, v
        k1, k2, p1, p2, k3 = self.distortion
        x, y = (u - self.cx) / self.fx, (v - self.cy) / self.fy
        r2 = x * x + y * y
        corner = (self.cx / self.fx) ** 2 + (self.cy / self.fy) ** 2
        if r2 > 2.0 * corner:  # far outside the view the polynomial means nothing: left out
            return u, v
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
        yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
        return self.fx * xd + self.cx, self.fy * yd + self.cy

    def undistort(self, u: float, v: float) -> tuple[float, float]:
        """The ideal pixel that the lens put at (u, v) [px]."""
        if self.distortion is None:
            return u, v
        ideal = self.undistort_points(np.array([[u, v]], dtype=np.float64))
        return float(ideal[0, 0]), float(ideal[0, 1])

    def undistort_points(self, points: np.ndarray) -> np.ndarray:
        """:meth:`undistort` for n × 2 points, iterated to 1e-9 of a pixel."""
        assert self.distortion is not None
        ideal = cv2.undistortPoints(
            points.reshape(-1, 1, 2),
            self.matrix,
            np.array(self.distortion),
            None,
            self.matrix,
            criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12),
        )
        return ideal.reshape(-1, 2)

    @property
    def vfov(self) -> float:
        """Vertical field of view [rad] (what PyBullet's projection helper takes)."""
        return 2.0 * math.atan(0.5 * self.height / self.fy)

    def ray(self, u: float, v: float) -> np.ndarray:
        """Direction of pixel (u, v) in the optical frame, with z = 1."""
        return np.array([(u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0])
