"""Small drawing helpers for video frames (RGB uint8 arrays, drawn in place with OpenCV)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import cv2
import numpy as np

FONT = cv2.FONT_HERSHEY_SIMPLEX
WHITE = (255, 255, 255)

Color = tuple[int, int, int]


def text(
    image: np.ndarray,
    words: str,
    origin: tuple[int, int],
    scale: float,
    color: Color = WHITE,
    thickness: int = 1,
) -> int:
    """Write ``words`` with its baseline's left end at ``origin``; the x just after it."""
    cv2.putText(image, words, origin, FONT, scale, color, thickness, cv2.LINE_AA)
    return origin[0] + cv2.getTextSize(words, FONT, scale, thickness)[0][0]


def text_width(words: str, scale: float, thickness: int = 1) -> int:
    return cv2.getTextSize(words, FONT, scale, thickness)[0][0]


def spans(
    image: np.ndarray, pieces: Sequence[tuple[str, Color]], origin: tuple[int, int], scale: float
) -> int:
    """Write coloured pieces one after another on a line; the x after the last."""
    x, y = origin
    for words, color in pieces:
        x = text(image, words, (x, y), scale, color)
    return x


def darken(image: np.ndarray, top: int, bottom: int, keep: float = 0.4) -> None:
    """Darken rows [top, bottom) of ``image`` to ``keep`` of their brightness: a translucent
    band that light text reads on, whatever is behind it."""
    band = image[max(0, top) : max(0, bottom)]
    if band.size:
        cv2.convertScaleAbs(band, dst=band, alpha=keep)


def dashed_line(
    image: np.ndarray,
    start: tuple[float, float],
    end: tuple[float, float],
    color: Color,
    thickness: int = 1,
    dash: float = 8.0,
) -> None:
    """A dashed line from ``start`` to ``end`` [px]: dashes and gaps of ``dash`` px."""
    (x0, y0), (x1, y1) = start, end
    length = math.hypot(x1 - x0, y1 - y0)
    if not math.isfinite(length):
        return
    steps = max(1, min(2000, int(length / dash)))
    for k in range(0, steps, 2):
        a, b = k / steps, min(1.0, (k + 1) / steps)
        cv2.line(
            image,
            (round(x0 + a * (x1 - x0)), round(y0 + a * (y1 - y0))),
            (round(x0 + b * (x1 - x0)), round(y0 + b * (y1 - y0))),
            color,
            thickness,
            cv2.LINE_AA,
        )


def dashed_rectangle(
    image: np.ndarray, box: tuple[int, int, int, int], color: Color, dash: float = 5.0
) -> None:
    """The outline of ``box`` (left, top, right, bottom) [px], dashed."""
    left, top, right, bottom = box
    corners = [(left, top), (right, top), (right, bottom), (left, bottom), (left, top)]
    for a, b in itertools.pairwise(corners):
        dashed_line(image, a, b, color, 1, dash)


def nice_step(span: float, lines: int = 6) -> float:
    """A round grid step (1, 2 or 5 × 10^k) that cuts ``span`` into about ``lines`` parts."""
    raw = max(span, 1e-9) / lines
    power = 10.0 ** math.floor(math.log10(raw))
    for factor in (1.0, 2.0, 5.0, 10.0):
        if raw <= factor * power * 1.001:
            return factor * power
    return 10.0 * power


def polylines_finite(
    image: np.ndarray, points: np.ndarray, color: Color, thickness: int = 1
) -> None:
    """Draw ``points`` (n × 2, float px) as lines, broken wherever a point is not finite."""
    finite = np.all(np.isfinite(points), axis=1)
    if not finite.any():
        return
    edges = np.flatnonzero(np.diff(np.r_[0, finite.astype(np.int8), 0]))
    runs = [
        np.round(np.clip(points[a:b], -1e5, 1e5)).astype(np.int32)
        for a, b in zip(edges[::2], edges[1::2], strict=True)
    ]
    cv2.polylines(image, runs, False, color, thickness, cv2.LINE_AA)
