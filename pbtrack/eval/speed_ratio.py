"""The figure of capture rate against the evader's speed ratio u / v: one line per level of
the other factors (a law), with its 95 % interval, and the median capture time beneath."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from pbtrack.output import style
from pbtrack.output.files import save_figure
from pbtrack.output.style import styled

SPEED_RATIO = "speed_ratio"
"""The suite factor whose levels are u / v (the evader's speed over the robot's)."""


@styled
def plot_capture_vs_speed_ratio(path: Path, rows: Sequence[Any], _: Any) -> bool:
    """One panel pair per block that has a ``speed_ratio`` factor; False where none has."""
    rows = [r for r in rows if SPEED_RATIO in r.cell and r.episodes]
    if not rows:
        return False
    blocks = sorted({r.block for r in rows})
    fig, axes = plt.subplots(
        2, len(blocks), figsize=(5.2 * len(blocks), 6.4), squeeze=False, sharex="col"
    )
    for j, block in enumerate(blocks):
        lines: dict[str, list[Any]] = defaultdict(list)
        for r in rows:
            if r.block == block:
                label = ", ".join(v for k, v in r.cell.items() if k != SPEED_RATIO) or "all"
                lines[label].append(r)
        dodge = 0.006 * (len(lines) - 1)  # equal lines both show
        for k, (label, members) in enumerate(lines.items()):
            members.sort(key=lambda r: float(r.cell[SPEED_RATIO]))
            shift = -dodge / 2 + (dodge * k / (len(lines) - 1) if len(lines) > 1 else 0.0)
            ratio = np.array([float(r.cell[SPEED_RATIO]) for r in members])
            rate = np.array([r.capture_rate for r in members], dtype=float)
            low = np.array([r.ci_low for r in members], dtype=float)
            high = np.array([r.ci_high for r in members], dtype=float)
            look = style.series(label)
            axes[0, j].errorbar(
                ratio + shift, rate, yerr=[rate - low, high - rate], marker="o", capsize=3,
                label=label, **look,
            )  # fmt: skip
            times = [
                np.nan if r.capture_time_median is None else r.capture_time_median for r in members
            ]
            axes[1, j].plot(ratio + shift, times, marker="o", label=label, **look)
        axes[0, j].set_title(f"{block}: capture rate")
        axes[0, j].set_ylim(-0.05, 1.05)
        axes[0, j].set_ylabel("capture rate (95 % interval)")
        axes[0, j].axvline(1.0, color="0.6", lw=0.8, ls=":")
        axes[1, j].set_ylabel("median capture time [s]")
        axes[1, j].set_xlabel("evader speed / robot speed (u / v)")
        axes[0, j].legend(loc="lower left")
    fig.tight_layout()
    save_figure(path, fig)
    plt.close(fig)
    return True
