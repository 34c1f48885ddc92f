"""What ``--log mcap`` costs: ``chase_vision`` (320×240, to its capture) with and without the
log, on one world, alternating, after a warm-up of each.

Run: ``python benchmarks/log_cost.py [--repeats 5]``. Not part of the tests; needs the mcap
extra. Prints the median wall time of each, their ratio and the log's size.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from pbtrack.output.mcap_log import McapLog
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scenario", default="chase_vision")
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    plain: list[float] = []
    logged: list[float] = []
    size = 0
    with World() as world, tempfile.TemporaryDirectory() as folder:
        for repeat in range(args.repeats + 1):  # the first of each is a warm-up
            plain_s = run_scenario(scenario, world).metrics["wall_time_s"]
            path = Path(folder) / f"run{repeat}.mcap"
            logs = [lambda episode, path=path: McapLog(path, episode)]
            logged_s = run_scenario(scenario, world, logs=logs).metrics["wall_time_s"]
            size = path.stat().st_size
            if repeat:
                plain.append(plain_s)
                logged.append(logged_s)
    a, b = statistics.median(plain), statistics.median(logged)
    print(
        f"{args.scenario}: {a:.3f} s without the log, {b:.3f} s with it "
        f"(median of {args.repeats}): ×{b / a:.3f}; run.mcap {size / 1e6:.2f} MB"
    )


if __name__ == "__main__":
    main()
