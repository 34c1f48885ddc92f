"""What the world's appearance costs TinyRenderer per frame, and in a whole run.

Run: ``python benchmarks/appearance.py [--frames 40] [--out appearance.json]``. Not part of
the tests.

1. Whole 320×240 frames of ``chase_vision``'s first view (the goal 16 m ahead, the robot's
   own chassis in the foreground), rendered ``--frames`` times per configuration, the
   configurations interleaved round after round; the median per configuration [ms].
2. ``chase_vision`` run for 20 s (its detection window on, as by default) with and without
   shadows: the run's ``render`` stage per camera frame [ms] and its realtime factor.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

from pbtrack.env.episode import Episode
from pbtrack.output.files import write_json
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World

LIGHT = {"direction": [-50.0, 30.0, 100.0]}
CONFIGURATIONS = {
    "default (no lighting section)": {},
    "lighting, no shadows": {"world.lighting": LIGHT},
    "lighting, shadows": {"world.lighting": {**LIGHT, "shadows": True}},
    "checker ground": {"world.ground.texture": "checker"},
    "noise ground": {"world.ground.texture": "noise"},
}


def frame_times(world: World, frames: int) -> dict[str, dict[str, float]]:
    episodes = {}
    for label, overrides in CONFIGURATIONS.items():
        scenario = load_scenario("chase_vision", {"world.duration": 1.0, **overrides})
        episodes[label] = scenario
    times: dict[str, list[float]] = {label: [] for label in CONFIGURATIONS}
    images: dict[str, np.ndarray] = {}
    for _ in range(frames):
        for label, scenario in episodes.items():
            with Episode(scenario, world) as episode:  # the world rebuilt for each
                episode.reset()
                camera = episode.camera
                assert camera is not None
                camera.set_pan(episode.pan)
                start = time.perf_counter()
                images[label] = camera.render().rgb
                times[label].append(time.perf_counter() - start)
    plain = images["lighting, no shadows"]
    changed = (images["lighting, shadows"] != plain).any(axis=2).mean()
    rows = {
        label: {"median_ms": 1e3 * statistics.median(t), "min_ms": 1e3 * min(t)}
        for label, t in times.items()
    }
    rows["lighting, shadows"]["pixels_changed_by_shadows"] = float(changed)
    return rows


def run_costs(world: World) -> dict[str, dict[str, Any]]:
    rows = {}
    for label, shadows in (("no shadows", False), ("shadows", True)):
        overrides = {"world.duration": 20.0, "world.lighting": {**LIGHT, "shadows": shadows}}
        metrics = run_scenario(load_scenario("chase_vision", overrides), world).metrics
        rows[label] = {
            "render_ms_per_frame": 1e3 * metrics["stage_seconds"]["render"] / metrics["frames"],
            "render_fraction": metrics["render_fraction"],
            "realtime_factor": metrics["realtime_factor"],
            "los_rmse_in_view_deg": metrics["los_rmse_in_view_deg"],
        }
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=40)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    with World() as world:
        frames = frame_times(world, args.frames)
        runs = run_costs(world)
    print("whole 320×240 frame, chase_vision's first view:")
    for label, row in frames.items():
        extra = row.get("pixels_changed_by_shadows")
        note = f"  ({100 * extra:.0f} % of the pixels changed)" if extra is not None else ""
        print(f"  {label:32s} {row['median_ms']:6.2f} ms median, {row['min_ms']:6.2f} min{note}")
    print("chase_vision, 20 s, detection window on:")
    for label, row in runs.items():
        print(
            f"  {label:12s} render {row['render_ms_per_frame']:5.2f} ms/frame, rendered share "
            f"{row['render_fraction']:.3f}, {row['realtime_factor']:.2f}× real time, "
            f"LOS RMSE {row['los_rmse_in_view_deg']:.4f}°"
        )
    if args.out is not None:
        write_json(args.out, {"frames": frames, "runs": runs})


if __name__ == "__main__":
    main()
