"""``--log rerun``: ``run.rrd`` read back with Rerun's own reader: its entities and counts."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

pytest.importorskip("rerun", reason="the rerun extra is not installed")
from rerun.chunk import RrdReader

from pbtrack.config.load import load_scenario
from pbtrack.output.rerun_log import ENTITIES, SCALARS, RerunLog
from pbtrack.sim.runner import run_scenario

CLUTTER = {
    "world.duration": 3.0,
    "camera.width": 160,
    "camera.height": 120,
    "goal.x": 9.0,
    "goal.y": 7.0,
    "obstacle_field.x": [2.0, 12.0],
    "obstacle_field.y": [-4.0, 10.0],
    "obstacle_field.count": 5,
}


@pytest.fixture(scope="module")
def recorded(tmp_path_factory, world):
    path = tmp_path_factory.mktemp("rerun") / "run.rrd"
    scenario = load_scenario("clutter_random", CLUTTER)
    result = run_scenario(
        scenario, world, logs=[lambda episode, tracker: RerunLog(path, episode, tracker)]
    )
    rows: Counter[str] = Counter()
    translations = []
    for chunk in RrdReader(path).stream():
        entity = chunk.entity_path.lstrip("/")
        rows[entity] += chunk.num_rows
        if entity == "world/base" and not chunk.is_static:
            batch = chunk.to_record_batch()
            sim = batch.column("sim").cast("int64").to_pylist()  # [ns]
            for t, value in zip(
                sim, batch.column("Transform3D:translation").to_pylist(), strict=True
            ):
                translations.append((t, value[0]))
    return result, rows, sorted(translations, key=lambda tv: tv[0])


def test_every_entity_is_there(recorded):
    _, rows, _ = recorded
    assert set(ENTITIES) <= set(rows)


def test_counts_match_the_runs_own_outputs(recorded):
    result, rows, translations = recorded
    ticks = len(result.trajectory["t"])
    for entity in (
        "world/base",
        "world/base/head",
        "world/odometry",
        "tracker/mode",
        "truth/range",
    ):
        assert rows[entity] == ticks, entity
    for name in SCALARS:  # logged where defined: σ̂ once the goal has been seen
        defined = np.count_nonzero(np.isfinite(result.trajectory[name]))
        assert rows[f"tracker/{name}"] == defined, name
    frames = len(result.frames["t"])
    assert (
        rows["world/base/head/camera/image"] == rows["world/base/head/camera/detections"] == frames
    )
    assert rows["world/lidar"] == result.metrics["scans"]
    xs = [value[0] for _, value in translations]
    assert np.allclose(xs, result.trajectory["robot_x"], atol=1e-6)  # float32 in Rerun


def test_a_missing_extra_is_one_clear_line(monkeypatch):
    from conftest import hide_module

    from pbtrack.errors import MissingExtraError
    from pbtrack.output import rerun_log

    hide_module(monkeypatch, "rerun")
    with pytest.raises(MissingExtraError, match=r"pip install 'pbtrack\[rerun\]'"):
        rerun_log.require_rerun()
