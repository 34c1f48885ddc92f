"""The detector plug-in contract, and pbtrack's own detector registered under it.

A detector is made by ``factory(**perception.detector_options)`` and has
``detect(image, depth) -> list`` of items with ``u``, ``v`` (the blob's centre in
``image``'s pixels, OpenCV's convention: the top-left pixel's centre is (0, 0)), ``radius``
[px] and ``score`` (higher is better). ``image`` is an H×W×3 uint8 RGB array, possibly a
window of the whole image (pbtrack handles the offsets); ``depth`` an H×W float32 array of
metres, or None. A detector whose ``detect`` also takes ``prior`` is given the predicted
blob ``(u, v, radius)`` in ``image``'s pixels (None when there is none), to rank by.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pbtrack.config.schema import Scenario
from pbtrack.errors import PluginError
from pbtrack.perception.blob import Blob, HsvThresholds, detect_blobs
from pbtrack.plugins import build, call, real


@dataclass(frozen=True, slots=True)
class Detection:
    """One candidate from a detector: what the contract asks for."""

    u: float  # centre column [px]
    v: float  # centre row [px]
    radius: float  # [px]
    score: float  # higher is better


class HsvBlobDetector:
    """Colour threshold in HSV, connected components, scored by shape, hue, size against
    depth and nearness to the prior (:func:`~pbtrack.perception.blob.detect_blobs`)."""

    def __init__(
        self,
        color: tuple[float, float, float] = (1.0, 0.0, 0.0),
        hue_tolerance: float = 10.0,
        min_saturation: int = 120,
        min_value: int = 60,
        min_area: int = 4,
        radius_scale: float | None = None,
    ) -> None:
        self._thresholds = HsvThresholds.for_color(color, hue_tolerance, min_saturation, min_value)
        self._min_area = min_area
        self._radius_scale = radius_scale  # fx · ball radius [px · m]

    def detect(
        self,
        image: np.ndarray,
        depth: np.ndarray | None,
        prior: tuple[float, float, float] | None = None,
    ) -> list[Blob]:
        return detect_blobs(
            image,
            self._thresholds,
            self._min_area,
            prior[:2] if prior else None,
            prior[2] if prior else None,
            depth,
            self._radius_scale,
        )


class ScenarioDetector:
    """The scenario's detector, whatever it is, giving :class:`Blob` candidates best first."""

    def __init__(self, scenario: Scenario, fx: float) -> None:
        p = scenario.perception
        options = dict(p.detector_options)
        if p.detector == "hsv_blob":  # pbtrack's own takes its options from the scenario
            options = {
                "color": scenario.goal.color,
                "hue_tolerance": p.hue_tolerance,
                "min_saturation": p.min_saturation,
                "min_value": p.min_value,
                "min_area": p.min_area,
                "radius_scale": fx * scenario.goal.radius,
                **options,
            }
        self._spec = p.detector
        self._detector = build("detector", p.detector, options, "detect")
        parameters = inspect.signature(self._detector.detect).parameters
        self._takes_prior = "prior" in parameters

    def detect(
        self,
        image: np.ndarray,
        depth: np.ndarray | None,
        prior: tuple[float, float, float] | None,
    ) -> list[Blob]:
        try:
            if self._takes_prior:
                found = call(self._detector.detect, image, depth, prior=prior)
            else:
                found = call(self._detector.detect, image, depth)
            blobs = [
                item if isinstance(item, Blob) else _as_blob(item, image.shape) for item in found
            ]
        except Exception as exc:  # the user's code, or what it gave back
            raise PluginError.of("perception.detector", self._spec, exc) from exc
        return sorted(blobs, key=lambda blob: -blob.confidence)  # stable: ties keep their order


def _as_blob(item: Any, shape: tuple[int, ...]) -> Blob:
    """A contract item as a blob: the pixels of its disc, inside the image."""
    u, v, radius, score = (real(getattr(item, name)) for name in ("u", "v", "radius", "score"))
    if not all(map(math.isfinite, (u, v, radius, score))):
        raise ValueError(f"a detection with a non-finite field: {item!r}")
    height, width = shape[:2]
    size = max(height, width)
    if not (0.0 <= radius <= size and -size <= u <= 2 * size and -size <= v <= 2 * size):
        raise ValueError(
            f"a detection out of bounds for a {width}×{height} image (u, v within one image "
            f"of it, 0 ≤ radius ≤ {size}): {item!r}"
        )
    reach = max(radius, 0.5)
    top, bottom = max(0, math.floor(v - reach)), min(height, math.ceil(v + reach) + 1)
    left, right = max(0, math.floor(u - reach)), min(width, math.ceil(u + reach) + 1)
    rows, cols = np.mgrid[top : max(top, bottom), left : max(left, right)]
    inside = (rows - v) ** 2 + (cols - u) ** 2 <= reach**2
    rows, cols = rows[inside], cols[inside]
    if rows.size == 0:  # a centre outside the image: its nearest pixel
        rows = np.array([min(height - 1, max(0, round(v)))])
        cols = np.array([min(width - 1, max(0, round(u)))])
    x, y = int(cols.min()), int(rows.min())
    box = (x, y, int(cols.max()) - x + 1, int(rows.max()) - y + 1)
    return Blob(u, v, int(rows.size), box, 1.0, score, rows, cols, from_pixels=False)
