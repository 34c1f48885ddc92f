"""Keeping the goal's identity among look-alikes (``perception.association``).

Three facts tell the goal apart from things of its colour and size:

- **what stands still is not a moving goal**: a lidar circle seen at one place, clear of the
  goal, for :data:`STATIC_AFTER` is a fixed object (:class:`StaticObjects`); a camera blob
  whose measured centre lies inside one is not the goal, and the obstacle model keeps that
  circle as an obstacle even when the estimate comes to it;
- **the goal cannot jump**: a reacquisition takes only a blob that the goal could have
  reached since it was last seen, at ``perception.goal_max_speed`` (:func:`reachable`);
- **a blob of two things is split by depth**: a ball in front of a same-hue pillar (or
  another ball) is one blob of the colour, but its pixels are nearer than the other's
  (:func:`split_by_depth`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from pbtrack.perception.blob import Blob
from pbtrack.perception.obstacles import Circle

STATIC_AFTER = 1.5
"""A circle seen within :data:`STATIC_DRIFT` of where it was first seen for this long is a
fixed object [s]."""
STATIC_DRIFT = 0.25
"""... its centre's largest wander [m] (a fit's noise; a body at 0.2 m/s leaves it in
1.25 s)."""
FORGET_AFTER = 10.0
"""A circle not seen again for this long is forgotten [s]."""
CLEAR_OF_GOAL = 1.0
"""Circles nearer than this to the goal's estimate (beyond both radii) are not judged: they
may be the goal [m]."""
INSIDE_SLACK = 0.1
"""A point this far outside a fixed object's circle still counts as in it [m]."""
REACH_SLACK = 1.0
"""A reacquired goal may be this much farther than its top speed allows from where it was
last seen (the fit's and the odometry's errors) [m]."""


@dataclass
class _Seen:
    x: float  # where it was first seen [m]
    y: float
    radius: float  # [m]
    first: float  # [s]
    last: float  # [s]


class StaticObjects:
    """Lidar circles that do not move, as the tracker has seen them (its odometry's world)."""

    def __init__(self, goal_radius: float) -> None:
        self._goal_radius = goal_radius
        self._seen: list[_Seen] = []

    def observe(self, t: float, circles: Sequence[Circle], goal: tuple[float, float]) -> None:
        """A scan's circles at ``t`` [s], with the goal estimated at ``goal`` [m]."""
        for c in circles:
            if math.dist((c.x, c.y), goal) <= self._goal_radius + c.radius + CLEAR_OF_GOAL:
                continue
            match = min(self._seen, key=lambda s: math.dist((s.x, s.y), (c.x, c.y)), default=None)
            if match is not None and math.dist((match.x, match.y), (c.x, c.y)) <= STATIC_DRIFT:
                match.last, match.radius = t, max(match.radius, c.radius)
            else:
                self._seen.append(_Seen(c.x, c.y, c.radius, t, t))
        self._seen = [s for s in self._seen if t - s.last <= FORGET_AFTER]

    @property
    def fixed(self) -> list[Circle]:
        """The circles seen standing still for :data:`STATIC_AFTER`."""
        return [Circle(s.x, s.y, s.radius) for s in self._seen if s.last - s.first >= STATIC_AFTER]

    def holds(self, x: float, y: float) -> bool:
        """Whether (x, y) [m] lies inside a fixed object."""
        return any(
            math.dist((s.x, s.y), (x, y)) <= s.radius + INSIDE_SLACK
            for s in self._seen
            if s.last - s.first >= STATIC_AFTER
        )


def reachable(
    where: tuple[float, float], seen: tuple[float, float], age: float, top_speed: float
) -> bool:
    """Whether the goal, at ``seen`` [m] ``age`` [s] ago, can be at ``where`` [m] now."""
    return math.dist(where, seen) <= REACH_SLACK + top_speed * max(age, 0.0)


def depth_classes(values: np.ndarray) -> tuple[float, float, float] | None:
    """The two classes of a blob's depths [m] that Otsu's threshold separates (the split
    that most separates their means): (threshold, near mean, far mean); None with fewer
    than 8 finite values."""
    finite = np.sort(values[np.isfinite(values)])
    n = finite.size
    if n < 8:
        return None
    sums = np.cumsum(finite)
    k = np.arange(1, n)  # the near class holds the first k values
    near_mean = sums[:-1] / k
    far_mean = (sums[-1] - sums[:-1]) / (n - k)
    between = k * (n - k) * (far_mean - near_mean) ** 2  # n² times the between-class variance
    best = int(np.argmax(between))
    return float(finite[best]), float(near_mean[best]), float(far_mean[best])


def depth_apart(inside: np.ndarray, radius: float, depth_noise: float) -> float:
    """How far apart [m] a blob's two depth classes must be for it to be two things: twice
    a ball's own depth (its ``radius`` [m]), and four times the depth's noise (σ =
    ``depth_noise`` · d², ``camera.depth_noise``) at the nearest of the depths ``inside``."""
    finite = inside[np.isfinite(inside)]
    nearest = float(np.min(finite)) if finite.size else 0.0
    return 2.0 * radius + 4.0 * depth_noise * nearest**2


def split_by_depth(blob: Blob, values: np.ndarray, inside: np.ndarray, apart: float) -> list[Blob]:
    """A blob of two things at different depths, as two: where the two classes of its
    interior's depths ``inside`` (:func:`depth_classes`; the rim's pixels can show what is
    behind) lie more than ``apart`` [m] apart, each class's largest connected piece of the
    whole blob, the nearer first; otherwise none. ``values``: the depth [m] at each of the
    blob's pixels."""
    classes = depth_classes(inside)
    if classes is None or classes[2] - classes[1] <= apart:
        return []
    threshold = classes[0]
    finite = np.isfinite(values)
    parts = []
    for part in (finite & (values <= threshold), finite & (values > threshold)):
        if part.sum() >= 4:
            piece = _largest_piece(blob.rows[part], blob.cols[part])
            if piece is not None:
                parts.append(piece)
    return parts


def _largest_piece(rows: np.ndarray, cols: np.ndarray) -> Blob | None:
    """The largest 8-connected piece of the pixels (rows, cols), as a blob; None where it
    has no pixel whose 3 × 3 neighbourhood is all in it."""
    top, left = int(rows.min()), int(cols.min())
    mask = np.zeros((int(rows.max()) - top + 1, int(cols.max()) - left + 1), np.uint8)
    mask[rows - top, cols - left] = 1
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if count < 2:
        return None
    label = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    piece = (labels == label).astype(np.uint8)
    if not cv2.erode(np.pad(piece, 1), np.ones((3, 3), np.uint8)).any():
        return None  # a sliver (a rim's pixels that show what is behind): no body of its own
    in_rows, in_cols = np.nonzero(piece)
    in_rows, in_cols = in_rows + top, in_cols + left
    x, y = int(in_cols.min()), int(in_rows.min())
    w, h = int(in_cols.max()) - x + 1, int(in_rows.max()) - y + 1
    area = int(in_rows.size)
    return Blob(
        u=float(in_cols.mean()),
        v=float(in_rows.mean()),
        area=area,
        bbox=(x, y, w, h),
        roundness=area / (math.pi * 0.25 * max(w, h) ** 2),
        confidence=1e-3,
        rows=in_rows,
        cols=in_cols,
    )
