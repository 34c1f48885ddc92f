"""Timings of the foundation: one Ex. 1 run's realtime factor and `pbtrack paper`'s wall time.

Run: ``python benchmarks/foundation.py [--repeats 5]``. Prints medians over the repeats.
Not part of the test suite (tests never assert wall time).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time

from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    scenario = load_scenario("paper/ex1_stationary")
    factors, walls = [], []
    with World() as world:
        for _ in range(args.repeats):
            metrics = run_scenario(scenario, world).metrics
            factors.append(metrics["realtime_factor"])
            walls.append(metrics["wall_time_s"])
    print(
        f"Ex. 1 (N = 3, kinematic + oracle, {metrics['sim_time']:.2f} s simulated): "
        f"realtime factor median {statistics.median(factors):.0f}x "
        f"(min {min(factors):.0f}, max {max(factors):.0f}), "
        f"wall {statistics.median(walls) * 1e3:.1f} ms, over {args.repeats} runs"
    )

    paper_walls = []
    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "pbtrack", "paper", "--out", out],
                check=True,
                capture_output=True,
            )
            paper_walls.append(time.perf_counter() - start)
    print(
        f"pbtrack paper (all experiments, figures and report, whole process): wall median "
        f"{statistics.median(paper_walls):.2f} s (min {min(paper_walls):.2f}, "
        f"max {max(paper_walls):.2f}), over {args.repeats} runs"
    )


if __name__ == "__main__":
    main()
