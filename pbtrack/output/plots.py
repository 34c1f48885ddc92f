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

from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
from pbtrack.guidance.avoidance import Engagement
from pbtrack.output.files import save_figure


def draw_by_mode(ax: Axes, trajectory: dict[str, np.ndarray]) -> None:
    """The robot's path coloured by guidance mode (navigate, avoid, regulate, search)."""
    modes = trajectory["mode"]
    x, y = trajectory["robot_x"], trajectory["robot_y"]
    start = 0
    for k in range(1, len(modes) + 1):
        if k == len(modes) or modes[k] != modes[start]:
            ax.plot(
                x[start : k + 1],
                y[start : k + 1],
                color=MODE_COLORS.get(modes[start], "k"),
                lw=3.0,
                alpha=0.45,
                solid_capstyle="butt",
                zorder=2,
            )
            start = k
    for mode, color in MODE_COLORS.items():
        if mode in set(modes):
            ax.plot([], [], color=color, lw=3.0, alpha=0.45, label=mode)


def draw_obstacles(ax: Axes, obstacles: Sequence[CylinderObstacle | BoxObstacle]) -> None:
    for obstacle in obstacles:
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
        patch.set(facecolor=obstacle.color, edgecolor="0.3", zorder=1)
        ax.add_patch(patch)


def draw_run(
    ax: Axes, trajectory: dict[str, np.ndarray], label: str, color: str, thin: bool = False
) -> None:
    """One run: robot path (solid), goal path (dashed), start (○) and end (× caught) marks."""
    rx, ry = trajectory["robot_x"], trajectory["robot_y"]
    gx, gy = trajectory["goal_x"], trajectory["goal_y"]
    ax.plot(rx, ry, color=color, lw=0.9 if thin else 1.6, label=label, zorder=3)
    if np.ptp(gx) + np.ptp(gy) > 1e-6:
        ax.plot(gx, gy, color=color, lw=1.0, ls="--", alpha=0.7, zorder=2)
    ax.plot(rx[0], ry[0], "o", color=color, mfc="white", zorder=4)
    ax.plot(rx[-1], ry[-1], "x", color=color, ms=8, mew=2, zorder=4)


MODE_COLORS = {
    "navigate": "tab:blue",
    "avoid": "tab:orange",
    "regulate": "0.5",
    "search": "tab:red",
}


def plot_paths(
    path: Path,
    scenario: Scenario,
    runs: Sequence[tuple],
    title: str,
    obstacles: Sequence[CylinderObstacle | BoxObstacle] | None = None,
) -> None:
    """Write a top view of one or more runs of the same world to ``path``.

    ``runs`` holds (label, trajectory[, switches]); a detour point P (where avoidance first
    switched N) is marked. A single run is drawn coloured by guidance mode.
    """
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    draw_obstacles(ax, scenario.obstacles if obstacles is None else obstacles)
    colors = plt.get_cmap("tab10").colors
    for i, (label, trajectory, *rest) in enumerate(runs):
        if len(runs) == 1:
            draw_by_mode(ax, trajectory)
        draw_run(ax, trajectory, label, colors[i % len(colors)], thin=len(runs) == 1)
        for switch in (rest[0] if rest else ())[:1]:
            k = int(np.searchsorted(trajectory["t"], switch.t))
            ax.plot(
                trajectory["robot_x"][k],
                trajectory["robot_y"][k],
                "D",
                ms=6,
                color=colors[i % len(colors)],
                mec="black",
                zorder=6,
            )
            ax.annotate(
                "P",
                (trajectory["robot_x"][k], trajectory["robot_y"][k]),
                fontsize=8,
                xytext=(4, 4),
                textcoords="offset points",
            )
    first = runs[0][1]
    if any(np.ptp(r[1]["goal_x"]) + np.ptp(r[1]["goal_y"]) > 1e-6 for r in runs):
        ax.plot([], [], color="0.3", lw=1.0, ls="--", label="goal path (dashed)")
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


def plot_histogram(path: Path, engagement: Engagement, view_range: float) -> None:
    """The polar histogram H(γ) when avoidance first engaged, with the heading and the LOS
    (the paper's Fig. 5), beside a top view of the circles C_i."""
    fig, (left, right) = plt.subplots(
        1, 2, figsize=(10.0, 4.2), gridspec_kw={"width_ratios": [1.6, 1]}
    )
    gammas = np.degrees(engagement.gammas)
    left.fill_between(
        gammas,
        engagement.histogram,
        step="mid",
        color="tab:orange",
        alpha=0.6,
        label="H(γ) = r_i / R_view",
    )
    heading = np.degrees(np.angle(np.exp(1j * engagement.heading)))
    los = np.degrees(np.angle(np.exp(1j * engagement.los)))
    left.axvline(heading, color="tab:blue", lw=1.5, label="heading Nσ + c")
    left.axvline(los, color="crimson", lw=1.0, ls="--", label="LOS σ")
    left.set_xlim(-180, 180)
    left.set_ylim(0, 1.05)
    left.set_xlabel("γ [°]")
    left.set_ylabel("distance ratio")
    left.set_title(f"polar histogram at t = {engagement.t:.2f} s, (38)/(39)")
    left.legend(fontsize=8)
    left.grid(True, alpha=0.3)
    rx, ry = engagement.robot
    right.plot(rx, ry, "s", color="tab:blue", label="robot")
    for view in engagement.views:
        c = view.circle
        right.add_patch(mpatches.Circle((c.x, c.y), c.radius, fill=False, ec="tab:orange"))
        reach = view.range * np.cos(view.half_width)
        for beta in (view.beta1, view.beta2):
            right.plot(
                [rx, rx + reach * np.cos(beta)],
                [ry, ry + reach * np.sin(beta)],
                color="tab:orange",
                lw=0.7,
            )
    right.plot(
        [rx, rx + view_range * np.cos(engagement.heading)],
        [ry, ry + view_range * np.sin(engagement.heading)],
        color="tab:blue",
        lw=1.2,
    )
    right.add_patch(mpatches.Circle((rx, ry), view_range, fill=False, ls=":", ec="0.5"))
    right.set_aspect("equal", adjustable="datalim")
    right.set_title("circles C_i, tangents β_i1, β_i2, heading")
    right.grid(True, alpha=0.3)
    fig.tight_layout()
    save_figure(path, fig, dpi=110)
    plt.close(fig)
