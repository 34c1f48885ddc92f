"""What ``--video`` costs per camera frame: a scenario run with and without the recording
that ``pbtrack run --video`` makes, on one world, alternating, after a warm-up of each.

Run: ``python benchmarks/video_cost.py [--repeats 5] [--scenario clutter_random]``. Not part
of the tests. Prints the median wall time of each, and their difference per camera frame:
the whole-view render a video needs, the drawing and the encoding of every video.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from pbtrack.output.video import Recording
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
    recorded: list[float] = []
    frames = 0
    with World() as world, tempfile.TemporaryDirectory() as folder:
        for repeat in range(args.repeats + 1):  # the first of each is a warm-up
            plain_s = run_scenario(scenario, world).metrics["wall_time_s"]
            out = Path(folder) / f"run{repeat}"
            with Recording(out, scenario, True, False) as recording:
                result = run_scenario(scenario, world, sinks=[recording])
            assert result.frames is not None
            frames = len(result.frames["t"])
            if repeat:
                plain.append(plain_s)
                recorded.append(result.metrics["wall_time_s"])
    a, b = statistics.median(plain), statistics.median(recorded)
    print(
        f"{args.scenario}: {a:.3f} s without --video, {b:.3f} s with it "
        f"(median of {args.repeats}), {frames} camera frames: "
        f"{1e3 * (b - a) / frames:.2f} ms per frame"
    )


if __name__ == "__main__":
    main()
