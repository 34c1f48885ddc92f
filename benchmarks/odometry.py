"""``chase_vision`` with the odometry dead-reckoned (``robot.odometry_noise``): none, a
typical Husky's (wheel encoders and a calibrated MEMS gyro, as assumed here) and five times
that, over seeds: caught?, capture time, the LOS error against the true LOS (which holds
the odometry's heading error) and relative to the robot's heading (perception's alone).

Run: ``python benchmarks/odometry.py [--seeds 5] [--workers 1]``. Prints a table.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor

from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario

TYPICAL = {"speed": 0.02, "speed_scale": 0.01, "yaw_rate": 0.0005, "yaw_rate_bias": 0.001}
"""σ 2 % of the speed per tick, a 1 % scale error, 0.03 °/s/√Hz, a 0.06 °/s bias."""
LEVELS = {"off": None, "typical": TYPICAL, "5x": {k: 5 * v for k, v in TYPICAL.items()}}
KEYS = (
    "captured",
    "capture_time",
    "los_rmse_in_view_deg",
    "bearing_rmse_deg",
    "odometry_yaw_rmse_deg",
    "odometry_final_position_error",
)


def one(job: tuple[str, int]) -> dict:
    level, seed = job
    noise = LEVELS[level]
    overrides = {} if noise is None else {"robot.odometry_noise": noise}
    metrics = run_scenario(load_scenario("chase_vision", overrides, seed=seed)).metrics
    return {"level": level, "seed": seed, **{k: metrics.get(k) for k in KEYS}}


def _cell(value: object) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--workers", type=int, default=1)
    args = parser.parse_args()
    jobs = [(level, seed) for level in LEVELS for seed in range(args.seeds)]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, jobs))
    print("| level | seed | " + " | ".join(KEYS) + " |")
    print("|---" * (len(KEYS) + 2) + "|")
    for row in rows:
        print("| " + " | ".join(_cell(row[k]) for k in ("level", "seed", *KEYS)) + " |")


if __name__ == "__main__":
    main()
