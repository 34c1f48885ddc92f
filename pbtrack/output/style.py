"""One style for every figure and video frame: sizes, fonts, and a colour for each thing
drawn (the robot, the goal, the estimate, each guidance mode), set here and nowhere else.

Matplotlib figures are drawn inside :func:`styled` (``rc_context``: a caller's own
``rcParams`` are left as they were); video frames take the same colours as RGB tuples.
Matplotlib is imported only by what draws a figure: a video, a top view or a log needs only
the colours, and loads a third of a second faster.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, ParamSpec, TypeVar

ROBOT = "#1f77b4"
GOAL = "#d62750"
DECOY = "#ff7f0e"  # a decoy: a moving look-alike of the goal (drawn apart from it)
ESTIMATE = "#2ca02c"  # what vision estimates: σ̂, r̂, the detection
TRUTH = "#303030"  # σ, r: the truth beside an estimate
OBSTACLE = "#8c8c8c"
FITTED = "#17becf"  # obstacle circles fitted to lidar returns
FIELD_OF_VIEW = "#ffd34d"
WINDOW = "#ffd34d"  # the predicted detection window in the onboard view

MODE_COLORS = {
    "navigate": ROBOT,
    "avoid": "#ff7f0e",
    "regulate": "#7f7f7f",
    "search": "#9467bd",  # not red: the goal is
}
"""A colour per guidance mode, in figures and in the videos alike."""

OUTCOME_COLORS = {
    "captured": ESTIMATE,
    "false_capture": "#d62728",
    "collision": "#d62728",
    "lost": "#ff7f0e",
    "escaped": "#ff7f0e",
    "timeout": "#7f7f7f",
}
"""A colour per way a run ends (``end_reason``), on the videos' closing frames."""

PERCEPTION_COLORS = {"oracle": TRUTH, "vision": ESTIMATE}
"""A suite's lines under the oracle and under vision, in every plot as in the videos."""

DPI = 110
RC = {
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "legend.fontsize": 8,
    "legend.framealpha": 0.85,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.4,
}

P = ParamSpec("P")
R = TypeVar("R")


def styled(draw: Callable[P, R]) -> Callable[P, R]:
    """Run a figure-drawing function under this style."""

    @functools.wraps(draw)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        with pyplot().rc_context(RC):
            return draw(*args, **kwargs)

    return wrapper


def pyplot() -> Any:
    """``matplotlib.pyplot``, on the Agg backend (files only: no window, whatever display
    there is)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def rgb(color: str | tuple[float, ...]) -> tuple[int, int, int]:
    """A colour as 8-bit RGB, for drawing into a video frame."""
    if isinstance(color, str) and len(color) == 7 and color.startswith("#"):
        return int(color[1:3], 16), int(color[3:5], 16), int(color[5:7], 16)
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(color)
    return round(255 * r), round(255 * g), round(255 * b)


def mode_rgb(mode: str, light: bool = False) -> tuple[int, int, int]:
    """A mode's colour; ``light``: lifted towards white, to read as text on a dark band."""
    r, g, b = rgb(MODE_COLORS.get(mode, TRUTH))
    if light:
        return tuple(round(c + 0.45 * (255 - c)) for c in (r, g, b))  # type: ignore[return-value]
    return r, g, b


def outcome_rgb(outcome: str) -> tuple[int, int, int]:
    """An outcome's colour lifted towards white, to read as text on a dark band."""
    r, g, b = rgb(OUTCOME_COLORS.get(outcome, OUTCOME_COLORS["timeout"]))
    return tuple(round(c + 0.35 * (255 - c)) for c in (r, g, b))  # type: ignore[return-value]


def series(label: str) -> dict[str, Any]:
    """Colour and line style for a plotted line named by its cell (``"vision, dynamic"``):
    the colour by perception, dashed under the kinematic base."""
    words = set(label.replace(",", " ").split())
    kwargs: dict[str, Any] = {"ls": "--" if "kinematic" in words else "-"}
    for name, color in PERCEPTION_COLORS.items():
        if name in words:
            kwargs["color"] = color
    return kwargs


def log_y(ax: Any) -> None:
    """A logarithmic y axis labelled in plain numbers at 1, 2 and 5 × 10^k (0.01, 0.02,
    0.05, …), readable however few decades the data span."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.set_yscale("log")
    ax.autoscale_view()
    low, high = ax.get_ylim()
    few = high / max(low, 1e-300) < 4.0  # within a factor 4, 1-2-5 would label one or none
    subs = tuple(float(k) for k in range(1, 10)) if few else (1.0, 2.0, 5.0)
    ax.yaxis.set_major_locator(LogLocator(base=10.0, subs=subs))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())


def legend_outside(ax: Any, **kwargs: Any) -> None:
    """A legend that sits beside the axes, not over the data (save the figure with
    ``bbox_inches="tight"``, or it is cut off)."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kwargs)
