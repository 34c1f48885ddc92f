"""Single vision runs that the docs quote: the LOS error against the frame rate, auto-exposure
under a dark light, a same-hue pillar with and without the consistency gate and the goal's
identity kept (``perception.association``), the occlusion
scenario with and without it, and a user's detector with a bias.

Run: ``python benchmarks/vision_cases.py``. Not part of the tests; every run is
deterministic, so there are no repeats and no wall times. Prints one table.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World

sys.path.insert(0, str(Path(__file__).parents[1] / "examples"))  # red_threshold

PILLAR = {"type": "cylinder", "x": 17.5, "y": 13.0, "radius": 0.3, "height": 1.5,
          "color": [1.0, 0.0, 0.0]}  # fmt: skip
DARK = {"world.lighting": {"ambient": 0.12, "diffuse": 0.12}}
NO_GATE = {"perception.consistency_gate": False}
CASES: list[tuple[str, str, dict[str, Any], int | None]] = [
    *((f"chase_vision, {hz} frames/s", "chase_vision", {"camera.rate_hz": hz}, None)
      for hz in (15, 5, 2, 1)),
    *((f"dark light, seed {s}, auto-exposure {ae}", "chase_vision",
       {**DARK, "camera.auto_exposure": ae, "world.duration": 60.0}, s)
      for ae in (False, True) for s in range(5)),
    ("red pillar beside the path, gate off", "vision/distractor",
     {"obstacles": [PILLAR], **NO_GATE}, None),
    ("red pillar beside the path, association off", "vision/distractor",
     {"obstacles": [PILLAR], "perception.association": False}, None),
    ("red pillar beside the path, defaults", "vision/distractor", {"obstacles": [PILLAR]}, None),
    ("vision/occlusion, gate off", "vision/occlusion", NO_GATE, None),
    ("vision/occlusion, defaults", "vision/occlusion", {}, None),
    *((f"red_threshold:make, bias {b} px, 10 s", "chase_vision",
       {"perception.detector": "red_threshold:make", "perception.detector_options": {"bias": b},
        "world.duration": 10.0}, None) for b in (0, 3)),
]  # fmt: skip


def _cell(value: Any, digits: int) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def main() -> None:
    print("| case | end | capture [s] | LOS RMSE every tick / in view [°] | detection rate "
          "| tracking rate | false detections / frames |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    with World() as world:
        for label, name, overrides, seed in CASES:
            m = run_scenario(load_scenario(name, overrides, seed=seed), world).metrics
            print(
                f"| {label} | {m['end_reason']} | {_cell(m['capture_time'], 2)} | "
                f"{_cell(m['los_rmse_all_deg'], 4)} / {_cell(m['los_rmse_in_view_deg'], 4)} | "
                f"{_cell(m['detection_rate'], 3)} | {_cell(m['tracking_rate'], 3)} | "
                f"{m['false_detections']} / {m['frames']} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
