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
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from pbtrack.perception.blob import Blob
from pbtrack.perception.obstacles import Circle
from pbtrack.tracker.shape import round_shape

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


def _cannot_part(inside: np.ndarray, apart: float) -> bool:
    """Whether :func:`depth_classes` of ``inside`` is surely None or its classes no more than
    ``apart`` [m] apart, without the sort: fewer than 8 finite depths, or a span of them that,
    widened by twice the most the float32 sums' rounding can move the two means (each by
    under (n + 2)·2⁻²⁴ of the largest depth), is still under ``apart``. Both means lie in the
    span."""
    finite = inside[np.isfinite(inside)]
    n = finite.size
    if n < 8:
        return True
    low, high = float(finite.min()), float(finite.max())
    return high - low + 4.0 * (n + 2) * 2.0**-24 * max(abs(low), abs(high)) < apart


def split_by_depth(blob: Blob, values: np.ndarray, inside: np.ndarray, apart: float) -> list[Blob]:
    """A blob of two things at different depths, as two: where the two classes of its
    interior's depths ``inside`` (:func:`depth_classes`; the rim's pixels can show what is
    behind) lie more than ``apart`` [m] apart, each class's largest connected piece of the
    whole blob, the nearer first; otherwise none. ``values``: the depth [m] at each of the
    blob's pixels."""
    if _cannot_part(inside, apart):
        return []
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


MERGED_AREA = 1.6
"""A blob of more than this times the area of one ball at its depth is two balls in one."""
MERGED_LENGTH = 1.4
"""... side by side where it is longer than this many ball diameters: two discs."""


def is_merged(blob: Blob, ball_px: float) -> bool:
    """Whether a blob is larger than one ball of radius ``ball_px`` [px] can be: more than
    :data:`MERGED_AREA` times its area (two balls in one blob, side by side or one behind
    the other)."""
    return ball_px >= 1.0 and blob.area > MERGED_AREA * math.pi * ball_px**2


def split_merged(blob: Blob, ball_px: float) -> list[Blob]:
    """A blob of two balls of radius ``ball_px`` [px] side by side at one depth
    (:func:`is_merged`), as the two discs of that radius at the ends of its longer axis,
    each with the blob's pixels inside it (centred on the disc, not on its pixels: the
    other ball hides none of it); none where the blob is not longer than
    :data:`MERGED_LENGTH` diameters (one ball behind the other)."""
    points = np.column_stack((blob.cols, blob.rows)).astype(float)
    mean = points.mean(axis=0)
    _, vectors = np.linalg.eigh(np.cov(points.T))
    axis = vectors[:, -1]  # the longer axis
    along = (points - mean) @ axis
    if along.max() - along.min() + 1.0 <= MERGED_LENGTH * 2.0 * ball_px:
        return []
    discs = []
    for end in (along.min() + ball_px - 0.5, along.max() - ball_px + 0.5):
        centre = mean + end * axis
        inside = np.hypot(*(points - centre).T) <= ball_px
        rows, cols = blob.rows[inside], blob.cols[inside]
        if rows.size < 4:
            return []
        x, y = int(cols.min()), int(rows.min())
        w, h = int(cols.max()) - x + 1, int(rows.max()) - y + 1
        disc = Blob(
            float(centre[0]),
            float(centre[1]),
            int(rows.size),
            (x, y, w, h),
            1.0,
            blob.confidence,
            rows,
            cols,
            from_pixels=False,
        )
        discs.append(disc)
    return discs


TOGETHER = 1.2
"""The goal's predicted centre and a look-alike's nearer than this are together: a blob
near them may be either [m]."""
CLEAR_MARGIN = 0.4
"""A blob is the goal's, not a look-alike's beside it, when it lies this much nearer the
goal's prediction than the look-alike's [m] (the measured centre's noise)."""
MAX_COAST = 3.0
"""The filters coast through a blob that may be the goal or a look-alike for at most this
long [s]; then they take the blob nearest their prediction."""
OTHER_MATCH = 1.0
"""A blob this near a look-alike's prediction is that look-alike seen again [m]."""
OTHER_COAST = 1.5
"""A look-alike unseen is moved on at its velocity for at most this long [s]."""
OTHER_FORGET = 3.0
"""A look-alike not seen for this long is forgotten [s]."""
OTHER_CONFIRM = 5
"""A look-alike is one once seen this many times in its window (a third of a second at
15 frames/s): the blobs of a noisy image's noise that pass for balls are not."""


class _Other:
    """A look-alike's sightings [s, m, m], its velocity fitted to them."""

    def __init__(self, t: float, x: float, y: float) -> None:
        self.seen: deque[tuple[float, float, float]] = deque([(t, x, y)])
        self.vx = self.vy = 0.0

    @property
    def t(self) -> float:
        return self.seen[-1][0]

    def at(self, t: float) -> tuple[float, float]:
        """Where it should be at ``t`` [m] (moved on for at most :data:`OTHER_COAST`)."""
        t_last, x, y = self.seen[-1]
        age = min(t - t_last, OTHER_COAST)
        return x + self.vx * age, y + self.vy * age

    def add(self, t: float, x: float, y: float, window: float, top_speed: float) -> None:
        seen = self.seen
        seen.append((t, x, y))
        while t - seen[0][0] > window:
            seen.popleft()
        if t - seen[0][0] < 0.25 * window:
            return
        ts, xs, ys = (np.array(column) for column in zip(*seen, strict=True))
        vx, vy = (float(np.polyfit(ts - t, values, 1)[0]) for values in (xs, ys))
        scale = min(1.0, top_speed / max(math.hypot(vx, vy), 1e-9))
        self.vx, self.vy = vx * scale, vy * scale


class LookAlikes:
    """The moving blobs of the goal's look that the tracker did not take for it, as world
    positions with velocities fitted over ``window`` [s] of sightings (the tracker's
    odometry's world), so that a blob where the goal and one of them are together is not
    taken for the goal by chance."""

    def __init__(self, window: float, top_speed: float) -> None:
        self._others: list[_Other] = []
        self._window, self._top_speed = window, top_speed

    def near(self, t: float, goal: tuple[float, float]) -> tuple[float, float] | None:
        """The predicted centre of the look-alike together with the goal's ``goal`` [m] at
        ``t``, if one is."""
        where = [other.at(t) for other in self._others if len(other.seen) >= OTHER_CONFIRM]
        together = [w for w in where if math.dist(w, goal) < TOGETHER]
        return min(together, key=lambda w: math.dist(w, goal), default=None)

    def observe(self, t: float, centres: Sequence[tuple[float, float]]) -> None:
        """The centres [m] of this frame's plausible blobs not taken for the goal."""
        for x, y in centres:
            match = min(self._others, key=lambda o: math.dist(o.at(t), (x, y)), default=None)
            if match is not None and math.dist(match.at(t), (x, y)) <= OTHER_MATCH:
                match.add(t, x, y, self._window, self._top_speed)
            else:
                self._others.append(_Other(t, x, y))
        self._others = [o for o in self._others if t - o.t <= OTHER_FORGET]


def pick(
    goal: tuple[float, float],
    other: tuple[float, float] | None,
    centres: Sequence[tuple[float, float]],
) -> int | None:
    """Which of the admitted blobs' ``centres`` [m] (best first by the filters' innovations)
    is the goal's, with the goal predicted at ``goal`` and a look-alike at ``other`` [m]
    (None: none is together with it): the first, where none is; else the one that the
    assignment of the two predictions to two blobs (or of one blob to the nearer) gives the
    goal, when it is clearly the goal's (:data:`CLEAR_MARGIN`); None: coast."""
    if other is None:
        return 0
    if len(centres) == 1:
        c = centres[0]
        return 0 if math.dist(c, goal) + CLEAR_MARGIN < math.dist(c, other) else None
    pairs = [(i, j) for i in range(len(centres)) for j in range(len(centres)) if i != j]

    def cost(i: int, j: int) -> float:
        return math.dist(centres[i], goal) ** 2 + math.dist(centres[j], other) ** 2

    i, j = min(pairs, key=lambda pair: cost(*pair))
    return i if math.sqrt(cost(j, i)) - math.sqrt(cost(i, j)) > CLEAR_MARGIN else None


class Sightings:
    """The goal's measured centres [s, m, m] over the last ``window`` [s] of its track (a
    sighting after ``gap`` [s] without one starts a new track), and where they put it."""

    def __init__(self, window: float, gap: float) -> None:
        self.seen: deque[tuple[float, float, float]] = deque()
        self._window, self._gap = window, gap

    def remember(self, t: float, x: float, y: float) -> None:
        seen = self.seen
        if seen and t - seen[-1][0] > self._gap:
            seen.clear()  # a new track: the old one says nothing of the goal's velocity
        seen.append((t, x, y))
        while t - seen[0][0] > self._window:
            seen.popleft()

    def predicted(self, t: float, horizon: float | None) -> tuple[float, float]:
        """Where the goal should be at ``t`` [m]: its last measured position moved on (for
        at most ``horizon`` [s]; None: no bound) at the world velocity fitted to the
        sightings (held if they span under a quarter of the window). At least one sighting."""
        seen = self.seen
        t_last, x_last, y_last = seen[-1]
        if seen[-1][0] - seen[0][0] < 0.25 * self._window:
            return x_last, y_last
        ts, xs, ys = (np.array(column) for column in zip(*seen, strict=True))
        ts = ts - t_last
        vx, vy = (float(np.polyfit(ts, values, 1)[0]) for values in (xs, ys))
        age = t - t_last if horizon is None else min(t - t_last, horizon)
        return x_last + vx * age, y_last + vy * age


class Together:
    """Which of a frame's admitted blobs is the goal's where look-alikes are about: the
    look-alikes followed (:class:`LookAlikes`), and how long the filters have coasted
    among them (at most :data:`MAX_COAST`)."""

    def __init__(self, window: float, top_speed: float) -> None:
        self.lookalikes = LookAlikes(window, top_speed)
        self._coast_from: float | None = None

    def choose(
        self,
        t: float,
        goal: tuple[float, float],
        centres: Sequence[tuple[float, float]],
        merged: Sequence[bool],
        seen: Sequence[tuple[float, float]],
    ) -> int | None:
        """The index of the goal's blob among the admitted ``centres`` [m] (best first by
        the filters' innovations; ``merged``: which are two balls in one), the goal
        predicted at ``goal`` [m]; None: coast. ``seen``: every plausible blob's centre,
        the look-alikes' sightings but for the one chosen."""
        index = pick(goal, self.lookalikes.near(t, goal), centres)
        if index is not None and merged[index]:
            index = None
        if index is None:
            self._coast_from = t if self._coast_from is None else self._coast_from
            if t - self._coast_from <= MAX_COAST:
                return None
            index = 0  # together too long: the blob nearest the filters' prediction
        self._coast_from = None
        self.lookalikes.observe(t, [c for c in seen if c != centres[index]])
        return index


def split_blob(
    blob: Blob,
    values: np.ndarray,
    inside: np.ndarray,
    ball: tuple[float, float, float],
    tracking: bool,
) -> list[Blob]:
    """A blob as the things it shows: two parts by depth (:func:`split_by_depth`; one where
    the other is a sliver); else, while ``tracking``, two balls side by side as two discs
    (:func:`split_merged`), or none for two balls in one that cannot be parted (one behind
    the other); else itself.
    ``values``: the depth [m] at each of its pixels, ``inside`` at its interior's; ``ball``:
    the goal's radius [m], the focal length [px] and ``camera.depth_noise``."""
    radius, fx, depth_noise = ball
    apart = depth_apart(inside, radius, depth_noise)
    parts = split_by_depth(blob, values, inside, apart) or [blob]
    if len(parts) > 1 or not tracking or not np.isfinite(inside).any():
        return parts
    ball_px = fx * radius / (np.nanmin(inside) + radius)
    if not (is_merged(blob, ball_px) and round_shape(blob)):
        return parts
    return split_merged(blob, ball_px)
