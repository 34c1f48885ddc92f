"""The detector plug-in contract, and pbtrack's own detector registered under it.

A detector is made by ``factory(**perception.detector_options)`` and has
``detect(image, depth) -> list`` of items, each with a ``score`` (higher is better) and
where the goal is, in ``image``'s pixels (OpenCV's convention: the top-left pixel's centre
is (0, 0)), as one of:

- ``u``, ``v``, ``radius`` [px]: a disc, its centre and radius;
- ``box``: (x, y, width, height) [px], the disc inscribed in it;

and, optionally:

- ``mask``: an H×W boolean array of ``image``'s size, the goal's own pixels;
- ``range``: the detector's own distance from the camera's optical centre to the goal's
  centre [m]; then no depth is read.

``image`` is an H×W×3 uint8 RGB array, possibly a window of the whole image (pbtrack
handles the offsets); ``depth`` an H×W float32 array of metres, or None. Without a
``range``, the range is the nearest depth on the detection's pixels (``mask``, else the
disc's; off their rim with ``perception.depth_from: interior``) plus the goal's radius. A
disc's or a box's pixels that fall on the robot's own body (its chassis and wheels, as its
geometry puts them in the image) are left out. A detector whose ``detect`` also takes
``prior`` is given the predicted blob ``(u, v, radius)`` in ``image``'s pixels (None when
there is none), to rank by.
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
    """One candidate from a detector: what the contract asks for (see the module)."""

    u: float  # centre column [px]
    v: float  # centre row [px]
    radius: float  # [px]
    score: float  # higher is better
    mask: np.ndarray | None = None  # the goal's own pixels: H×W bool, image's size
    range: float | None = None  # to the goal's centre from the optical centre [m]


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
        self._own = type(self._detector) is HsvBlobDetector  # gives Blobs, best first

    def detect(
        self,
        image: np.ndarray,
        depth: np.ndarray | None,
        prior: tuple[float, float, float] | None,
    ) -> list[Blob]:
        if self._own:  # pbtrack's own: nothing of the user's to guard
            return self._detector.detect(image, depth, prior)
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
    """A contract item as a blob: its mask's pixels, or its disc's, inside the image."""
    height, width = shape[:2]
    u, v, radius = _where(item)
    score = real(item.score)
    range_ = getattr(item, "range", None)
    if range_ is not None and not (math.isfinite(range_ := real(range_)) and range_ > 0.0):
        raise ValueError(f"a detection's range must be a positive number of metres: {item!r}")
    if not all(map(math.isfinite, (u, v, radius, score))):
        raise ValueError(f"a detection with a non-finite field: {item!r}")
    size = max(height, width)
    if not (0.0 <= radius <= size and -size <= u <= 2 * size and -size <= v <= 2 * size):
        raise ValueError(
            f"a detection out of bounds for a {width}×{height} image (u, v within one image "
            f"of it, 0 ≤ radius ≤ {size}): {item!r}"
        )
    mask = getattr(item, "mask", None)
    if mask is not None:
        mask = np.asarray(mask)
        if mask.shape != (height, width) or mask.dtype != bool or not mask.any():
            raise ValueError(
                f"a detection's mask must be a {height}×{width} boolean array with the goal's "
                f"pixels set (got {mask.dtype} {mask.shape})"
            )
        rows, cols = np.nonzero(mask)
    else:
        rows, cols = _disc(u, v, radius, height, width)
    x, y = int(cols.min()), int(rows.min())
    box = (x, y, int(cols.max()) - x + 1, int(rows.max()) - y + 1)
    return Blob(
        u, v, int(rows.size), box, 1.0, score, rows, cols,
        from_pixels=False, own_pixels=mask is not None, range=range_,
    )  # fmt: skip


def _where(item: Any) -> tuple[float, float, float]:
    """(u, v, radius) [px] of an item: its own, or its box's inscribed disc's."""
    if all(hasattr(item, name) for name in ("u", "v", "radius")):
        return real(item.u), real(item.v), real(item.radius)
    box = getattr(item, "box", None)
    if box is None:
        raise ValueError(f"a detection needs u, v and radius, or a box (x, y, w, h): {item!r}")
    try:
        x, y, w, h = (real(value) for value in box)
    except (TypeError, ValueError):
        raise ValueError(f"a detection's box must be four numbers (x, y, w, h): {item!r}") from None
    if not (w > 0.0 and h > 0.0):
        raise ValueError(f"a detection's box must have a positive width and height: {item!r}")
    return x + 0.5 * w - 0.5, y + 0.5 * h - 0.5, 0.25 * (w + h)


def _disc(
    u: float, v: float, radius: float, height: int, width: int
) -> tuple[np.ndarray, np.ndarray]:
    """The pixels of the disc about (u, v), inside the image (its nearest pixel when the
    centre is outside it)."""
    reach = max(radius, 0.5)
    top, bottom = max(0, math.floor(v - reach)), min(height, math.ceil(v + reach) + 1)
    left, right = max(0, math.floor(u - reach)), min(width, math.ceil(u + reach) + 1)
    rows, cols = np.mgrid[top : max(top, bottom), left : max(left, right)]
    inside = (rows - v) ** 2 + (cols - u) ** 2 <= reach**2
    rows, cols = rows[inside], cols[inside]
    if rows.size == 0:
        rows = np.array([min(height - 1, max(0, round(v)))])
        cols = np.array([min(width - 1, max(0, round(u)))])
    return rows, cols
