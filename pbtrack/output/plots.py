"""Top-view path plots, drawn as the paper's figures are."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as mpatches
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes

from pbtrack.config.schema import CylinderObstacle, Scenario
from pbtrack.output.files import save_figure


def draw_obstacles(ax: Axes, scenario: Scenario) -> None:
    for obstacle in scenario.obstacles:
        if isinstance(obstacle, CylinderObstacle):
            patch = mpatches.Circle((obstacle.x, obstacle.y), obstacle.radius)
        else:
            sx, sy, _ = obstacle.size
            patch = mpatches.Rectangle(
                (obstacle.x - sx / 2, obstacle.y - sy / 2),
                sx,
                sy,
                angle=np.degrees(obstacle.yaw),
                rotation_point="center",
            )
        patch.set(facecolor="0.6", edgecolor="0.3", zorder=1)
        ax.add_patch(patch)


def draw_run(ax: Axes, trajectory: dict[str, np.ndarray], label: str, color: str) -> None:
    """One run: robot path (solid), goal path (dashed), start (○) and end (× caught) marks."""
    rx, ry = trajectory["robot_x"], trajectory["robot_y"]
    gx, gy = trajectory["goal_x"], trajectory["goal_y"]
    ax.plot(rx, ry, color=color, lw=1.6, label=label, zorder=3)
    if np.ptp(gx) + np.ptp(gy) > 1e-6:
        ax.plot(gx, gy, color=color, lw=1.0, ls="--", alpha=0.7, zorder=2)
    ax.plot(rx[0], ry[0], "o", color=color, mfc="white", zorder=4)
    ax.plot(rx[-1], ry[-1], "x", color=color, ms=8, mew=2, zorder=4)


def plot_paths(
    path: Path,
    scenario: Scenario,
    runs: Sequence[tuple[str, dict[str, np.ndarray]]],
    title: str,
) -> None:
    """Write a top view of one or more runs of the same world to ``path``."""
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    draw_obstacles(ax, scenario)
    colors = plt.get_cmap("tab10").colors
    for i, (label, trajectory) in enumerate(runs):
        draw_run(ax, trajectory, label, colors[i % len(colors)])
    first = runs[0][1]
    ax.plot(
        first["goal_x"][0],
        first["goal_y"][0],
        "*",
        color="crimson",
        ms=14,
        zorder=5,
        label="goal start",
    )
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    save_figure(path, fig, dpi=110)
    plt.close(fig)


def plot_los(path: Path, trajectory: dict[str, np.ndarray], title: str) -> None:
    """σ̂ against σ over time, and the error, for a vision run."""
    t = trajectory["t"]
    fig, (top, bottom) = plt.subplots(
        2, 1, figsize=(7.0, 5.2), sharex=True, gridspec_kw={"height_ratios": [2, 1]}
    )
    top.plot(t, np.degrees(trajectory["los_true"]), color="0.2", lw=1.2, label="σ (truth)")
    top.plot(
        t, np.degrees(trajectory["los_est"]), color="tab:red", lw=1.0, ls="--", label="σ̂ (vision)"
    )
    top.set_ylabel("LOS angle [°]")
    top.legend(fontsize=8)
    top.grid(True, alpha=0.3)
    top.set_title(f"{title}: line of sight")
    error = np.degrees(np.angle(np.exp(1j * (trajectory["los_est"] - trajectory["los_true"]))))
    bottom.plot(t, error, color="tab:red", lw=0.8)
    searching = trajectory["mode"] == "search"
    if searching.any():
        bottom.fill_between(
            t,
            0,
            1,
            where=searching,
            color="0.85",
            label="searching",
            transform=bottom.get_xaxis_transform(),
        )
        bottom.legend(fontsize=8)
    bottom.set_ylabel("σ̂ − σ [°]")
    bottom.set_xlabel("t [s]")
    bottom.grid(True, alpha=0.3)
    finite = error[np.isfinite(error)]
    if len(finite):
        bound = max(0.5, float(np.percentile(np.abs(finite), 99)) * 1.2)
        bottom.set_ylim(-bound, bound)
    fig.tight_layout()
    save_figure(path, fig, dpi=110)
    plt.close(fig)
