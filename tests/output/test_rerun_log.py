"""``--log rerun``: ``run.rrd`` read back with Rerun's own reader: its entities and counts."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

pytest.importorskip("rerun", reason="the rerun extra is not installed")
from rerun.chunk import RrdReader

from pbtrack.output.rerun_log import ENTITIES, SCALARS, SERIES, TIMELINE, RerunLog
from pbtrack.resolve import load_scenario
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
    result = run_scenario(scenario, world, logs=[lambda episode: RerunLog(path, episode)])
    rows: Counter[str] = Counter()
    translations = []
    for chunk in RrdReader(path).stream():
        entity = chunk.entity_path.lstrip("/")
        rows[entity] += chunk.num_rows if not chunk.is_static or entity not in SERIES else 0
        if entity == "world/base" and not chunk.is_static:
            batch = chunk.to_record_batch()
            sim = batch.column("sim").cast("int64").to_pylist()  # [ns]
            for t, value in zip(
                sim, batch.column("Transform3D:translation").to_pylist(), strict=True
            ):
                translations.append((t, value[0]))
    return result, rows, sorted(translations, key=lambda tv: tv[0]), path


def test_every_entity_is_there(recorded):
    _, rows, _, _ = recorded
    assert set(ENTITIES) <= set(rows)


def test_counts_match_the_runs_own_outputs(recorded):
    result, rows, translations, _ = recorded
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


def test_estimate_and_truth_are_drawn_apart(recorded):
    """σ̂ and σ, r̂ and r: each pair in two colours, the truth broader than the estimate
    drawn over it (so that both show where they agree)."""
    styles = {}
    for chunk in RrdReader(recorded[3]).stream():
        if chunk.is_static and chunk.entity_path.lstrip("/") in (
            "tracker/los_est",
            "truth/los",
            "tracker/range_est",
            "truth/range",
        ):
            batch = chunk.to_record_batch()
            color = batch.column("SeriesLines:colors").to_pylist()[0][0]
            width = batch.column("SeriesLines:widths").to_pylist()[0][0]
            styles[chunk.entity_path.lstrip("/")] = (color, width)
    assert len(styles) == 4
    for estimate, truth in (("tracker/los_est", "truth/los"), ("tracker/range_est", "truth/range")):
        assert styles[estimate][0] != styles[truth][0]
        assert styles[estimate][1] < styles[truth][1]


def test_the_plots_show_the_whole_run(recorded):
    """The layout's two time-series views span the whole timeline (both ends infinite), not
    the viewer's default of the last few seconds."""
    reader = RrdReader(recorded[3])
    (blueprint,) = reader.blueprints()
    ranges = []
    for chunk in reader.stream(store=blueprint):
        batch = chunk.to_record_batch()
        if "VisibleTimeRanges:ranges" not in batch.schema.names:
            continue
        column = batch.column("VisibleTimeRanges:ranges").flatten()
        for end in ("start", "end"):
            boundary = column.field("range").field(end)
            kinds = dict(
                zip(boundary.type.type_codes, (f.name for f in boundary.type), strict=True)
            )
            ranges += [
                (timeline, end, kinds[code])
                for timeline, code in zip(
                    column.field("timeline").to_pylist(),
                    boundary.type_codes.to_pylist(),
                    strict=True,
                )
            ]
    assert sorted(ranges) == sorted(
        (TIMELINE, end, "Infinite") for end in ("start", "end") for _ in range(2)
    )


def test_a_missing_extra_is_one_clear_line(monkeypatch):
    from conftest import hide_module

    from pbtrack.errors import MissingExtraError
    from pbtrack.output import rerun_log

    hide_module(monkeypatch, "rerun")
    with pytest.raises(MissingExtraError, match=r"pip install 'pbtrack\[rerun\]'"):
        rerun_log.require_rerun()
