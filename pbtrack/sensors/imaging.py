"""What a real image sensor adds to the rendered image: shot and read noise, in linear
intensity, with one realisation per frame (however many times a frame's pixels are
rendered, a window or the whole image, they get the same noise).

The model: a pixel of linear intensity I ∈ [0, 1] (sRGB decoded) reads I + σ(I)·z, with z
standard normal and σ(I)² = shot²·I + read² (photon shot noise grows with the signal, read
noise does not), clipped to [0, 1], encoded to sRGB and rounded to 8 bits. Before the noise,
``camera.gain`` scales the linear intensity (saturating); after it, ``camera.jpeg_quality``
compresses the image; the depth image gets σ = ``camera.depth_noise`` · d².
"""

from __future__ import annotations

import functools

import cv2
import numpy as np

from pbtrack import streams
from pbtrack.config.schema import CameraNoise

_LINEAR = np.where(
    (levels := np.arange(256) / 255.0) <= 0.04045,
    levels / 12.92,
    ((levels + 0.055) / 1.055) ** 2.4,
).astype(np.float32)
"""sRGB level → linear intensity."""


def to_linear(rgb: np.ndarray) -> np.ndarray:
    """uint8 sRGB → float32 linear intensity in [0, 1]."""
    return lookup(rgb, _LINEAR)


def lookup(levels: np.ndarray, table: np.ndarray) -> np.ndarray:
    """``table[levels]`` for uint8 ``levels`` (an image, or rows of pixels): OpenCV's LUT,
    the same values at a tenth of numpy's fancy indexing."""
    if (
        not isinstance(levels, np.ndarray)
        or levels.dtype != np.uint8
        or not 1 <= levels.ndim <= 3
        or (levels.ndim == 3 and levels.shape[2] > 4)
    ):  # what OpenCV's LUT does not take: a scalar, other integers, many channels
        return table[levels]
    return cv2.LUT(levels, table)


def to_srgb(linear: np.ndarray) -> np.ndarray:
    """Linear intensity (clipped to [0, 1]) → uint8 sRGB."""
    return _encoded(np.clip(linear, 0.0, 1.0))


def _encoded(x: np.ndarray) -> np.ndarray:
    """Linear intensity in [0, 1] → uint8 sRGB."""
    encoded = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return np.rint(encoded * 255.0).astype(np.uint8)


def linear_depth(buffer: np.ndarray, near: float, far: float) -> np.ndarray:
    """Depth along the optical axis [m] from a renderer's float32 depth buffer (0 at
    ``near``, 1 at ``far``): far·near / (far − (far − near)·buffer), in float32, computed in
    ``buffer`` (which it returns)."""
    np.multiply(buffer, np.float32(far - near), out=buffer)
    np.subtract(np.float32(far), buffer, out=buffer)
    return np.divide(np.float32(far * near), buffer, out=buffer)


def sensed(
    rgb: np.ndarray, gain: float, noise: CameraNoise | None, z: np.ndarray | None
) -> np.ndarray:
    """``rgb`` as the sensor reads it: linear intensity times ``gain`` (saturating at 1),
    then shot and read noise (``z`` its standard normals). Without noise each level maps to
    one level: a table of the 256, the same pixels at a fraction of the cost (tested)."""
    if noise is None or z is None:
        return lookup(rgb, gain_tables(gain)[1])
    linear = to_linear(rgb) * np.float32(gain)
    sigma = np.sqrt(noise.shot**2 * np.minimum(linear, 1.0) + noise.read**2)
    return to_srgb(linear + sigma * z)


@functools.lru_cache(maxsize=16)
def gain_tables(gain: float) -> tuple[np.ndarray, np.ndarray]:
    """Each 8-bit level after ``gain``: its linear intensity, saturating at 1 (float32, what
    auto-exposure meters), and the level the noiseless sensor reads (uint8). Read-only,
    made once a gain, both from one product (auto-exposure moves the gain every frame)."""
    exposed = np.minimum(_LINEAR * np.float32(gain), 1.0)
    tables = exposed, _encoded(exposed)  # the clip to [0, 1] is the saturation
    for table in tables:
        table.setflags(write=False)
    return tables


def jpeg(rgb: np.ndarray, quality: int) -> np.ndarray:
    """``rgb`` through JPEG at ``quality`` (1–100), as a camera's compressed stream."""
    ok, data = cv2.imencode(".jpg", rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
    assert ok
    return np.ascontiguousarray(cv2.imdecode(data, cv2.IMREAD_COLOR)[:, :, ::-1])


JPEG_BLOCK = 16
"""JPEG's coding unit with 4:2:0 chroma [px]: a window compressed on this grid of the whole
image gives the whole image's pixels."""


def jpeg_aligned(window: tuple[int, int, int, int], size: tuple[int, int]) -> tuple[int, ...]:
    """``window`` grown to JPEG's block grid of an image of ``size`` (height, width)."""
    top, bottom, left, right = window
    height, width = size
    b = JPEG_BLOCK
    return (
        top // b * b,
        min(height, -(-bottom // b) * b),
        left // b * b,
        min(width, -(-right // b) * b),
    )


class FrameNoise:
    """The standard normals of each frame's pixels: a field of normals twice the image's
    size, drawn once from ``[seed, 3]``, seen through a window at an offset drawn per frame
    from ``[seed, 3, tick]``. Pixels are independent within a frame and, with the offsets,
    from frame to frame; a frame's window and its whole image carry the same noise; and a
    frame costs no new draws of its pixels."""

    def __init__(
        self,
        seed: int,
        size: tuple[int, int],
        channels: int = 3,
        stream: int = streams.IMAGE_NOISE,
    ) -> None:
        self._seed, self._size, self._stream = seed, size, stream
        height, width = size
        rng = np.random.default_rng([seed, stream])
        shape = (2 * height, 2 * width, channels) if channels > 1 else (2 * height, 2 * width)
        self._field = rng.standard_normal(shape, dtype=np.float32)
        self._offset = (0, 0)

    def begin(self, tick: int) -> None:
        """A new frame, taken at control tick ``tick``."""
        height, width = self._size
        rng = np.random.default_rng([self._seed, self._stream, tick])
        self._offset = (int(rng.integers(height)), int(rng.integers(width)))

    def normals(self, window: tuple[int, int, int, int]) -> np.ndarray:
        """This frame's normals in ``window`` (top, bottom, left, right) [px]."""
        top, bottom, left, right = window
        dy, dx = self._offset
        return self._field[dy + top : dy + bottom, dx + left : dx + right]
