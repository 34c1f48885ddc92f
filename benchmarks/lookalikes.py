"""Issue 27's acceptance runs: the goal among look-alikes, with the defaults, under the
realistic camera, on seeds that no setting was tuned on.

- ``pillars``: ``chase_vision`` with 8 same-hue pillars (``world.distractors``) over
  [3, 26] × [−4, 26] m: caught, contacts (every obstacle is a pillar), wrong-target fraction;
- ``decoys``: the same with 2 moving decoys (``world.decoys``, the goal's look and speed);
- ``pass``: ``vision/lookalike_pass``, the goal passing in front of a same-hue pillar: the
  frames of the pass with the goal detected, and the LOS error then.

Each seed has its own start (robot heading, goal position), drawn from ``[seed, 777]``.

Run: ``python benchmarks/lookalikes.py [--seeds 400-409] [--case pillars decoys pass]
[--set KEY=VALUE ...]``. Not part of the test suite; the runs are deterministic.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from pbtrack.config.load import parse_override
from pbtrack.resolve import load_scenario
from pbtrack.sim.metrics import passing_frames
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World

AREA = {"x": [3.0, 26.0], "y": [-4.0, 26.0]}
CASES: dict[str, dict[str, Any]] = {
    "pillars": {"world.distractors": {"count": 8, **AREA}},
    "decoys": {"world.decoys": {"count": 2, **AREA}},
}


def start(seed: int) -> dict[str, float]:
    rng = np.random.default_rng([seed, 777])
    return {
        "robot.yaw": float(rng.uniform(-0.5, 0.5)),
        "goal.x": float(rng.uniform(11.0, 17.0)),
        "goal.y": float(rng.uniform(5.0, 11.0)),
    }


def seeds_of(text: str) -> list[int]:
    low, _, high = text.partition("-")
    return list(range(int(low), int(high or low) + 1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", default="400-409", help="a range, e.g. 400-409")
    parser.add_argument("--case", nargs="+", default=["pillars", "decoys", "pass"])
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    extra = dict(parse_override(item) for item in args.set)
    with World() as world:
        if "pass" in args.case:
            result = run_scenario(load_scenario("vision/lookalike_pass", extra), world)
            assert result.frames is not None
            pillar = result.scenario.obstacles[0]
            passing, seen, los = passing_frames(
                result.trajectory,
                result.frames,
                (pillar.x, pillar.y, pillar.radius),
                result.scenario.goal.radius,
            )
            print(
                f"pass: goal detected in {seen} of {passing} frames of the pass "
                f"({seen / passing:.3f}), LOS error then {los:.3f}° RMS; "
                f"{result.metrics['end_reason']}"
            )
        for case in (c for c in args.case if c in CASES):
            print(f"\n{case}: seed, outcome, capture [s], contacts, wrong target, every-tick LOS")
            caught = contact_free = 0
            seeds = seeds_of(args.seeds)
            for seed in seeds:
                overrides = {"camera.preset": "realistic", "world.duration": 60.0}
                overrides |= start(seed) | CASES[case] | extra
                m = run_scenario(load_scenario("chase_vision", overrides, seed=seed), world).metrics
                caught += bool(m["captured"])
                contact_free += bool(m["captured"]) and not m["collisions"]
                time = f"{m['capture_time']:.1f}" if m["captured"] else "—"
                print(
                    f"  {seed} {m['end_reason']:<8} {time:>5} {m['collisions']:>3} "
                    f"{m['wrong_target_fraction']:.3f} {m['los_rmse_all_deg']:.2f}°",
                    flush=True,
                )
            print(f"  {caught} of {len(seeds)} caught, {contact_free} with no contact")


if __name__ == "__main__":
    main()
