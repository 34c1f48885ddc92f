"""`camera.render_window` off against on: what it costs in tracking, and what it saves.

Run: ``python benchmarks/render_window.py [--out runs/eval/render_window] [--workers 2]``.
It runs the suite ``benchmarks/suites/render_window.yaml`` with ``pbtrack eval`` (or
finishes it, when ``--out`` already holds part of it), then prints, per block, off and on:
episodes caught, capture time, LOS RMSE, detection rate, false detections, collisions,
the smallest clearance, the share of the image rendered, and the realtime factor. The same
seeds run in both, so the columns compare run for run. Writes the table's figures to
``render_window.json`` in ``--out``.
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path
from typing import Any

from pbtrack.eval.results import ResultsLog
from pbtrack.eval.run import evaluate
from pbtrack.output.files import write_json

SUITE = Path(__file__).resolve().parent / "suites" / "render_window.yaml"


def _median(values: list[float]) -> float | None:
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def summarise(records: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        on = r["overrides"]["camera.render_window"]
        key = f"{r['block']}, render_window {'on' if on else 'off'}"
        groups.setdefault(key, []).append(r)
    rows = {}
    for key, group in sorted(groups.items()):
        ok = [r for r in group if r["status"] == "ok"]
        m = [r["metrics"] for r in ok]
        clearances = [x["min_clearance"] for x in m if x["min_clearance"] is not None]
        rows[key] = {
            "episodes": len(group),
            "failed": len(group) - len(ok),
            "caught": sum(bool(x["captured"]) for x in m),
            "capture_time_median": _median([x["capture_time"] for x in m]),
            "los_rmse_in_view_deg_median": _median([x["los_rmse_in_view_deg"] for x in m]),
            "los_rmse_in_view_deg_max": max((x["los_rmse_in_view_deg"] or 0.0) for x in m)
            if m
            else None,
            "detection_rate_median": _median([x["detection_rate"] for x in m]),
            "false_detections": sum(x["false_detections"] or 0 for x in m),
            "episodes_with_collision": sum(bool(x["collisions"]) for x in m),
            "min_clearance": min(clearances) if clearances else None,
            "render_fraction_median": _median([x["render_fraction"] for x in m]),
            "realtime_factor_median": _median([r["timing"]["realtime_factor"] for r in ok]),
            "wall_time_s_sum": sum(r["timing"]["wall_time_s"] for r in ok),
        }
    return rows


def _cell(value: Any, digits: int) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("runs/eval/render_window"))
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    resume = (args.out / "results.jsonl").exists()
    evaluate(str(SUITE), args.out, workers=args.workers, resume=resume)
    rows = summarise(ResultsLog(args.out / "results.jsonl").read())
    print(
        "| block, render_window | caught | capture [s] median | LOS RMSE [°] median / max | "
        "detection rate median | false detections | runs with a collision | "
        "min clearance [m] | rendered share median | realtime factor median | wall [s] |"
    )
    print("|---" * 11 + "|")
    for key, r in rows.items():
        print(
            f"| {key} | {r['caught']}/{r['episodes']} | {_cell(r['capture_time_median'], 2)} | "
            f"{_cell(r['los_rmse_in_view_deg_median'], 4)} / "
            f"{_cell(r['los_rmse_in_view_deg_max'], 4)} | "
            f"{_cell(r['detection_rate_median'], 3)} | {r['false_detections']} | "
            f"{r['episodes_with_collision']} | {_cell(r['min_clearance'], 3)} | "
            f"{_cell(r['render_fraction_median'], 3)} | {_cell(r['realtime_factor_median'], 1)} | "
            f"{r['wall_time_s_sum']:.0f} |"
        )
    write_json(args.out / "render_window.json", rows)


if __name__ == "__main__":
    main()
