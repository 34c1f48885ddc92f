"""The random obstacle field over many seeds, `dynamic` + `vision`: collisions, capture
rate and the causes of failures.

Run: ``python benchmarks/clutter_seeds.py [--seeds 50] [--workers 2]``. Each seed draws its
own obstacle field and goal manoeuvres. Prints a table and writes ``clutter_seeds.json``.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from pbtrack.output.files import atomic_open
from pbtrack.resolve import load_scenario
from pbtrack.sensors.lidar import set_ray_threads
from pbtrack.sim.runner import run_scenario

KEYS = (
    "captured",
    "end_reason",
    "capture_time",
    "collisions",
    "min_clearance",
    "time_in_avoidance",
    "back_offs",
    "longest_loss_s",
    "los_rmse_in_view_deg",
    "detection_rate",
    "circle_fit_centre_rmse",
    "circle_fit_radius_rmse",
    "wall_time_s",
)


def one(seed: int) -> dict:
    set_ray_threads(1)  # the pool's workers use the cores already
    scenario = load_scenario(
        "clutter_random",
        {"seed": seed, "robot.actuation": "dynamic", "perception.mode": "vision"},
    )
    metrics = run_scenario(scenario).metrics
    return {"seed": seed, **{k: metrics.get(k) for k in KEYS}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default="clutter_seeds.json")
    args = parser.parse_args()
    start = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, range(args.seeds)))
    caught = [r for r in rows if r["captured"]]
    collided = [r for r in rows if r["collisions"]]
    print(
        "| seed | caught | end | capture [s] | collisions | min clearance [m] | longest loss [s] |"
    )
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        clearance = "—" if r["min_clearance"] is None else f"{r['min_clearance']:.2f}"
        capture = "—" if r["capture_time"] is None else f"{r['capture_time']:.1f}"
        print(
            f"| {r['seed']} | {'yes' if r['captured'] else 'NO'} | {r['end_reason']} | "
            f"{capture} | {r['collisions']} | {clearance} | {r['longest_loss_s']:.1f} |"
        )
    print(
        f"\n{len(caught)}/{len(rows)} caught ({100 * len(caught) / len(rows):.0f} %), "
        f"{len(collided)} with a collision, in {time.perf_counter() - start:.0f} s "
        f"with {args.workers} workers"
    )
    with atomic_open(Path(args.out)) as f:
        json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
