"""The pixel features of the learned detector, the same for training and for detection.

Only pixels of roughly the goal's colour are judged (a loose hue band, saturated and lit):
the classifier learns which of them are the goal's ball and which are a look-alike's (a
pillar of its colour) from their colour and from what surrounds them: how much of the
colour lies around them at three scales and along a column and a row (a pillar's colour runs
up and down), and, where a depth image is given, the depth and how it changes across the
pixel (a ball's depth curves both ways, a cylinder's only across).
"""

from __future__ import annotations

import cv2
import numpy as np

LOOSE_HUE = 25.0
"""Half-width of the hue band a pixel must fall in to be judged [OpenCV hue, 0–180]."""
LOOSE_SATURATION = 60
"""Least saturation of a judged pixel [0–255]."""
LOOSE_VALUE = 30
"""Least brightness of a judged pixel [0–255]."""
NAMES = (
    "hue_offset", "saturation", "value",
    "colour_3", "colour_7", "colour_15", "colour_column", "colour_row",
    "depth", "depth_dx", "depth_dy", "depth_dxx", "depth_dyy",
)  # fmt: skip


def goal_hue(color: tuple[float, float, float]) -> float:
    """The hue of an RGB colour in [0, 1] [OpenCV hue units]."""
    pixel = np.array([[[round(255 * c) for c in color]]], dtype=np.uint8)
    return float(cv2.cvtColor(pixel, cv2.COLOR_RGB2HSV)[0, 0, 0])


def candidates(rgb: np.ndarray, hue: float) -> tuple[np.ndarray, np.ndarray]:
    """The HSV image and the mask of the pixels to judge."""
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    offset = np.abs(hsv[:, :, 0].astype(np.float32) - hue)
    offset = np.minimum(offset, 180.0 - offset)
    lit = (hsv[:, :, 1] >= LOOSE_SATURATION) & (hsv[:, :, 2] >= LOOSE_VALUE)
    mask = (offset <= LOOSE_HUE) & lit
    return hsv, mask


def pixel_features(
    rgb: np.ndarray, depth: np.ndarray | None, hue: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The judged pixels (rows, cols) and their features (n × len(NAMES))."""
    hsv, mask = candidates(rgb, hue)
    rows, cols = np.nonzero(mask)
    if not rows.size:
        return rows, cols, np.empty((0, len(NAMES)), np.float32)
    colour = mask.astype(np.float32)
    offset = np.abs(hsv[:, :, 0].astype(np.float32) - hue)
    offset = np.minimum(offset, 180.0 - offset)
    maps = [offset, hsv[:, :, 1].astype(np.float32), hsv[:, :, 2].astype(np.float32)]
    maps += [cv2.blur(colour, (k, k)) for k in (3, 7, 15)]
    maps += [cv2.blur(colour, (1, 15)), cv2.blur(colour, (15, 1))]
    if depth is None:
        maps += [np.zeros_like(colour)] * 5
    else:
        d = np.where(np.isfinite(depth), depth, 0.0).astype(np.float32)
        scale = np.maximum(d, 0.1)  # changes relative to the depth: the same at any range
        maps += [
            d,
            cv2.Sobel(d, cv2.CV_32F, 1, 0, ksize=3) / scale,
            cv2.Sobel(d, cv2.CV_32F, 0, 1, ksize=3) / scale,
            cv2.Sobel(d, cv2.CV_32F, 2, 0, ksize=5) / scale,
            cv2.Sobel(d, cv2.CV_32F, 0, 2, ksize=5) / scale,
        ]
    features = np.stack([m[rows, cols] for m in maps], axis=1)
    return rows, cols, features
