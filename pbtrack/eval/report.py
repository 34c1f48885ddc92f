"""Reports of a suite, from ``results.jsonl`` alone: ``summary.md``, ``summary.csv`` and plots.

Per cell (a block and one level of each of its factors): episodes, failures, capture rate
with a 95 % Wilson interval, median and 90th-percentile capture time over the episodes
that caught the goal, median LOS RMSE, mean detection rate, collisions and the smallest
clearance.
"""

from __future__ import annotations

import csv
import io
import itertools
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only: no window, whatever display there is
import matplotlib.pyplot as plt
import numpy as np

from pbtrack.eval.episode import RANGE_EDGES
from pbtrack.eval.intervals import wilson
from pbtrack.eval.speed_ratio import plot_capture_vs_speed_ratio
from pbtrack.output import style
from pbtrack.output.files import save_figure, write_text
from pbtrack.output.style import log_y, styled

PERCEPTION, ACTUATION, NAV_CONSTANT, MANOEUVRE = (
    "perception.mode",
    "robot.actuation",
    "guidance.N",
    "manoeuvre",
)


@dataclass(frozen=True)
class CellRow:
    block: str
    cell: dict[str, str]
    episodes: int
    failed: int
    captured: int
    capture_rate: float | None
    ci_low: float | None
    ci_high: float | None
    capture_time_median: float | None  # [s]
    capture_time_p90: float | None  # [s]
    los_rmse_in_view_deg: float | None  # median over the episodes, over camera frames
    detection_rate: float | None  # mean over the episodes
    collisions: int  # contact events, all episodes together
    episodes_with_collision: int
    min_clearance: float | None  # [m], smallest over the episodes
    los_rmse_all_deg: float | None = None  # median over the episodes, over every tick
    false_captures: int = 0  # episodes that claimed a capture where the goal was not
    tracking_rate: float | None = None  # mean over the episodes
    wrong_target_fraction: float | None = None  # mean over the episodes
    collision_rate: float | None = None  # share of the episodes with a collision


def summarise(records: Sequence[dict[str, Any]]) -> list[CellRow]:
    """One row per cell, in the order cells first appear."""
    groups: dict[tuple[str, tuple[tuple[str, str], ...]], list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        groups[(record["block"], tuple(record["cell"].items()))].append(record)
    return [_row(block, dict(cell), group) for (block, cell), group in groups.items()]


def _row(block: str, cell: dict[str, str], group: list[dict[str, Any]]) -> CellRow:
    ok = [r["metrics"] for r in group if r["status"] == "ok"]
    n, caught = len(ok), sum(bool(m["captured"]) for m in ok)
    times = np.array([m["capture_time"] for m in ok if m["captured"]], dtype=float)

    def present(key: str) -> list[float]:
        return [m[key] for m in ok if m.get(key) is not None]

    rmse, rmse_all = present("los_rmse_in_view_deg"), present("los_rmse_all_deg")
    detection, clearances = present("detection_rate"), present("min_clearance")
    tracking, wrong = present("tracking_rate"), present("wrong_target_fraction")
    with_collision = sum(bool(m.get("collisions")) for m in ok)
    low = high = None
    if n:
        low, high = wilson(caught, n)
    return CellRow(
        block=block,
        cell=cell,
        episodes=n,
        failed=len(group) - n,
        captured=caught,
        capture_rate=caught / n if n else None,
        ci_low=low,
        ci_high=high,
        capture_time_median=float(np.median(times)) if len(times) else None,
        capture_time_p90=float(np.percentile(times, 90)) if len(times) else None,
        los_rmse_in_view_deg=float(np.median(rmse)) if rmse else None,
        detection_rate=float(np.mean(detection)) if detection else None,
        collisions=int(sum(m.get("collisions") or 0 for m in ok)),
        episodes_with_collision=with_collision,
        min_clearance=min(clearances) if clearances else None,
        los_rmse_all_deg=float(np.median(rmse_all)) if rmse_all else None,
        false_captures=sum(m.get("end_reason") == "false_capture" for m in ok),
        tracking_rate=float(np.mean(tracking)) if tracking else None,
        wrong_target_fraction=float(np.mean(wrong)) if wrong else None,
        collision_rate=with_collision / n if n else None,
    )


def captures_outside_the_radius(records: Sequence[dict[str, Any]]) -> list[str]:
    """The episodes scored ``captured`` whose true minimum range never reached their capture
    radius (an inconsistency: capture is the truth's), and those that cannot be checked (an
    older pbtrack's records, without ``capture_radius``); their ids."""
    failed = []
    for r in records:
        m = r.get("metrics") or {}
        if r.get("status") != "ok" or not m.get("captured"):
            continue
        radius = m.get("capture_radius")
        if radius is None or m.get("min_range") is None or m["min_range"] > radius:
            failed.append(r["id"])
    return failed


def factor_names(rows: Sequence[CellRow]) -> list[str]:
    names: list[str] = []
    for row in rows:
        names += [f for f in row.cell if f not in names]
    return names


def write_reports(
    out: Path,
    records: Sequence[dict[str, Any]],
    title: str = "",
    description: str = "",
    command: str = "",
) -> list[Path]:
    """Write ``summary.md``, ``summary.csv`` and the plots into ``out``; their paths."""
    rows = summarise(records)
    written = [out / "summary.md", out / "summary.csv"]
    write_text(written[0], summary_markdown(rows, records, title, description, command))
    write_text(written[1], summary_csv(rows))
    for name, plot in (
        ("capture_vs_N.png", plot_capture_vs_n),
        ("vision_vs_oracle.png", plot_vision_vs_oracle),
        ("los_error_vs_range.png", plot_error_vs_range),
        ("factor_sweeps.png", plot_factor_sweeps),
        ("capture_vs_speed_ratio.png", plot_capture_vs_speed_ratio),
    ):
        if plot(out / name, rows, records):
            written.append(out / name)
    return written


# -- tables -------------------------------------------------------------------------------
def _fmt(value: float | None, digits: int = 2, percent: bool = False) -> str:
    if value is None:
        return "—"
    return f"{100 * value:.0f} %" if percent else f"{value:.{digits}f}"


def summary_markdown(
    rows: Sequence[CellRow],
    records: Sequence[dict[str, Any]],
    title: str,
    description: str,
    command: str,
) -> str:
    factors = factor_names(rows)
    one_factor = len(sweeps(rows)) == len({r.block for r in rows}) and len(factors) > 1
    if one_factor:  # a factor per block: its levels in one column
        factors = ["level"]
        rows = [replace(r, cell={"level": next(iter(r.cell.values()))}) for r in rows]
    failed = sum(r.failed for r in rows)
    lines = [f"# {title or 'Evaluation'}", ""]
    if description:
        lines += [description.strip(), ""]
    if command:
        lines += ["Made by:", "", "```", command, "```", ""]
    seconds = sum((r.get("timing") or {}).get("episode_s", 0.0) for r in records)
    lines += [
        f"{len(records)} episodes in {len(rows)} cells, {failed} failed; "
        f"{seconds / 60:.1f} episode-minutes of compute.",
        "",
        "| block | " + " | ".join(factors) + " | episodes | caught | capture rate (95 % CI) "
        "| capture time median / p90 [s] | LOS RMSE every tick / in view [°] | tracking rate "
        "| wrong target | collision rate "
        "| min clearance [m] |",
        "|---" * (len(factors) + 10) + "|",
    ]
    lines += [_summary_row(row, factors) for row in rows]
    outside = captures_outside_the_radius(records)
    lines += [
        "",
        "Capture is the truth's: the true range within the capture radius. Capture rate: "
        "caught / episodes that ran, with a Wilson 95 % interval; capture times over the "
        'episodes that caught the goal; "(n false)": episodes that claimed a capture with the '
        "goal truly farther (not caught). LOS RMSE, median over episodes, while the goal is "
        "more than 2 m away: at every control tick from the first sighting on, the goal in "
        "view or not, and over the frames with the goal in view. Tracking rate (mean): the "
        "share of frames with the goal in view and the accepted detection on it; wrong "
        "target (mean): the share of accepted detections not on the goal. Under `oracle` "
        "they are 0, 1 and 0 by construction. Collision rate: the share of episodes with a "
        "contact, and the contact events in all.",
        "",
        f"Check: every captured episode came within its capture radius ({len(outside)} did "
        "not" + (": " + ", ".join(f"`{i}`" for i in outside[:20]) if outside else "") + ").",
    ]
    failures = [r for r in records if r["status"] != "ok"]
    if failures:
        lines += ["", "## Failed episodes", ""]
        lines += [f"- `{r['id']}`: {r.get('error', '?')}" for r in failures[:50]]
    return "\n".join(lines) + "\n"


def _summary_row(row: CellRow, factors: Sequence[str]) -> str:
    """One cell's line of the summary's table."""
    rate = (
        "—"
        if row.capture_rate is None
        else f"{_fmt(row.capture_rate, percent=True)} "
        f"({_fmt(row.ci_low, percent=True)}–{_fmt(row.ci_high, percent=True)})"
    )
    levels = [row.cell.get(f, "") for f in factors]
    episodes = f"{row.episodes}" + (f" (+{row.failed} failed)" if row.failed else "")
    caught = f"{row.captured}" + (f" ({row.false_captures} false)" if row.false_captures else "")
    times = f"{_fmt(row.capture_time_median, 1)} / {_fmt(row.capture_time_p90, 1)}"
    hit = row.collision_rate
    collisions = (
        _fmt(hit, percent=True)
        if not hit
        else f"{100 * hit:.{1 if hit < 0.1 else 0}f} % ({row.collisions})"
    )
    return (
        f"| {row.block} | " + " | ".join(levels) + f" | {episodes} | {caught} | {rate} | {times} | "
        f"{_fmt(row.los_rmse_all_deg, 3)} / {_fmt(row.los_rmse_in_view_deg, 3)} | "
        f"{_fmt(row.tracking_rate, 3)} | {_fmt(row.wrong_target_fraction, 3)} | {collisions} | "
        f"{_fmt(row.min_clearance, 2)} |"
    )


def summary_csv(rows: Sequence[CellRow]) -> str:
    factors = factor_names(rows)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    fields = [k for k in asdict(rows[0]) if k != "cell"] if rows else []
    writer.writerow(["block", *factors, *fields[1:]])
    for row in rows:
        values = asdict(row)
        writer.writerow(
            [row.block, *(row.cell.get(f, "") for f in factors)]
            + ["" if values[k] is None else values[k] for k in fields[1:]]
        )
    return buffer.getvalue()


# -- plots --------------------------------------------------------------------------------
def _label(cell: dict[str, str], leave_out: set[str]) -> str:
    return ", ".join(v for k, v in cell.items() if k not in leave_out) or "all"


@styled
def plot_capture_vs_n(path: Path, rows: Sequence[CellRow], _: Any) -> bool:
    """Capture rate (with its interval) and median capture time against N, one panel pair
    per manoeuvre, one line per combination of the other factors."""
    rows = [r for r in rows if NAV_CONSTANT in r.cell and r.episodes]
    if not rows:
        return False
    panels = sorted({r.cell.get(MANOEUVRE, "") for r in rows})
    fig, axes = plt.subplots(
        2, len(panels), figsize=(4.2 * len(panels), 6.5), squeeze=False, sharex=True
    )
    for j, panel in enumerate(panels):
        lines: dict[str, list[CellRow]] = defaultdict(list)
        for r in rows:
            if r.cell.get(MANOEUVRE, "") == panel:
                lines[_label(r.cell, {NAV_CONSTANT, MANOEUVRE})].append(r)
        dodge = 0.03 * (len(lines) - 1)  # lines side by side, so that equal ones both show
        for k, (label, members) in enumerate(sorted(lines.items())):
            members.sort(key=lambda r: float(r.cell[NAV_CONSTANT]))
            shift = -dodge / 2 + (dodge * k / (len(lines) - 1) if len(lines) > 1 else 0.0)
            n = [float(r.cell[NAV_CONSTANT]) + shift for r in members]
            rate = np.array([r.capture_rate for r in members], dtype=float)
            err = np.array(
                [[r.capture_rate - r.ci_low, r.ci_high - r.capture_rate] for r in members],  # type: ignore[operator]
                dtype=float,
            ).T
            look = style.series(label)
            axes[0, j].errorbar(n, rate, yerr=err, marker="o", capsize=3, label=label, **look)
            times = [
                np.nan if r.capture_time_median is None else r.capture_time_median for r in members
            ]
            axes[1, j].plot(n, times, marker="o", label=label, **look)
        axes[0, j].set_title(f"{panel}: capture rate" if panel else "capture rate")
        axes[0, j].set_ylim(-0.05, 1.05)
        axes[0, j].set_ylabel("capture rate (95 % interval)")
        axes[1, j].set_ylabel("median capture time [s]")
        axes[1, j].set_xlabel("N")
    axes[0, -1].legend(loc="lower right")
    fig.tight_layout()
    save_figure(path, fig)
    plt.close(fig)
    return True


@styled
def plot_vision_vs_oracle(path: Path, _: Any, records: Sequence[dict[str, Any]]) -> bool:
    """Capture time under vision against oracle, episode by episode (same cell otherwise,
    same seed)."""
    by_key: dict[tuple[Any, ...], dict[str, dict[str, Any]]] = defaultdict(dict)
    for r in records:
        if r["status"] != "ok" or PERCEPTION not in r["cell"]:
            continue
        others = tuple((k, v) for k, v in r["cell"].items() if k != PERCEPTION)
        by_key[(r["block"], others, r["seed"])][r["cell"][PERCEPTION]] = r["metrics"]
    pairs = [(p["oracle"], p["vision"], key) for key, p in by_key.items() if len(p) == 2]
    if not pairs:
        return False
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    groups: dict[str, list[tuple[float, float]]] = defaultdict(list)
    lost = 0
    for oracle, vision, key in pairs:
        if oracle["captured"] and vision["captured"]:
            actuation = dict(key[1]).get(ACTUATION, "")
            groups[actuation].append((oracle["capture_time"], vision["capture_time"]))
        elif oracle["captured"] != vision["captured"]:
            lost += 1
    low, top = np.inf, 1.0
    for label, points in sorted(groups.items()):
        xy = np.array(points)
        ax.scatter(xy[:, 0], xy[:, 1], s=14, alpha=0.7, label=label or "episode")
        low, top = min(low, float(xy.min())), max(top, float(xy.max()))
    low = 0.0 if not np.isfinite(low) else low
    pad = 0.08 * max(top - low, 1.0)  # the axes span the data, not 0 to the data
    low, top = max(0.0, low - pad), top + pad
    ax.plot([low, top], [low, top], color="0.5", lw=1, ls="--", label="equal times")
    ax.set_xlim(low, top)
    ax.set_ylim(low, top)
    ax.set_aspect("equal")
    ax.set_xlabel("capture time, oracle [s]")
    ax.set_ylabel("capture time, vision [s]")
    ax.set_title(f"{len(pairs)} paired episodes; caught by only one of the two: {lost}")
    return _finish(path, fig, ax)


@styled
def plot_error_vs_range(path: Path, _: Any, records: Sequence[dict[str, Any]]) -> bool:
    """The vision LOS error against the range to the goal: per range bin, the median over
    episodes of each episode's RMSE in that bin, with the interquartile band."""
    groups: dict[str, list[list[float | None]]] = defaultdict(list)
    for r in records:
        bins = (r.get("metrics") or {}).get("los_error_by_range")
        if r["status"] == "ok" and bins:
            groups[r["cell"].get(ACTUATION, "")].append(bins)
    if not groups:
        return False
    centres = np.array([0.5 * (a + b) for a, b in itertools.pairwise(RANGE_EDGES)])
    halves = np.diff(RANGE_EDGES) / 2.0
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    last = 0
    for label, episodes in sorted(groups.items()):
        values = np.array([[np.nan if v is None else v for v in e] for e in episodes])
        has = ~np.all(np.isnan(values), axis=0)
        last = max(last, int(np.flatnonzero(has).max()) if has.any() else 0)
        low, median, high = np.nanpercentile(values[:, has], [25, 50, 75], axis=0)
        ax.errorbar(
            centres[has],
            median,
            xerr=halves[has],
            yerr=[median - low, high - median],
            marker="o",
            capsize=3,
            label=f"{label or 'vision'} ({len(episodes)} episodes)",
            **style.series(f"vision {label}"),
        )
    ax.set_xlim(0.0, RANGE_EDGES[last + 1])  # out to the farthest bin with data
    log_y(ax)
    key = "median over episodes; bars: the range bin\nand the interquartile range"
    ax.plot([], [], " ", label=key)
    ax.set_xlabel("range to the goal [m]")
    ax.set_ylabel("LOS RMSE [°]")
    ax.set_title("Vision LOS error against range")
    return _finish(path, fig, ax)


def sweeps(rows: Sequence[CellRow]) -> dict[str, list[CellRow]]:
    """The blocks that sweep one factor (every cell has one, and there are 2 levels or more):
    block → its rows, levels in the suite's order."""
    blocks: dict[str, list[CellRow]] = defaultdict(list)
    for row in rows:
        blocks[row.block].append(row)
    return {
        block: members
        for block, members in blocks.items()
        if len(members) >= 2 and all(len(r.cell) == 1 for r in members)
        if len({next(iter(r.cell)) for r in members}) == 1
    }


@styled
def plot_factor_sweeps(path: Path, rows: Sequence[CellRow], _: Any) -> bool:
    """One row of panels per one-factor block: capture rate (with its 95 % interval), LOS
    RMSE over frames and over every tick, and median capture time, against the levels."""
    fig = factor_sweeps_figure(rows)
    if fig is None:
        return False
    save_figure(path, fig)
    plt.close(fig)
    return True


def factor_sweeps_figure(rows: Sequence[CellRow]) -> Any:
    """The figure of :func:`plot_factor_sweeps`, or None when no block sweeps one factor."""
    blocks = sweeps(rows)
    if not blocks:
        return None
    fig, axes = plt.subplots(len(blocks), 3, figsize=(12.0, 2.3 * len(blocks)), squeeze=False)
    for i, (block, members) in enumerate(blocks.items()):
        levels = [next(iter(r.cell.values())) for r in members]
        x = np.arange(len(levels))
        rate = np.array([np.nan if r.capture_rate is None else r.capture_rate for r in members])
        low = np.array([np.nan if r.ci_low is None else r.ci_low for r in members])
        high = np.array([np.nan if r.ci_high is None else r.ci_high for r in members])
        axes[i, 0].errorbar(x, rate, yerr=[rate - low, high - rate], marker="o", capsize=3)
        axes[i, 0].set_ylim(-0.05, 1.05)
        axes[i, 0].set_ylabel(f"{block}\ncapture rate")
        _los_panel(axes[i, 1], x, members)
        times = np.array(
            [np.nan if r.capture_time_median is None else r.capture_time_median for r in members]
        )
        axes[i, 2].plot(x, times, marker="o")
        axes[i, 2].set_ylim(0.0, 1.1 * np.nanmax([*times, 1.0]))
        axes[i, 2].set_ylabel("capture time [s]")
        if np.all(np.isnan(times)):
            axes[i, 2].text(
                0.5, 0.5, "no captures", transform=axes[i, 2].transAxes, ha="center",
                va="center", color="0.4",
            )  # fmt: skip
        for ax in axes[i]:
            ax.set_xticks(x, levels, fontsize=7, rotation=15)
            ax.set_xlim(x[0] - 0.3, x[-1] + 0.3)
        axes[i, 1].set_xlabel(next(iter(members[0].cell)))  # the factor swept
    axes[0, 1].legend(fontsize=7)
    axes[0, 0].set_title("capture rate (95 % interval)")
    axes[0, 1].set_title("LOS RMSE, median over episodes")
    axes[0, 2].set_title("median capture time")
    fig.tight_layout()
    return fig


def _los_panel(ax: Any, x: np.ndarray, members: Sequence[CellRow]) -> None:
    """LOS RMSE over every tick and over the frames in view on a log axis; an exact 0 (the
    oracle's) is drawn as ▼ on the axis' floor, and no line runs down to it."""
    series = {
        "every tick": np.array(
            [np.nan if r.los_rmse_all_deg is None else r.los_rmse_all_deg for r in members]
        ),
        "in view": np.array(
            [np.nan if r.los_rmse_in_view_deg is None else r.los_rmse_in_view_deg for r in members]
        ),
    }
    positive = np.concatenate([v[v > 0] for v in series.values()])
    floor = positive.min() / 3.0 if positive.size else 1e-3
    zeros = False
    for (label, values), color in zip(series.items(), ("C0", "C1"), strict=True):
        ax.plot(x, np.where(values > 0, values, np.nan), marker="o", color=color, label=label)
        at_zero = values == 0
        if at_zero.any():
            zeros = True
            ax.plot(x[at_zero], np.full(at_zero.sum(), floor), "v", color=color, ms=7)
    log_y(ax)
    ax.set_ylim(bottom=floor / 1.5)
    if zeros:
        ax.plot([], [], "v", color="0.4", label="0 (exact)")
    ax.set_ylabel("LOS RMSE [°]")


def _finish(path: Path, fig: Any, ax: Any) -> bool:
    ax.legend()
    fig.tight_layout()
    save_figure(path, fig)
    plt.close(fig)
    return True
