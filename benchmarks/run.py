"""The speed harness: each configuration's run against PyBullet's own floor.

Run: ``python benchmarks/run.py [--repeats 5] [--out bench.json] [--only TEXT]``, or
``python benchmarks/run.py --profile TEXT`` for a cProfile of the matching configurations.
Not part of the tests.

For each configuration it runs the episode once to warm up, then once recording every
PyBullet call the run makes on its world, in order, arguments included (the world's
building, then the renders, the rays, the steps, and the pose reads and sets and the motor
commands between them). Then, ``--repeats`` times, in the same process and on the same world,
it replays **the floor**: exactly those calls in the same order, with nothing else; and right
after, it runs the episode unrecorded, for its wall time (the recording's wrappers would add
theirs). The floor is what PyBullet itself costs; the rest of the run's wall time is
pbtrack's overhead. Printed per configuration (medians over the repetitions): realtime
factor, wall time of run and floor, their ratio, and the run's per-stage cost per control
tick. The ratio is given twice: the median of each repetition's, and the fastest run over
the fastest floor. On a machine whose speed drifts the second is the steadier: a slow
stretch slows pbtrack's Python more than PyBullet's loops, so a repetition's ratio rises
with it. Everything goes to a JSON file too.

The ``render_window`` rows render only a window around the predicted blob while tracking
(``camera.render_window``): they go below the whole-image floor, and their last column is
their run's wall time over the floor of the same configuration with whole images.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import shutil
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pbtrack.output.files import write_json
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World
from pbtrack.world.bullet import pb

SHORT = {"world.duration": 25.0, "camera.render_window": False}
"""The chases are cut to 25 s (before capture), so that each repetition is the same work."""
WINDOW = {"camera.render_window": True}
CLUTTER = {**SHORT, "lidar.rays": 360}
CONFIGURATIONS = (
    ("chase_vision 160×120", "chase_vision", {**SHORT, "camera.width": 160, "camera.height": 120}),
    ("chase_vision 320×240", "chase_vision", SHORT),
    ("chase_vision 640×480", "chase_vision", {**SHORT, "camera.width": 640, "camera.height": 480}),
    ("clutter_random, 360 rays", "clutter_random", CLUTTER),
    ("kinematic + oracle, no camera (Ex. 1)", "paper/ex1_stationary", {}),
    ("chase_vision 320×240, render_window", "chase_vision", {**SHORT, **WINDOW}),
    ("clutter_random, 360 rays, render_window", "clutter_random", {**CLUTTER, **WINDOW}),
)
WHOLE_IMAGE = {
    "chase_vision 320×240, render_window": "chase_vision 320×240",
    "clutter_random, 360 rays, render_window": "clutter_random, 360 rays",
}
"""A below-the-floor configuration and the one whose floor (whole-image renders) it goes
below: its run over that floor is the last column."""
STAGES = (
    "render",
    "detect",
    "perception",
    "lidar",
    "obstacles",
    "guidance",
    "physics",
    "world",
    "record",
    "evaluation",
)
"""The run's stages as its stopwatch names them (``perception`` is the filtering)."""
FLOOR_CALLS = ("getCameraImage", "rayTestBatch", "stepSimulation")
"""The calls that cost the most, listed first."""
UNRECORDED = ("connect", "disconnect", "isNumpyEnabled")
"""Not calls on the world."""


class CallLog:
    """Records every PyBullet call made on one client while it is installed, in order."""

    def __init__(self, client: int) -> None:
        self.client = client
        self.calls: list[tuple[Callable[..., Any], tuple[Any, ...], dict[str, Any]]] = []
        self._keep = tempfile.TemporaryDirectory(prefix="pbtrack-floor-")
        self._mark = 0
        self._originals = {
            name: function
            for name, function in vars(pb).items()
            if callable(function) and not name.startswith("_") and name not in UNRECORDED
        }

    def __enter__(self) -> CallLog:
        for name, original in self._originals.items():
            setattr(pb, name, self._wrap(original))
        return self

    def __exit__(self, *exc: object) -> None:
        for name, original in self._originals.items():
            setattr(pb, name, original)

    def _wrap(self, original: Callable[..., Any]) -> Callable[..., Any]:
        def recorded(*args: Any, **kwargs: Any) -> Any:
            if kwargs.get("physicsClientId", 0) == self.client:
                self.calls.append((original, self._kept(args), kwargs))
            return original(*args, **kwargs)

        return recorded

    def _kept(self, args: tuple[Any, ...]) -> tuple[Any, ...]:
        """``args`` with a model file that a build writes and removes once loaded (a sized
        obstacle, a textured ground) copied, with its folder, to where the replay finds it."""
        if not args or not isinstance(args[0], str) or "pbtrack-models-" not in args[0]:
            return args
        source = Path(args[0])
        kept = Path(self._keep.name) / str(len(self.calls))
        shutil.copytree(source.parent, kept)
        return (str(kept / source.name), *args[1:])

    def counts(self) -> dict[str, int]:
        """Calls per function, the costliest kinds first (FLOOR_CALLS), then the rest."""
        names = {original: name for name, original in self._originals.items()}
        counts = dict.fromkeys(FLOOR_CALLS, 0)
        for original, _, _ in self.calls:
            counts[names[original]] = counts.get(names[original], 0) + 1
        return counts

    def mark(self) -> None:
        """The calls so far set the scene (a reset): :meth:`replay` makes them untimed."""
        self._mark = len(self.calls)

    def replay(self) -> float:
        """Make the same calls again, in the same order, with nothing between them: the
        world goes through the same states (the same poses set, the same motor commands,
        the same steps), so every render sees the scene the run saw. The wall time of those
        after the :meth:`mark` (all, without one) [s]."""
        for original, args, kwargs in self.calls[: self._mark]:
            original(*args, **kwargs)
        start = time.perf_counter()
        for original, args, kwargs in self.calls[self._mark :]:
            original(*args, **kwargs)
        return time.perf_counter() - start


def measure(
    world: World, name: str, overrides: dict[str, Any], repeats: int
) -> list[dict[str, Any]]:
    """The calls recorded once; then, ``repeats`` times, the floor replayed and the run
    timed unwrapped (the recording's wrappers cost time), one right after the other."""
    scenario = load_scenario(name, overrides)
    with CallLog(world.client) as log:
        run_scenario(scenario, world)
    runs = []
    for _ in range(repeats):
        floor = log.replay()
        metrics = run_scenario(scenario, world).metrics
        ticks = metrics["ticks"]
        runs.append(
            {
                "realtime_factor": metrics["realtime_factor"],
                "run_s": metrics["wall_time_s"],
                "floor_s": floor,
                "ratio": metrics["wall_time_s"] / floor if log.calls else None,
                "calls": log.counts(),
                "per_tick_ms": {
                    s: 1e3 * metrics["stage_seconds"].get(s, 0.0) / ticks for s in STAGES
                },
                "ticks": ticks,
                "render_fraction": metrics.get("render_fraction"),
            }
        )
    return runs


def profile(label_part: str, rows: int) -> None:
    """Profile one run of each matching configuration with cProfile, after a warm-up run."""
    with World() as world:
        for label, name, overrides in CONFIGURATIONS:
            if label_part not in label:
                continue
            scenario = load_scenario(name, overrides)
            run_scenario(scenario, world)
            profiler = cProfile.Profile()
            profiler.enable()
            run_scenario(scenario, world)
            profiler.disable()
            print(f"## {label}: the {rows} costliest functions by own time")
            pstats.Stats(profiler).sort_stats("tottime").print_stats(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", default="bench.json")
    parser.add_argument("--only", help="run only configurations whose label contains this")
    parser.add_argument(
        "--profile",
        metavar="TEXT",
        help="instead, profile the configurations whose label contains this (cProfile)",
    )
    args = parser.parse_args()
    if args.profile:
        profile(args.profile, 30)
        return
    results: dict[str, Any] = {}
    print(
        "| configuration | realtime factor | run [s] | floor [s] | run / floor (median, fastest) | "
        + " | ".join(STAGES)
        + " [ms/tick] | render fraction | run / whole-image floor |"
    )
    print("|---" * (7 + len(STAGES)) + "|")
    with World() as world:
        for label, name, overrides in CONFIGURATIONS:
            if args.only and args.only not in label:
                continue
            run_scenario(load_scenario(name, overrides), world)  # warm-up: caches, the track
            runs = measure(world, name, overrides, args.repeats)
            median = {
                key: None if runs[0][key] is None else statistics.median(r[key] for r in runs)
                for key in ("realtime_factor", "run_s", "floor_s", "ratio")
            }
            best = None  # the least disturbed of each, on a machine whose speed drifts
            if median["ratio"] is not None:
                best = min(r["run_s"] for r in runs) / min(r["floor_s"] for r in runs)
            ratio = "— (no floor calls)" if best is None else f"{median['ratio']:.3f} / {best:.3f}"
            stages = {s: statistics.median(r["per_tick_ms"][s] for r in runs) for s in STAGES}
            against = results.get(WHOLE_IMAGE.get(label, ""))
            below = median["run_s"] / against["floor_s"] if against else None
            fraction = runs[0]["render_fraction"]
            results[label] = {
                **median,
                "fastest_ratio": best,
                "per_tick_ms": stages,
                "render_fraction": fraction,
                "run_over_whole_image_floor": below,
                "calls": runs[0]["calls"],
                "repeats": runs,
            }
            print(
                f"| {label} | {median['realtime_factor']:.1f} | {median['run_s']:.3f} | "
                f"{median['floor_s']:.3f} | {ratio} | "
                + " | ".join(f"{stages[s]:.3f}" for s in STAGES)
                + f" | {'' if fraction is None else f'{fraction:.3f}'}"
                + f" | {'' if below is None else f'{below:.3f}'} |",
                flush=True,
            )
    write_json(Path(args.out), results)
    print(f"\nwritten: {args.out}")


if __name__ == "__main__":
    main()
