"""Figures of the vision pipeline: per-stage cost of a control tick at three resolutions,
the realtime factor of `chase_vision` with and without video, and LOS accuracy and
detection rate for every bundled vision scenario.

Run: ``python benchmarks/vision.py [--repeats 5]``. Not part of the test suite.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time

from pbtrack.assets import bundled_scenarios
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World

STAGES = ("render", "detect", "perception", "guidance", "physics", "world", "record", "evaluation")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--accuracy-only", action="store_true", help="only the per-scenario accuracy table"
    )
    args = parser.parse_args()
    with World() as world:
        if not args.accuracy_only:
            timing_table(world, args.repeats)
        accuracy_table(world)
    if not args.accuracy_only:
        whole_process(args.repeats)


def timing_table(world: World, repeats: int) -> None:
    print(
        "Per-stage cost of one control tick (60 Hz; camera at 15 Hz), chase_vision, "
        f"median of {repeats} runs [ms/tick]:"
    )
    print("| resolution | " + " | ".join(STAGES) + " | total | realtime factor |")
    print("|---|" + "---|" * (len(STAGES) + 2))
    for width, height in ((160, 120), (320, 240), (640, 480)):
        scenario = load_scenario("chase_vision", {"camera.width": width, "camera.height": height})
        runs = [run_scenario(scenario, world).metrics for _ in range(repeats)]
        per_tick = {
            stage: statistics.median(
                m["stage_seconds"].get(stage, 0.0) * 1e3 / m["ticks"] for m in runs
            )
            for stage in STAGES
        }
        total = statistics.median(m["wall_time_s"] * 1e3 / m["ticks"] for m in runs)
        rtf = statistics.median(m["realtime_factor"] for m in runs)
        print(
            f"| {width}×{height} | "
            + " | ".join(f"{per_tick[s]:.3f}" for s in STAGES)
            + f" | {total:.3f} | {rtf:.2f} |"
        )


def accuracy_table(world: World) -> None:
    print("\nEvery bundled vision scenario (as written):")
    print(
        "| scenario | caught | capture [s] | LOS RMSE [°] | LOS p95 [°] | LOS-rate RMSE [°/s] "
        "| detection rate | false detections | longest loss [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name in bundled_scenarios():
        scenario = load_scenario(name)
        if scenario.perception.mode != "vision":
            continue
        m = run_scenario(scenario, world).metrics
        capture = "—" if m["capture_time"] is None else f"{m['capture_time']:.2f}"
        print(
            f"| {name} | {'yes' if m['captured'] else 'NO'} | {capture} | "
            f"{m['los_rmse_in_view_deg']:.3f} | {m['los_p95_deg']:.3f} | "
            f"{m['los_rate_rmse_deg_s']:.3f} | {m['detection_rate']:.4f} | "
            f"{m['false_detections']} | {m['longest_loss_s']:.2f} |",
            flush=True,
        )


def whole_process(repeats: int) -> None:
    print(f"\n`pbtrack run chase_vision` as a user runs it (whole process, median of {repeats}):")
    for extra in ([], ["--video"]):
        walls, factors = [], []
        for _ in range(repeats):
            with tempfile.TemporaryDirectory() as out:
                start = time.perf_counter()
                done = subprocess.run(
                    [sys.executable, "-m", "pbtrack", "run", "chase_vision", "--out", out, *extra],
                    check=True,
                    capture_output=True,
                    text=True,
                )
                walls.append(time.perf_counter() - start)
                factors.append(float(done.stdout.split("× real time")[0].rsplit(" ", 1)[1]))
        label = " ".join(extra) or "(no video)"
        print(
            f"- {label}: in-loop realtime factor {statistics.median(factors):.1f}x, "
            f"whole process {statistics.median(walls):.1f} s"
        )


if __name__ == "__main__":
    main()
