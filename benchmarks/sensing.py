"""What the camera's defects cost: `chase_vision` with each knob of the sensor model,
one at a time: capture, LOS error over frames and over every control tick, frames lost,
and the wall time each knob adds per camera frame.

Run: ``python benchmarks/sensing.py [--repeats 3] [--only TEXT]``. Not part of the tests. The runs
are deterministic; wall times are the median of ``--repeats``.
"""

from __future__ import annotations

import argparse
import statistics
from typing import Any

from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World

CASES: list[tuple[str, dict[str, Any]]] = [
    ("ideal camera", {}),
    ("noise shot 0.02, read 0.005", {"camera.noise": {"shot": 0.02, "read": 0.005}}),
    ("noise shot 0.1, read 0.03", {"camera.noise": {"shot": 0.1, "read": 0.03}}),
    *(
        (
            f"latency {latency * 1000:.0f} ms, {'fused when taken' if on else 'fused on arrival'}",
            {"camera.latency": latency, "perception.latency_compensation": on},
        )
        for latency in (0.1, 0.2, 0.5)
        for on in (True, False)
    ),
    ("gain 0.3 (dim)", {"camera.gain": 0.3}),
    ("gain 3 (bright, saturating)", {"camera.gain": 3.0}),
    ("JPEG quality 30", {"camera.jpeg_quality": 30}),
    ("depth noise 0.01·d²", {"camera.depth_noise": 0.01}),
    (
        "distortion (−0.3, 0.1, 0.001, −0.001, 0)",
        {"camera.distortion": [-0.3, 0.1, 0.001, -0.001, 0]},
    ),
    ("monocular (range from size)", {"perception.range": "size"}),
    ("jitter 0–100 ms", {"camera.jitter": 0.1}),
    ("drop rate 0.3", {"camera.drop_rate": 0.3}),
    ("drop rate 0.7", {"camera.drop_rate": 0.7}),
    ("exposure 10 ms", {"camera.exposure": 0.01}),
    ("exposure 30 ms", {"camera.exposure": 0.03}),
    ("exposure 60 ms", {"camera.exposure": 0.06}),
    ("fixed head (no tilt servo)", {"camera.tilt_rate": 0.0}),
    (
        "odometry noise (speed 2 %, gyro 0.0005 rad/s/√Hz, bias 0.001 rad/s)",
        {"robot.odometry_noise": {"speed": 0.02, "yaw_rate": 0.0005, "yaw_rate_bias": 0.001}},
    ),
    ("preset realistic", {"camera.preset": "realistic"}),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--only", default="", help="only the cases whose label has this")
    args = parser.parse_args()
    print(
        "| camera | caught | capture [s] | LOS RMSE frames / all ticks [°] | frames lost "
        "| wall per frame [ms] | realtime factor |"
    )
    print("|---|---|---|---|---|---|---|")
    with World() as world:
        for label, overrides in CASES:
            if args.only not in label:
                continue
            scenario = load_scenario("chase_vision", overrides)
            walls, result = [], None
            for _ in range(args.repeats):
                result = run_scenario(scenario, world)
                walls.append(result.metrics["wall_time_s"])
            assert result is not None
            m = result.metrics
            frames = m["sim_time"] * scenario.camera.rate_hz
            caught = f"{m['capture_time']:.2f}" if m["captured"] else "—"
            print(
                f"| {label} | {'yes' if m['captured'] else 'no'} | {caught} | "
                f"{m['los_rmse_in_view_deg']:.3f} / {m['los_rmse_all_deg']:.3f} | "
                f"{m.get('frames_dropped', 0)} | {1000 * statistics.median(walls) / frames:.2f} | "
                f"{m['sim_time'] / statistics.median(walls):.1f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
