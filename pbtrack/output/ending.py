"""A video's closing frame: its last frame darkened, under a banner that says how the run
ended as it was judged (captured, a false capture, lost, escaped, timed out, a collision),
when, and at what true range."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import cv2
import numpy as np

from pbtrack.output import style
from pbtrack.output.draw import FONT, WHITE, darken, text, text_width

if TYPE_CHECKING:
    from pbtrack.sim.sinks import Ending

HOLD = 1.5
"""How long a video holds its closing frame [s]."""

TITLES = {
    "captured": "CAPTURED",
    "false_capture": "FALSE CAPTURE",
    "lost": "LOST",
    "escaped": "ESCAPED",
    "timeout": "TIMEOUT",
    "collision": "COLLISION",
}
"""The banner's title for each ``end_reason``."""

LIGHT = (215, 215, 215)


def held_frames(fps: float) -> int:
    """How many times a video at ``fps`` [frames/s] writes its closing frame."""
    return max(1, round(HOLD * fps))


def ending_lines(ending: Ending, narrow: bool = False) -> list[str]:
    """The banner's title, then when and at what true range the run ended, then why
    (``narrow``: the time and the range on lines of their own, without the why)."""
    title = TITLES.get(ending.outcome, ending.outcome.replace("_", " ").upper())
    when, where = f"t = {ending.t:.2f} s", f"true range {ending.range_true:.2f} m"
    if narrow:
        return [title, when, where]
    radius = f"{ending.capture_radius:.2f} m"
    why = {
        "captured": f"the goal within the capture radius, {radius}",
        "false_capture": f"claimed with the goal truly farther than {radius}",
        "lost": "the tracker gave the goal up, out of sight too long",
        "escaped": "the goal got beyond the escape range",
        "timeout": "the run's time ran out",
        "collision": "the robot hit an obstacle",
    }
    lines = [title, f"{when}   {where}"]
    return lines + ([why[ending.outcome]] if ending.outcome in why else [])


def closing_frame(last: np.ndarray, ending: Ending) -> np.ndarray:
    """``last`` (H×W×3 RGB, left as it is) darkened, with the banner across its middle:
    the outcome in its colour, then the time and the true range at the end. Text sizes
    follow the frame's width (a 320-px view as the reference) and shrink to fit it."""
    image = last.copy()
    height, width = image.shape[:2]
    darken(image, 0, height, keep=0.45)
    k = min(max(width / 320.0, 0.5), 2.0)
    title, *details = ending_lines(ending, narrow=width < 240)
    title_scale, title_thickness = _fit(title, 1.1 * k, max(1, round(2 * k)), width)
    detail_scale = min(_fit(line, max(0.45 * k, 0.4), 1, width)[0] for line in details)
    title_height = cv2.getTextSize(title, FONT, title_scale, title_thickness)[0][1]
    detail_height = cv2.getTextSize("Tg", FONT, detail_scale, 1)[0][1]
    gap = max(4, round(10 * k))
    block = title_height + len(details) * (detail_height + gap)
    top = (height - block) // 2
    darken(image, top - 2 * gap, top + block + 2 * gap, keep=0.35)
    y = top + title_height
    x = (width - text_width(title, title_scale, title_thickness)) // 2
    text(image, title, (x, y), title_scale, style.outcome_rgb(ending.outcome), title_thickness)
    for n, line in enumerate(details):
        y += gap + detail_height
        x = (width - text_width(line, detail_scale)) // 2
        text(image, line, (x, y), detail_scale, WHITE if n == 0 else LIGHT)
    return image


def _fit(words: str, scale: float, thickness: int, width: int) -> tuple[float, int]:
    """``scale`` (and ``thickness``), made smaller where ``words`` would not fit in 92 % of
    ``width`` [px]."""
    room = 0.92 * width
    needed = text_width(words, scale, thickness)
    if needed > room:
        scale *= room / needed
        thickness = max(1, math.floor(thickness * room / needed + 0.5))
    return scale, thickness
