"""A run's figures: the top view of its paths (as the paper draws them), σ̂ against σ, and
the polar histogram; all in the style of :mod:`pbtrack.output.style`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")  # files only: no window, whatever display there is
import matplotlib.patches as mpatches
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes

from pbtrack.output import style
from pbtrack.output.files import save_figure
from pbtrack.output.style import MODE_COLORS, styled

if TYPE_CHECKING:  # the plot worker's child draws without them (plot_worker.plain)
    from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
    from pbtrack.guidance.avoidance import Engagement

SHOWN_MODES = {"avoid", "search"}
"""A lone run's path is coloured by mode when it holds one of these: otherwise it was all
navigation (and the last approach's regulation), and one colour says it better."""


def draw_by_mode(ax: Axes, trajectory: dict[str, np.ndarray]) -> None:
    """The robot's path, each stretch in its guidance mode's colour (as in the videos)."""
    modes = trajectory["mode"]
    x, y = trajectory["robot_x"], trajectory["robot_y"]
    start = 0
    for k in range(1, len(modes) + 1):
        if k == len(modes) or modes[k] != modes[start]:
            color = MODE_COLORS.get(modes[start], "k")
            ax.plot(x[start : k + 1], y[start : k + 1], color=color, lw=1.8, zorder=3)
            start = k
    present = set(modes.tolist())
    for mode, color in MODE_COLORS.items():
        if mode in present:
            ax.plot([], [], color=color, lw=1.8, label=f"robot's path: {mode}")


def draw_obstacles(
    ax: Axes,
    obstacles: Sequence[CylinderObstacle | BoxObstacle],
    edges: Sequence[Any] | None = None,
) -> None:
    """The obstacles in their own colours; ``edges``: an outline colour for each (a run's
    colour, for obstacles of that run alone)."""
    for k, obstacle in enumerate(obstacles):
        if obstacle.type == "cylinder":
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
        edge = None if edges is None else edges[k]
        patch.set(
            facecolor=obstacle.color,
            edgecolor=edge or "0.3",
            lw=2.0 if edge else 1.0,
            zorder=1,
        )
        ax.add_patch(patch)


def draw_run(
    ax: Axes,
    trajectory: dict[str, np.ndarray],
    label: str,
    color: str,
    by_mode: bool = False,
    goal_color: str | None = None,
) -> None:
    """One run: robot path (solid; in its modes' colours when ``by_mode``), goal path
    (dashed, in ``goal_color`` or the run's), start (○) and end (×) marks, the goal's end (●)."""
    rx, ry = trajectory["robot_x"], trajectory["robot_y"]
    gx, gy = trajectory["goal_x"], trajectory["goal_y"]
    if by_mode:
        draw_by_mode(ax, trajectory)
    else:
        ax.plot(rx, ry, color=color, lw=1.6, label=label, zorder=3)
    if np.ptp(gx) + np.ptp(gy) > 1e-6:
        ax.plot(gx, gy, color=goal_color or color, lw=1.0, ls="--", alpha=0.8, zorder=2)
        ax.plot(gx[-1], gy[-1], "o", color=goal_color or color, ms=5, zorder=4)
    ax.plot(rx[0], ry[0], "o", color=color, mfc="white", zorder=4)
    ax.plot(rx[-1], ry[-1], "x", color=color, ms=8, mew=2, zorder=4)
    draw_decoys(ax, trajectory)


def draw_decoys(ax: Axes, trajectory: dict[str, np.ndarray]) -> None:
    """Each decoy's path (dotted), its start (○) and its end (●), in the decoys' colour."""
    k = 0
    while f"decoy{k}_x" in trajectory:
        x, y = trajectory[f"decoy{k}_x"], trajectory[f"decoy{k}_y"]
        ax.plot(x, y, color=style.DECOY, lw=1.0, ls=":", zorder=2)
        ax.plot(x[0], y[0], "o", color=style.DECOY, mfc="white", ms=5, zorder=4)
        ax.plot(x[-1], y[-1], "o", color=style.DECOY, ms=5, zorder=4)
        k += 1


def _obstacle_edges(
    obstacles: Sequence[CylinderObstacle | BoxObstacle], runs: Sequence[tuple], colors: Sequence
) -> list[Any] | None:
    """Where runs had obstacles of their own (``runs`` items with a 4th element), the colour
    of the first run that had each obstacle, for those not shared by every run."""
    if not all(len(run) >= 4 for run in runs):
        return None
    owners = [[i for i, run in enumerate(runs) if o in run[3]] for o in obstacles]
    return [
        None if len(who) == len(runs) or not who else colors[who[0] % len(colors)] for who in owners
    ]


def _mark_detours(ax: Axes, runs: Sequence[tuple], colors: Sequence) -> None:
    """Each run's detour point P (where avoidance first switched N), labelled once where
    several fall together."""
    labelled: list[tuple[float, float]] = []
    for i, (_, trajectory, *rest) in enumerate(runs):
        for switch in (rest[0] if rest else ())[:1]:
            k = int(np.searchsorted(trajectory["t"], switch.t))
            x, y = float(trajectory["robot_x"][k]), float(trajectory["robot_y"][k])
            color = style.ROBOT if len(runs) == 1 else colors[i % len(colors)]
            ax.plot(x, y, "D", ms=6, color=color, mec="black", zorder=6)
            if all(np.hypot(x - a, y - b) > 1.5 for a, b in labelled):
                ax.annotate("P", (x, y), xytext=(5, 5), textcoords="offset points", zorder=7)
                labelled.append((x, y))
    if labelled:
        ax.plot([], [], "D", ms=6, color="0.6", mec="black", label="P: avoidance first switched N")


@styled
def plot_paths(
    path: Path,
    scenario: Scenario,
    runs: Sequence[tuple],
    title: str,
    obstacles: Sequence[CylinderObstacle | BoxObstacle] | None = None,
) -> None:
    """Write a top view of one or more runs of the same world to ``path``.

    ``runs`` holds (label, trajectory[, switches[, obstacles]]); a detour point P is marked.
    A single run is drawn in the robot's colour, or in its modes' colours when it avoided or
    searched (:data:`SHOWN_MODES`), its goal's path in the goal's colour; several runs each
    in a colour of their own, and an obstacle that only some runs had is outlined in the
    colour of the first of them.
    """
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    colors = plt.get_cmap("tab10").colors
    shown = list(scenario.obstacles if obstacles is None else obstacles)
    draw_obstacles(ax, shown, _obstacle_edges(shown, runs, colors))
    lone = len(runs) == 1
    for i, (label, trajectory, *_) in enumerate(runs):
        by_mode = lone and bool(SHOWN_MODES & set(trajectory["mode"].tolist()))
        color = style.ROBOT if lone else colors[i % len(colors)]
        goal_color = style.GOAL if lone else None
        draw_run(ax, trajectory, label, color, by_mode=by_mode, goal_color=goal_color)
    _mark_detours(ax, runs, colors)
    _path_legend(ax, scenario, runs, shown)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    if len(ax.get_legend_handles_labels()[1]) > 7:  # a long legend would hide paths
        fig.set_size_inches(9.0, 6.0)  # room beside the map for it
        style.legend_outside(ax)
    else:
        ax.legend(loc="best")
    fig.tight_layout()
    save_figure(path, fig)
    plt.close(fig)


def _path_legend(
    ax: Axes,
    scenario: Scenario,
    runs: Sequence[tuple],
    obstacles: Sequence[CylinderObstacle | BoxObstacle],
) -> None:
    """The legend's entries for what every run shares: starts, ends, goal, obstacles."""
    lone, first = len(runs) == 1, runs[0][1]
    mark = style.ROBOT if lone else "0.3"
    if any(np.ptp(r[1]["goal_x"]) + np.ptp(r[1]["goal_y"]) > 1e-6 for r in runs):
        goal_label = "goal's path, ● its end" + ("" if lone else " (the run's colour)")
        ax.plot([], [], color=style.GOAL if lone else "0.3", lw=1.0, ls="--", label=goal_label)
    ax.plot(
        first["goal_x"][0],
        first["goal_y"][0],
        "*",
        color=style.GOAL,
        ms=14,
        zorder=5,
        label="goal's start",
    )
    if "decoy0_x" in first:
        ax.plot([], [], color=style.DECOY, lw=1.0, ls=":", label="decoy's path, ○ start, ● end")
    ax.plot([], [], "o", color=mark, mfc="white", label="robot's start")
    ax.plot([], [], "x", color=mark, ms=8, mew=2, label="robot's end")
    if obstacles:
        own = any(_obstacle_edges(obstacles, runs, "k") or ())
        label = "obstacle (outlined: in the first of its runs' colour)" if own else "obstacle"
        proxy = mpatches.Circle((np.nan, np.nan), 1.0, fc=obstacles[0].color, ec="0.3")
        proxy.set_label(label)
        ax.add_patch(proxy)


@styled
def plot_los(path: Path, trajectory: dict[str, np.ndarray], title: str) -> None:
    """σ̂ against σ over time, and the error's size, for a vision run: on a logarithmic axis,
    so that neither the error while tracking (hundredths of a degree) nor the large one near
    capture or while searching (degrees) is cut off."""
    t = trajectory["t"]
    fig, (top, bottom) = plt.subplots(
        2, 1, figsize=(7.0, 5.2), sharex=True, gridspec_kw={"height_ratios": [2, 1]}
    )
    top.plot(t, np.degrees(trajectory["los_true"]), color=style.TRUTH, lw=1.2, label="σ (truth)")
    top.plot(
        t,
        np.degrees(trajectory["los_est"]),
        color=style.ESTIMATE,
        lw=1.1,
        ls="--",
        label="σ̂ (vision)",
    )
    top.set_ylabel("LOS angle [°]")
    top.set_title(f"{title}: line of sight")
    error = np.degrees(np.angle(np.exp(1j * (trajectory["los_est"] - trajectory["los_true"]))))
    size = np.abs(error)
    finite = size[np.isfinite(size) & (size > 0)]
    floor = max(1e-4, float(np.percentile(finite, 1)) / 2) if len(finite) else 1e-4
    bottom.semilogy(t, np.maximum(size, floor), color=style.ESTIMATE, lw=0.8)
    if len(finite):
        bottom.set_ylim(floor, max(1.0, float(finite.max()) * 2))
    searching = trajectory["mode"] == "search"
    for ax in (top, bottom):
        if searching.any():
            ax.fill_between(
                t,
                0,
                1,
                where=searching,
                color=MODE_COLORS["search"],
                alpha=0.15,
                lw=0,
                label="searching (no detection)",
                transform=ax.get_xaxis_transform(),
            )
    top.legend()
    bottom.set_ylabel("|σ̂ − σ| [°]")
    bottom.set_xlabel("t [s]")
    fig.tight_layout()
    save_figure(path, fig)
    plt.close(fig)


def _plot_circles(right: Any, engagement: Engagement, view_range: float) -> None:
    """The top view beside the histogram: the robot, the circles C_i and their tangents,
    the heading and R_view."""
    rx, ry = engagement.robot
    right.plot(rx, ry, "s", color=style.ROBOT, label="robot")
    for k, view in enumerate(engagement.views):
        c = view.circle
        right.add_patch(
            mpatches.Circle(
                (c.x, c.y),
                c.radius,
                fill=False,
                ec=MODE_COLORS["avoid"],
                label=None if k else "C_i",
            )
        )
        reach = view.range * np.cos(view.half_width)
        for beta in (view.beta1, view.beta2):
            right.plot(
                [rx, rx + reach * np.cos(beta)],
                [ry, ry + reach * np.sin(beta)],
                color=MODE_COLORS["avoid"],
                lw=0.7,
                label="tangents β_i1, β_i2" if (k, beta) == (0, view.beta1) else None,
            )
    right.plot(
        [rx, rx + view_range * np.cos(engagement.heading)],
        [ry, ry + view_range * np.sin(engagement.heading)],
        color=style.ROBOT,
        lw=1.2,
        label="heading",
    )
    right.add_patch(
        mpatches.Circle((rx, ry), view_range, fill=False, ls=":", ec="0.5", label="R_view")
    )
    right.set_aspect("equal", adjustable="datalim")
    right.set_xlabel("x [m]")
    right.set_ylabel("y [m]")
    right.set_title("circles C_i, their tangents, the heading")


@styled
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
        color=MODE_COLORS["avoid"],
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
    left.legend()
    _plot_circles(right, engagement, view_range)
    style.legend_outside(right)
    fig.tight_layout()
    save_figure(path, fig)
    plt.close(fig)
