"""Colour-blob detection of the goal: a pure function of an RGB image (OpenCV)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class HsvThresholds:
    """Pixels whose hue is within ``hue_tolerance`` of ``hue`` and that are saturated and
    bright enough count as the goal's colour. OpenCV units: hue 0–180, others 0–255."""

    hue: float
    hue_tolerance: float
    min_saturation: int
    min_value: int

    @classmethod
    def for_color(
        cls,
        rgb: tuple[float, float, float],
        hue_tolerance: float,
        min_saturation: int,
        min_value: int,
    ) -> HsvThresholds:
        """Thresholds centred on the hue of an RGB colour given in [0, 1]."""
        pixel = np.array([[[round(255 * c) for c in rgb]]], dtype=np.uint8)
        hue = float(cv2.cvtColor(pixel, cv2.COLOR_RGB2HSV)[0, 0, 0])
        return cls(hue, hue_tolerance, min_saturation, min_value)

    def mask(self, rgb: np.ndarray) -> np.ndarray:
        """Boolean mask of the pixels of the goal's colour."""
        return self.mask_and_hue_distance(rgb)[0]

    def mask_and_hue_distance(self, rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The mask, and each pixel's hue distance from the goal's hue [hue units]."""
        hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
        hue = hsv[:, :, 0].astype(np.int16)
        distance = np.abs(hue - round(self.hue))
        distance = np.minimum(distance, 180 - distance)  # hue is circular
        mask = (
            (distance <= self.hue_tolerance)
            & (hsv[:, :, 1] >= self.min_saturation)
            & (hsv[:, :, 2] >= self.min_value)
        )
        return mask, distance


@dataclass(frozen=True)
class Blob:
    """The blob taken for the goal."""

    u: float  # centroid column [px]; pixel centres at integer coordinates (OpenCV's convention)
    v: float  # centroid row [px]
    area: int  # [px]
    bbox: tuple[int, int, int, int]  # x, y, width, height [px]
    roundness: float  # area over the area of the bounding box's inscribed disc (1 for a disc)
    confidence: float  # in (0, 1]
    rows: np.ndarray  # the blob's pixels
    cols: np.ndarray
    from_pixels: bool = True  # (u, v) is the pixels' mean (False: a detector's own centre)
    own_pixels: bool = True  # the pixels are the goal's (False: a detector's disc or box)
    range: float | None = None  # a detector's own range to the goal's centre [m]

    @property
    def radius(self) -> float:
        """Radius of the disc of the same area [px]."""
        return math.sqrt(self.area / math.pi)


def detect_blobs(
    rgb: np.ndarray,
    thresholds: HsvThresholds,
    min_area: int = 4,
    predicted: tuple[float, float] | None = None,
    predicted_radius: float | None = None,
    depth: np.ndarray | None = None,
    radius_scale: float | None = None,
) -> list[Blob]:
    """Candidate blobs of the goal's colour in an RGB image, best first.

    Colour threshold (HSV), a small closing to mend anti-aliased edges, then connected
    components of at least ``min_area`` px. Each is scored by
      - shape: a ball images as a disc, filling π/4 of its bounding box and as wide as tall;
        a box's faces fill their bounding box;
      - colour: how close its mean hue is to the goal's, within the accepted band;
      - size, when a depth image is given: its radius against the ball's at that depth,
        ``radius_scale / depth`` with ``radius_scale = fx · ball radius`` [px · m];
      - agreement with the predicted position, when there is one.
    """
    binary, hue_distance = thresholds.mask_and_hue_distance(rgb)
    mask = binary.astype(np.uint8)
    if not mask.any():
        return []
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))
    count, labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    scored: list[tuple[float, int]] = []
    for label in range(1, count):
        area = int(stats[label, cv2.CC_STAT_AREA])
        if area < min_area:
            continue
        width, height = stats[label, cv2.CC_STAT_WIDTH], stats[label, cv2.CC_STAT_HEIGHT]
        fill = area / float(width * height)
        score = (
            math.exp(-(((fill - math.pi / 4) / 0.12) ** 2))
            * min(width, height)
            / max(width, height)
        )
        box = _box(stats, label)  # the blob's pixels, looked for in its bounding box only
        in_blob = labels[box] == label
        hue_offset = float(np.mean(hue_distance[box][in_blob & binary[box]]))
        score *= math.exp(-((hue_offset / max(1.0, 0.5 * thresholds.hue_tolerance)) ** 2))
        if depth is not None and radius_scale is not None:
            nearest = float(np.min(depth[box][in_blob]))
            ratio = math.sqrt(area / math.pi) / max(radius_scale / max(nearest, 1e-3), 0.5)
            score *= math.exp(-((math.log(ratio) / 0.4) ** 2))
        if predicted is not None:
            scale = max(3.0, predicted_radius or 0.0)
            distance = math.hypot(
                centroids[label][0] - predicted[0], centroids[label][1] - predicted[1]
            )
            score *= 1.0 / (1.0 + (distance / (2.0 * scale)) ** 2)
        scored.append((score, label))
    scored.sort(key=lambda item: -item[0])
    return _blobs(scored, stats, labels)


def _box(stats: np.ndarray, label: int) -> tuple[slice, slice]:
    """The bounding box of component ``label``, as slices of the image."""
    x, y = int(stats[label, cv2.CC_STAT_LEFT]), int(stats[label, cv2.CC_STAT_TOP])
    w, h = int(stats[label, cv2.CC_STAT_WIDTH]), int(stats[label, cv2.CC_STAT_HEIGHT])
    return slice(y, y + h), slice(x, x + w)


def _blobs(scored: list[tuple[float, int]], stats: np.ndarray, labels: np.ndarray) -> list[Blob]:
    """The scored components as blobs, in the order given: their pixels, centre and box."""
    detections = []
    for score, label in scored:
        x, y, w, h = (
            int(stats[label, k])
            for k in (cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP, cv2.CC_STAT_WIDTH, cv2.CC_STAT_HEIGHT)
        )
        rows, cols = np.nonzero(labels[_box(stats, label)] == label)
        rows, cols = rows + y, cols + x
        area = int(stats[label, cv2.CC_STAT_AREA])
        detections.append(
            Blob(
                u=float(cols.mean()),
                v=float(rows.mean()),
                area=area,
                bbox=(x, y, w, h),
                roundness=area / (math.pi * 0.25 * max(w, h) ** 2),
                confidence=float(min(1.0, max(score, 1e-3))),
                rows=rows,
                cols=cols,
            )
        )
    return detections
