"""Colour-blob detection of the goal: a pure function of an RGB image (OpenCV)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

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
        return self.hsv_mask(cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)) != 0

    def hsv_mask(self, hsv: np.ndarray) -> np.ndarray:
        """The mask of an HSV image as OpenCV gives it (uint8, 255 where set): hue within
        the tolerance of the goal's on the hue circle (whole hue units apart: within
        ``floor(hue_tolerance)``), saturation and value at least their minima."""
        centre, reach = round(self.hue), math.floor(self.hue_tolerance)
        floor, ceiling = (self.min_saturation, self.min_value), (255, 255)
        if reach >= 90:  # every hue
            return cv2.inRange(hsv, (0, *floor), (255, *ceiling))
        low, high = centre - reach, centre + reach
        if low >= 0 and high < 180:
            return cv2.inRange(hsv, (low, *floor), (high, *ceiling))
        low, high = low % 180, high % 180  # the band wraps around 0: two pieces
        return cv2.bitwise_or(
            cv2.inRange(hsv, (0, *floor), (high, *ceiling)),
            cv2.inRange(hsv, (low, *floor), (179, *ceiling)),
        )

    def hue_distance(self, hue: np.ndarray) -> np.ndarray:
        """Each pixel's distance from the goal's hue on the hue circle [hue units, uint8]:
        OpenCV's hue (uint8, 0–180) through a table of the distances."""
        return cv2.LUT(hue, self._hue_distances)

    @cached_property
    def _hue_distances(self) -> np.ndarray:
        """Each hue's distance from the goal's on the circle of 180 (255 past it: no hue)."""
        apart = np.abs(np.arange(256) - round(self.hue))
        return np.where(np.arange(256) < 180, np.minimum(apart, 180 - apart), 255).astype(np.uint8)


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

    @cached_property
    def interior(self) -> tuple[np.ndarray, np.ndarray]:
        """The blob's pixels less its rim (a 3 × 3 erosion), rows and columns: the rim's
        depth may be the ground or whatever lies beside the ball, seen through its
        anti-aliased edge. All of them when nothing is left. Made once a blob (a tracker
        asks for them several times)."""
        x, y, w, h = self.bbox
        mask = np.zeros((h + 2, w + 2), np.uint8)
        mask[self.rows - y + 1, self.cols - x + 1] = 1
        rows, cols = np.nonzero(cv2.erode(mask, _SQUARE))
        if not rows.size:
            return self.rows, self.cols
        return rows + (y - 1), cols + (x - 1)


_SQUARE = np.ones((3, 3), np.uint8)
"""The 3 × 3 structuring element: the mask's closing, the interior's erosion."""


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
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    binary = thresholds.hsv_mask(hsv)
    if not cv2.countNonZero(binary):
        return []
    top, left, mask = _closed_around(binary)
    _, labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    found: list[tuple[float, Blob]] = []
    # OpenCV's stats columns: CC_STAT_LEFT, _TOP, _WIDTH, _HEIGHT, _AREA (as Python numbers)
    for label, ((x, y, width, height, area), (u, v)) in enumerate(
        zip(stats.tolist(), centroids.tolist(), strict=True)
    ):
        if label == 0 or area < min_area:
            continue
        in_blob = labels[y : y + height, x : x + width] == label
        x, y = x + left, y + top  # in the image
        # the centre in the image: the pixels' exact coordinate sums (OpenCV's centroid is
        # each sum over the count) moved, over the count, as OpenCV gives it for the image
        centre = (round(u * area) + left * area) / area, (round(v * area) + top * area) / area
        fill = area / float(width * height)
        score = (
            math.exp(-(((fill - math.pi / 4) / 0.12) ** 2))
            * min(width, height)
            / max(width, height)
        )
        box = slice(y, y + height), slice(x, x + width)  # its pixels: in its bounding box
        hue_distance = thresholds.hue_distance(hsv[box][:, :, 0])  # only where it is needed
        own = hue_distance[in_blob & (binary[box] != 0)]  # never empty: closing only mends
        hue_offset = int(own.sum(dtype=np.int64)) / own.size  # the mean, exactly as np.mean's
        score *= math.exp(-((hue_offset / max(1.0, 0.5 * thresholds.hue_tolerance)) ** 2))
        if depth is not None and radius_scale is not None:
            nearest = float(depth[box][in_blob].min())
            ratio = math.sqrt(area / math.pi) / max(radius_scale / max(nearest, 1e-3), 0.5)
            score *= math.exp(-((math.log(ratio) / 0.4) ** 2))
        if predicted is not None:
            scale = max(3.0, predicted_radius or 0.0)
            distance = math.hypot(centre[0] - predicted[0], centre[1] - predicted[1])
            score *= 1.0 / (1.0 + (distance / (2.0 * scale)) ** 2)
        found.append((score, _blob(in_blob, (x, y, width, height), area, centre, score)))
    found.sort(key=lambda item: -item[0])
    return [blob for _, blob in found]


def _closed_around(binary: np.ndarray) -> tuple[int, int, np.ndarray]:
    """The mask's closing, cut to where it may have components: the set pixels' bounding
    box grown by two (the closing sets pixels one beyond them; the cut then changes none),
    its corner on even coordinates (OpenCV labels 2 × 2 blocks: the labels come in the
    whole image's order). Top, left and the cut closing: the same pixels as the whole
    image's closing there, at the cost of the box's pixels (tested)."""
    x, y, width, height = cv2.boundingRect(binary)
    top, left = max(0, y - 2) & ~1, max(0, x - 2) & ~1
    cut = binary[top : y + height + 2, left : x + width + 2]
    return top, left, cv2.morphologyEx(cut, cv2.MORPH_CLOSE, _SQUARE)


def _blob(
    in_box: np.ndarray,
    bbox: tuple[int, int, int, int],
    area: int,
    centre: tuple[float, float],
    score: float,
) -> Blob:
    """A component as a blob: its pixels (``in_box``: which of its bounding box's are its),
    its box and its centre, the pixels' mean as OpenCV gives it (their coordinates' exact
    integer sums over their number: the value ``np.mean`` gives too)."""
    x, y, w, h = bbox
    rows, cols = np.nonzero(in_box)
    return Blob(
        u=centre[0],
        v=centre[1],
        area=area,
        bbox=bbox,
        roundness=area / (math.pi * 0.25 * max(w, h) ** 2),
        confidence=float(min(1.0, max(score, 1e-3))),
        rows=rows + y,
        cols=cols + x,
    )
