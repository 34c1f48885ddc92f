"""A plain colour threshold, registered as the detector ``threshold``: a baseline through the
detector contract (:mod:`pbtrack.perception.detector`), with none of ``hsv_blob``'s scoring.

Every connected piece of the goal's hue band is a detection, with its pixels as its mask and
its area as its score (the biggest first): no shape, no size against depth, no prior. What
the tracker then does with them (its gates, its association) is the tracker's own.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from pbtrack.perception.blob import HsvThresholds
from pbtrack.perception.detector import Detection


class ThresholdDetector:
    """Pixels within ``hue_tolerance`` of ``color``'s hue, saturated and bright enough."""

    def __init__(
        self,
        color: tuple[float, float, float] = (1.0, 0.0, 0.0),
        hue_tolerance: float = 10.0,
        min_saturation: int = 120,
        min_value: int = 60,
        min_area: int = 4,
    ) -> None:
        self._thresholds = HsvThresholds.for_color(color, hue_tolerance, min_saturation, min_value)
        self._min_area = min_area

    def detect(self, image: np.ndarray, depth: np.ndarray | None) -> list[Detection]:
        mask = self._thresholds.mask(image).astype(np.uint8)
        count, labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
        found = []
        for label in range(1, count):
            area = int(stats[label, cv2.CC_STAT_AREA])
            if area < self._min_area:
                continue
            u, v = centroids[label]
            found.append(
                Detection(
                    float(u), float(v), math.sqrt(area / math.pi), float(area), labels == label
                )
            )
        return found
