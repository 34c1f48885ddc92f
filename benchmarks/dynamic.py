"""Figures of the dynamic (skid-steer) base: step responses, agreement with the kinematic
robot on Ex. 1 and Ex. 4, and the realtime factor of a dynamic Ex. 1 run.

Run: ``python benchmarks/dynamic.py [--repeats 5]``. Not part of the test suite.
"""

from __future__ import annotations

import argparse
import math
import statistics

from pbtrack.actuation.response import step_response
from pbtrack.analysis import path_deviation
from pbtrack.paper import experiment_runs
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World


def _fmt(value: float | None, spec: str = ".3f") -> str:
    return "—" if value is None else format(value, spec)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    with World() as world:
        print("Step responses (from rest; 10–90 % rise time, peak overshoot, mean of last 1 s):")
        print(
            "| v cmd [m/s] | ω cmd [rad/s] | heading [°] | v rise [s] | v overshoot | ω rise [s] "
            "| ω overshoot | settled v | settled ω |"
        )
        print("|---|---|---|---|---|---|---|---|---|")
        for speed, yaw_rate in ((0.8, 0.3), (0.4, -0.6), (1.0, 0.0), (0.0, 1.0)):
            for heading in (0.0, 30.0, 45.0, 90.0):
                r = step_response(speed, yaw_rate, math.radians(heading), world=world)
                (v_rise, w_rise), (v_over, w_over) = r.rise_times(), r.overshoots()
                v_set, w_set = r.settled()
                print(
                    f"| {speed} | {yaw_rate} | {heading:g} | {_fmt(v_rise, '.2f')} | "
                    f"{100 * v_over:.0f} % | {_fmt(w_rise, '.2f')} | {100 * w_over:.0f} % | "
                    f"{v_set:.4f} | {w_set:.4f} |"
                )

        print("\nDynamic vs kinematic (path gap at equal arc length, capture-time ratio):")
        print(
            "| experiment | run | kinematic capture [s] | dynamic capture [s] | ratio | gap [m] |"
        )
        print("|---|---|---|---|---|---|")
        for name in ("paper/ex1_stationary", "paper/ex4_line"):
            for label, variant in experiment_runs(load_scenario(name)):
                kin = run_scenario(load_scenario(name, variant), world)
                dyn = run_scenario(
                    load_scenario(name, {**variant, "robot.actuation": "dynamic"}), world
                )
                ratio = dyn.metrics["capture_time"] / kin.metrics["capture_time"]
                print(
                    f"| {name} | {label} | {kin.metrics['capture_time']:.2f} | "
                    f"{dyn.metrics['capture_time']:.2f} | {ratio:.4f} | "
                    f"{path_deviation(kin.trajectory, dyn.trajectory):.3f} |"
                )

        scenario = load_scenario("paper/ex1_stationary", {"robot.actuation": "dynamic"})
        factors = [
            run_scenario(scenario, world).metrics["realtime_factor"] for _ in range(args.repeats)
        ]
    print(
        f"\nDynamic Ex. 1 (N = 3): realtime factor median {statistics.median(factors):.1f}x "
        f"(min {min(factors):.1f}, max {max(factors):.1f}) over {args.repeats} runs"
    )


if __name__ == "__main__":
    main()
