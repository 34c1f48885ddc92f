"""Every bundled scenario, cut to 6 s, against the figures it gave when they were last
recorded (tests/data/bundled_6s_reference.json): sampled trajectory rows, every camera
frame's detection, the outcome and the run's metrics, each within a tolerance that holds
across CPUs and library versions but not across a change of behaviour.

Why tolerances and not digests: numpy and OpenBLAS pick their SIMD kernels by CPU, so the
vision path's last bits differ between machines. Run under each of OpenBLAS's Haswell,
SkylakeX, Sandybridge and Prescott kernels, the 6-s runs differ by at most 2e-12 in any
column; a real change moves them by millimetres or more. Bit-for-bit identity is a promise
for one machine, and is checked here by running a vision scenario twice.

A change that moves a trajectory on purpose says so and records the figures again in the
same commit: ``python tests/test_bundled_reference.py --update``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pbtrack.assets import bundled_scenarios
from pbtrack.output.files import write_columns_csv
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import RunResult, run_scenario

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

REFERENCE_PATH = Path(__file__).parent / "data" / "bundled_6s_reference.json"
DURATION = 6.0
"""How long each bundled scenario is run [s]."""
SAMPLE_EVERY = 30
"""Every how many control ticks a trajectory row is kept (0.5 s at 60 Hz)."""
TOLERANCE = 1e-6
"""Largest difference in any number [m, rad, m/s, …]: 6 orders above what another CPU moves."""
PIXEL_TOLERANCE = 1e-3
"""Largest difference in a detection's image position [px]."""
PIXEL_COLUMNS = ("u", "v", "u_true", "v_true")
FRAME_COLUMNS = ("detected", "accepted", "u", "v", "u_true", "v_true", "range_depth", "pan")
METRICS = (
    "min_range",
    "final_range",
    "final_los",
    "path_length",
    "los_rmse_all_deg",
    "los_rmse_in_view_deg",
    "wrong_target_fraction",
    "collisions",
)


def _number(value: Any) -> Any:
    """A value as JSON holds it (NaN and ±inf as Python's json writes them)."""
    return value.item() if isinstance(value, np.generic) else value


def figures(result: RunResult) -> dict[str, Any]:
    """What a run is compared by: its outcome, metrics, sampled rows and every frame."""
    m = result.metrics
    trajectory = result.trajectory
    ticks = len(trajectory["t"])
    rows = sorted({*range(0, ticks, SAMPLE_EVERY), ticks - 1})
    got: dict[str, Any] = {
        "ticks": ticks,
        "end_reason": m["end_reason"],
        "captured": bool(m["captured"]),
        "capture_time": m["capture_time"],
        "metrics": {name: _number(m[name]) for name in METRICS if name in m},
        "trajectory": {
            name: [_number(column[i]) for i in rows] for name, column in trajectory.items()
        },
        "rows": rows,
    }
    if result.frames is not None:
        got["frames"] = {
            name: [_number(v) for v in result.frames[name]]
            for name in FRAME_COLUMNS
            if name in result.frames
        }
    return got


def _close(expected: Any, actual: Any, tolerance: float) -> bool:
    if isinstance(expected, str) or isinstance(actual, str):
        return expected == actual
    if expected is None or actual is None:
        return expected is actual
    e, a = float(expected), float(actual)
    if math.isnan(e) or math.isnan(a):
        return math.isnan(e) and math.isnan(a)
    if math.isinf(e) or math.isinf(a):
        return e == a
    return abs(e - a) <= tolerance


def differences(expected: dict[str, Any], actual: dict[str, Any], dt: float) -> list[str]:
    """Each way ``actual`` departs from ``expected`` beyond its tolerance, in words."""
    found = []
    for key in ("end_reason", "captured"):
        if expected[key] != actual[key]:
            found.append(f"{key}: {expected[key]!r} → {actual[key]!r}")
    capture = (expected["capture_time"], actual["capture_time"])
    if not _close(*capture, dt * 1.000001):  # within one control tick
        found.append(f"capture_time: {capture[0]} → {capture[1]} (more than one tick)")
    if abs(expected["ticks"] - actual["ticks"]) > 1:
        found.append(f"ticks: {expected['ticks']} → {actual['ticks']}")
    for name, value in expected["metrics"].items():
        if not _close(value, actual["metrics"].get(name), TOLERANCE):
            found.append(f"metrics.{name}: {value} → {actual['metrics'].get(name)}")
    rows = dict(zip(actual["rows"], range(len(actual["rows"])), strict=True))
    for name, values in expected["trajectory"].items():
        for row, value in zip(expected["rows"], values, strict=True):
            if row not in rows:
                continue  # past a capture that came one tick sooner
            other = actual["trajectory"].get(name, [None] * len(rows))[rows[row]]
            if not _close(value, other, TOLERANCE):
                found.append(f"trajectory.{name} at tick {row}: {value} → {other}")
                break
    if ("frames" in expected) != ("frames" in actual):
        found.append("frames: present in one run only")
    for name, values in expected.get("frames", {}).items():
        tolerance = PIXEL_TOLERANCE if name in PIXEL_COLUMNS else TOLERANCE
        others = actual["frames"].get(name, [])
        if abs(len(values) - len(others)) > 1:
            found.append(f"frames: {len(values)} → {len(others)}")
            break
        for i, (value, other) in enumerate(zip(values, others, strict=False)):
            if not _close(value, other, tolerance):
                found.append(f"frames.{name} at frame {i}: {value} → {other}")
                break
    return found


def _run(name: str, world: Any) -> tuple[RunResult, float]:
    scenario = load_scenario(name, {"world.duration": DURATION})
    return run_scenario(scenario, world), 1.0 / scenario.world.control_hz


REFERENCE = json.loads(REFERENCE_PATH.read_text()) if REFERENCE_PATH.exists() else {}


def test_the_reference_covers_every_bundled_scenario():
    assert set(REFERENCE) == set(bundled_scenarios())


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_a_bundled_scenario_gives_its_recorded_figures(name, world):
    result, dt = _run(name, world)
    assert differences(REFERENCE[name], figures(result), dt) == []


def test_the_comparison_sees_a_millimetre(world):
    """The tolerance is no blanket: 1 mm on one sampled x, or one frame's detection moved by
    0.01 px, is reported."""
    result, dt = _run("chase_vision", world)
    moved = json.loads(json.dumps(figures(result)))
    moved["trajectory"]["robot_x"][3] += 1e-3
    moved["frames"]["u"][5] += 1e-2
    found = differences(REFERENCE["chase_vision"], moved, dt)
    assert [line.split(" at ")[0] for line in found] == ["trajectory.robot_x", "frames.u"]


@pytest.mark.parametrize("name", ["chase_vision", "clutter_random"])
def test_two_runs_on_one_machine_give_the_same_bytes(name, world, tmp_path):
    """The promise for one machine: the same scenario and seed, run twice, write the same
    trajectory.csv and frames.csv, byte for byte."""
    written = []
    for i in range(2):
        result, _ = _run(name, world)
        folder = tmp_path / str(i)
        folder.mkdir()
        write_columns_csv(folder / "trajectory.csv", result.trajectory)
        write_columns_csv(folder / "frames.csv", result.frames)
        written.append([(folder / f).read_bytes() for f in ("trajectory.csv", "frames.csv")])
    assert written[0] == written[1]


if __name__ == "__main__":  # --update: record the figures again (say why in the commit)
    import sys

    from pbtrack.world import World

    if sys.argv[1:] != ["--update"]:
        sys.exit("usage: python tests/test_bundled_reference.py --update")
    old = json.loads(REFERENCE_PATH.read_text()) if REFERENCE_PATH.exists() else {}
    new = {}
    with World() as world:
        for name in sorted(bundled_scenarios()):
            result, dt = _run(name, world)
            new[name] = figures(result)
            if name in old and (moved := differences(old[name], new[name], dt)):
                print(f"changed: {name}: {moved[0]}" + (f" (+{len(moved) - 1})" * (len(moved) > 1)))
    lines = [f"{json.dumps(name)}: {json.dumps(new[name], sort_keys=True)}" for name in new]
    REFERENCE_PATH.write_text("{\n" + ",\n".join(lines) + "\n}\n")  # a scenario a line
