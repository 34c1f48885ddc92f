"""Where the goal's ball lies in an image: its projection, the blob's inner pixels and
apparent radius, and the window a tracker looks in. Pure: no PyBullet."""

from __future__ import annotations

import math

import numpy as np

from pbtrack import footprint
from pbtrack.perception.blob import Blob
from pbtrack.sensors.frame import Frame, Window
from pbtrack.sensors.intrinsics import Intrinsics

BODY_MARGIN = 0.03
"""How far beyond the robot's footprint and deck a depth is still taken for its body [m]."""


def project(
    pose: tuple[np.ndarray, np.ndarray],
    point: np.ndarray,
    intrinsics: Intrinsics,
    near: float,
    radius: float,
) -> tuple[float, float, float] | None:
    """Where a ball of ``radius`` [m] centred at ``point`` [m] appears from a camera at
    ``pose``, through its lens: (u, v, apparent radius) [px]; None nearer than ``near`` [m]
    or behind."""
    position, rotation = pose
    local = rotation.T @ (point - position)
    if local[2] <= near:
        return None
    k = intrinsics
    u, v = k.distort(k.fx * local[0] / local[2] + k.cx, k.fy * local[1] / local[2] + k.cy)
    return u, v, k.fx * radius / local[2]


def apparent_radius(blob: Blob) -> float:
    """The ball's radius in the image [px]: from the blob's area, or, for a ball cut by the
    image's edge, half its longer side (the uncut diameter)."""
    return max(blob.radius, 0.5 * max(blob.bbox[2], blob.bbox[3]))


def detection_window(intrinsics: Intrinsics, predicted: tuple[float, float, float]) -> Window:
    """(top, bottom, left, right) [px] of the window around a predicted blob (u, v, radius)."""
    u, v, radius = predicted
    half = max(24, math.ceil(4.0 * radius))
    height, width = intrinsics.height, intrinsics.width
    top = min(height - 1, max(0, int(v) - half))
    left = min(width - 1, max(0, int(u) - half))
    return (
        top,
        min(height, max(top + 1, int(v) + half + 1)),
        left,
        min(width, max(left + 1, int(u) + half + 1)),
    )


def off_the_robot(
    rows: np.ndarray,
    cols: np.ndarray,
    depths: np.ndarray,
    frame: Frame,
    intrinsics: Intrinsics,
    base: tuple[float, float, float],
) -> np.ndarray:
    """Which of the pixels (``rows``, ``cols``) with depths ``depths`` [m] do not show the
    robot's own body: their points, put in the world by the frame's pose, are outside the
    box of its footprint up to its deck (:mod:`pbtrack.footprint`, and
    :data:`BODY_MARGIN`) about the base at ``base`` (x, y [m], yaw [rad]). What the robot
    knows of its own geometry, as a real one's self-mask. The goal passes through the robot:
    within about 0.8 m of the base the ball's own low pixels fall in the box too and are
    left out, which biases a disc's range a few centimetres long there."""
    points = np.column_stack([cols, rows]).astype(np.float64)
    if intrinsics.distortion is not None:
        points = intrinsics.undistort_points(points)
    x = (points[:, 0] - intrinsics.cx) / intrinsics.fx * depths
    y = (points[:, 1] - intrinsics.cy) / intrinsics.fy * depths
    world = frame.position + np.column_stack([x, y, depths]) @ frame.rotation.T
    bx, by, yaw = base
    dx, dy = world[:, 0] - bx, world[:, 1] - by
    c, s = math.cos(yaw), math.sin(yaw)
    along, across = c * dx + s * dy, -s * dx + c * dy
    body = (
        (np.abs(along) <= 0.5 * footprint.LENGTH + BODY_MARGIN)
        & (np.abs(across) <= 0.5 * footprint.WIDTH + BODY_MARGIN)
        & (world[:, 2] <= footprint.DECK_HEIGHT + BODY_MARGIN)
    )
    return ~body


def in_whole_image(found: list[Blob], window: tuple[int, int, int, int]) -> list[Blob]:
    """Blobs found in ``window`` (top, bottom, left, right) [px], in the whole image's
    coordinates; none when one is cut by the window's edge (it may be bigger than it looks:
    the whole image is to be searched)."""
    top, bottom, left, right = window
    height, width = bottom - top, right - left
    for d in found:
        x, y, w, h = d.bbox
        if x == 0 or y == 0 or x + w == width or y + h == height:
            return []
    shifted = []
    for d in found:
        in_rows, in_cols = d.rows + top, d.cols + left
        bbox = (d.bbox[0] + left, d.bbox[1] + top, d.bbox[2], d.bbox[3])
        u, v = d.u + left, d.v + top
        if d.from_pixels and in_rows.size:  # the centroid as a whole-image search gives it:
            # the mean of the whole image's coordinates, their exact sum over their number
            u, v = float(in_cols.sum()) / in_cols.size, float(in_rows.sum()) / in_rows.size
        shifted.append(  # (not dataclasses.replace: a tenth of its cost)
            Blob(
                u=u,
                v=v,
                area=d.area,
                bbox=bbox,
                roundness=d.roundness,
                confidence=d.confidence,
                rows=in_rows,
                cols=in_cols,
                from_pixels=d.from_pixels,
                own_pixels=d.own_pixels,
                range=d.range,
            )
        )
    return shifted


def nearest_depth(
    blob: Blob,
    frame: Frame,
    intrinsics: Intrinsics,
    base: tuple[float, float, float],
    interior: bool,
) -> float | None:
    """The nearest valid depth on the blob [m] (a real sensor's depth has holes), of its
    interior's pixels where ``interior``, leaving out a detector's disc's or box's pixels
    that show the robot at ``base`` (x, y, yaw) [m, m, rad]; None where no pixel has one."""
    rows, cols = blob.interior if interior else (blob.rows, blob.cols)
    depths = frame.depth_at(rows, cols)
    if not blob.own_pixels:  # a detector's disc or box: not what shows the robot itself
        depths = depths[off_the_robot(rows, cols, depths, frame, intrinsics, base)]
    depths = depths[np.isfinite(depths)]
    return float(np.min(depths)) if depths.size else None


class NearestDepths:
    """:func:`nearest_depth` of one frame's candidates, through ``intrinsics`` and of their
    interiors where ``interior``, each worked out once (a tracker asks when it judges a
    candidate, and again when it measures it); :meth:`clear` for the next frame."""

    def __init__(self, intrinsics: Intrinsics, interior: bool) -> None:
        self._intrinsics, self._interior = intrinsics, interior
        self._known: dict[int, tuple[Blob, float | None]] = {}

    def clear(self) -> None:
        self._known.clear()

    def of(self, blob: Blob, frame: Frame, base: tuple[float, float, float]) -> float | None:
        """The blob's nearest depth in ``frame``, the robot at ``base`` (x, y, yaw)."""
        known = self._known.get(id(blob))
        if known is None:  # the blob is held with it: its id is not another's this frame
            nearest = nearest_depth(blob, frame, self._intrinsics, base, self._interior)
            known = self._known[id(blob)] = (blob, nearest)
        return known[1]
