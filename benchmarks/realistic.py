"""Issue 14's acceptance run: `chase_vision` with `camera.preset: realistic` and
`world.appearance: randomize` on seeds 0–9, with the depth image (RGB-D) and monocular
(range from the blob's size): capture, LOS RMSE (frames and every tick), false detections,
and the range error relative to the range over frames farther than 2 m.

Run: ``python benchmarks/realistic.py [--seeds 10] [--set KEY=VALUE ...]``. Not part of the
test suite; the runs are deterministic (wall times are one run each).
"""

from __future__ import annotations

import argparse
import statistics
from typing import Any

import numpy as np

from pbtrack.config.load import parse_override
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World

PRESET: dict[str, Any] = {"camera.preset": "realistic", "world.appearance": "randomize"}


def relative_range_rmse(trajectory: dict[str, np.ndarray], frames: dict[str, np.ndarray]) -> float:
    """RMS of (r̂ − r) / r over the camera frames with the goal farther than 2 m."""
    ticks = np.searchsorted(trajectory["t"], frames["t"] - 1e-9)
    true, estimate = trajectory["range_true"][ticks], trajectory["range_est"][ticks]
    far = (true > 2.0) & np.isfinite(estimate)
    return float(np.sqrt(np.mean(((estimate[far] - true[far]) / true[far]) ** 2)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    extra = dict(parse_override(item) for item in args.set)
    print("| range from | seed | caught | capture [s] | LOS RMSE frames / all [°] | false "
          "| range RMSE [% of r] | realtime factor |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    with World() as world:
        for source in ("depth", "size"):
            factors = []
            for seed in range(args.seeds):
                overrides = {**PRESET, "perception.range": source, **extra}
                result = run_scenario(load_scenario("chase_vision", overrides, seed=seed), world)
                m = result.metrics
                assert result.frames is not None
                relative = relative_range_rmse(result.trajectory, result.frames)
                factors.append(m["realtime_factor"])
                caught = f"{m['capture_time']:.2f}" if m["captured"] else "—"
                print(
                    f"| {source} | {seed} | {'yes' if m['captured'] else 'no'} | {caught} | "
                    f"{m['los_rmse_in_view_deg']:.3f} / {m['los_rmse_all_deg']:.3f} | "
                    f"{m['false_detections']} | {100 * relative:.1f} | "
                    f"{m['realtime_factor']:.1f} |",
                    flush=True,
                )
            print(f"| {source} | median realtime factor {statistics.median(factors):.1f} |")


if __name__ == "__main__":
    main()
