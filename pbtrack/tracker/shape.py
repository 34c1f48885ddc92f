"""Whether a blob is shaped and sized as the goal's ball can be."""

from __future__ import annotations

from pbtrack.perception.blob import Blob
from pbtrack.sensors.camera import Window

MAX_ELONGATION = 2.2
"""A blob longer than this times its width is not a ball (a half-hidden ball is 2)."""
MAX_FILL = 0.9
"""A blob that fills more than this share of its bounding box is not a ball (a disc fills
π/4 = 0.79 of it, a half-hidden one as much; an upright cylinder's side nearly all)."""
SIZE_RATIO = (0.5, 2.0)
"""A ball's blob radius over the radius a ball of the goal's size has at its distance."""
JUDGED_RADIUS = 2.0
"""A blob's size is judged from this radius [px] up; a smaller one (a far ball, or the
image's noise) may be the goal, but is no look-alike of it."""


def cut(blob: Blob, window: Window) -> bool:
    """Whether the blob touches the edge of the ``window`` [px] rendered."""
    x, y, w, h = blob.bbox
    top, bottom, left, right = window
    return x <= left or y <= top or x + w >= right or y + h >= bottom


def round_shape(blob: Blob) -> bool:
    """Whether the blob is shaped as a ball (or two side by side) can be: not much longer
    than wide, not filling its bounding box (not judged under 8 px across)."""
    _, _, w, h = blob.bbox
    if min(w, h) >= 4 and max(w, h) > MAX_ELONGATION * min(w, h):
        return False
    return not (min(w, h) >= 8 and blob.area > MAX_FILL * w * h)


def ball_sized(radius_px: float, distance: float, fx: float, radius: float) -> bool:
    """Whether a blob of ``radius_px`` [px] is as big as a ball of ``radius`` [m] at
    ``distance`` [m] under the focal length ``fx`` [px] (within :data:`SIZE_RATIO`)."""
    ratio = radius_px * distance / (fx * radius)
    return SIZE_RATIO[0] <= ratio <= SIZE_RATIO[1]
