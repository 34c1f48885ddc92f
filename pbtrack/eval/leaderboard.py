"""A leaderboard of a benchmark's rows (the ``tracker`` factor) across its splits (its
blocks), from one or more ``pbtrack eval`` folders' ``results.jsonl``.

An episode *succeeds* when the goal is caught (by the truth: within the capture radius) with
no collision on the way. Per split and row: the success rate with its 95 % Wilson interval,
the capture rate, the mean tracking rate (EVT-Bench's TR) and wrong-target fraction, the
share of episodes with a collision and the median capture time.
"""

from __future__ import annotations

import csv
import io
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only: no window, whatever display there is
import matplotlib.pyplot as plt
import numpy as np

from pbtrack.eval.intervals import wilson
from pbtrack.eval.suite import ROW_FACTOR
from pbtrack.output.files import save_figure
from pbtrack.output.style import styled


@dataclass(frozen=True)
class Entry:
    """One row of the leaderboard in one split."""

    split: str
    row: str
    episodes: int
    successes: int
    success_rate: float
    ci_low: float
    ci_high: float
    capture_rate: float
    tracking_rate: float | None  # mean over the episodes
    wrong_target_fraction: float | None  # mean over the episodes
    collision_rate: float
    capture_time_median: float | None  # [s], over the episodes that caught the goal


def entries(records: Sequence[dict[str, Any]]) -> list[Entry]:
    """One entry per (split, row) of the records that finished, in the order they first
    appear; records without a ``tracker`` factor are left out."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        row = record.get("cell", {}).get(ROW_FACTOR)
        if row is not None and record.get("status") == "ok":
            groups[(record["block"], row)].append(record["metrics"])
    return [_entry(split, row, group) for (split, row), group in groups.items()]


def _entry(split: str, row: str, group: list[dict[str, Any]]) -> Entry:
    n = len(group)
    succeeded = sum(bool(m["captured"]) and not m.get("collisions") for m in group)
    low, high = wilson(succeeded, n)
    times = [m["capture_time"] for m in group if m["captured"]]

    def mean(key: str) -> float | None:
        values = [m[key] for m in group if m.get(key) is not None]
        return float(np.mean(values)) if values else None

    return Entry(
        split=split,
        row=row,
        episodes=n,
        successes=succeeded,
        success_rate=succeeded / n,
        ci_low=low,
        ci_high=high,
        capture_rate=sum(bool(m["captured"]) for m in group) / n,
        tracking_rate=mean("tracking_rate"),
        wrong_target_fraction=mean("wrong_target_fraction"),
        collision_rate=sum(bool(m.get("collisions")) for m in group) / n,
        capture_time_median=float(np.median(times)) if times else None,
    )


def _percent(value: float | None) -> str:
    return "—" if value is None else f"{100 * value:.0f} %"


def markdown(table: Sequence[Entry]) -> str:
    """The success rates, rows by splits; then each split's full entries."""
    splits = list(dict.fromkeys(e.split for e in table))
    rows = list(dict.fromkeys(e.row for e in table))
    at = {(e.split, e.row): e for e in table}
    lines = [
        "| row | " + " | ".join(f"{s}: success [95 % CI]" for s in splits) + " |",
        "|---|" + "---|" * len(splits),
    ]
    for row in rows:
        cells = []
        for split in splits:
            e = at.get((split, row))
            cells.append(
                "—"
                if e is None
                else f"{e.successes}/{e.episodes} [{_percent(e.ci_low)}–{_percent(e.ci_high)}]"
            )
        lines.append(f"| {row} | " + " | ".join(cells) + " |")
    for split in splits:
        lines += [
            "",
            f"### {split}",
            "",
            "| row | success | caught | tracking rate | wrong target | collision rate | "
            "capture time (median) |",
            "|---|---|---|---|---|---|---|",
        ]
        for row in rows:
            e = at.get((split, row))
            if e is None:
                continue
            time = "—" if e.capture_time_median is None else f"{e.capture_time_median:.1f} s"
            wrong = "—" if e.wrong_target_fraction is None else f"{e.wrong_target_fraction:.3f}"
            lines.append(
                f"| {row} | {_percent(e.success_rate)} | {_percent(e.capture_rate)} | "
                f"{_percent(e.tracking_rate)} | {wrong} | {_percent(e.collision_rate)} | {time} |"
            )
    return "\n".join(lines) + "\n"


def to_csv(table: Sequence[Entry]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=list(Entry.__dataclass_fields__))
    writer.writeheader()
    for e in table:
        writer.writerow({k: "" if v is None else v for k, v in asdict(e).items()})
    return out.getvalue()


@styled
def plot(path: Path, table: Sequence[Entry]) -> None:
    """Success rate per split, a marker per row, with its 95 % interval."""
    splits = list(dict.fromkeys(e.split for e in table))
    rows = list(dict.fromkeys(e.row for e in table))
    fig, ax = plt.subplots(figsize=(7.2, 4.2))
    width = 0.8 / max(1, len(rows))
    colors = plt.get_cmap("tab10").colors
    for k, row in enumerate(rows):
        mine = [e for e in table if e.row == row]
        x = np.array([splits.index(e.split) for e in mine]) - 0.4 + width * (k + 0.5)
        rate = np.array([e.success_rate for e in mine])
        below = rate - np.array([e.ci_low for e in mine])
        above = np.array([e.ci_high for e in mine]) - rate
        ax.errorbar(
            x,
            100 * rate,
            yerr=100 * np.array([below, above]),
            fmt="o",
            color=colors[k % len(colors)],
            capsize=3,
            label=row,
        )
    ax.set_xticks(range(len(splits)), splits)
    ax.set_ylabel("success [%] (95 % interval)")
    ax.set_ylim(-3, 103)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncols=min(len(rows), 5))
    ax.set_title("caught with no collision, per split")
    fig.tight_layout()
    save_figure(path, fig)
    plt.close(fig)
