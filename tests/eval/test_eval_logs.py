"""``pbtrack eval SUITE --log mcap``: one log per episode in ``logs/``."""

from __future__ import annotations

import json

import pytest

mcap_reader = pytest.importorskip("mcap.reader", reason="the mcap reader is not installed")
pytest.importorskip("foxglove", reason="the mcap extra is not installed")

from conftest import run_cli  # noqa: E402

from pbtrack.cli import main  # noqa: E402

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

SUITE = """\
description: two one-second episodes
seeds: 1
set: {world.duration: 1.0, camera.width: 160, camera.height: 120}
blocks:
  - name: near
    base: chase_vision
    factors:
      perception.mode: [oracle, vision]
"""


def test_each_episode_keeps_its_log(tmp_path, capsys):  # without --log: tests/eval/test_eval.py
    suite = tmp_path / "tiny.yaml"
    suite.write_text(SUITE)
    out = tmp_path / "logged"
    done = run_cli("eval", str(suite), "--out", str(out), "--workers", "2", "--log", "mcap")
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert len(records) == 2
    for record in records:
        assert "log" not in record  # where the worker wrote it is no part of the result
        path = out / record["log_file"]
        with open(path, "rb") as f:
            summary = mcap_reader.make_reader(f).get_summary()
        counts = summary.statistics.channel_message_counts
        tf = next(c.id for c in summary.channels.values() if c.topic == "/tf")
        assert counts[tf] == 61  # ticks 0 … 60 of one second
    assert sorted(p.name for p in (out / "logs").iterdir()) == sorted(
        r["log_file"].removeprefix("logs/") for r in records
    )  # nothing partial left
    # a resume logs as the first run did, and clears what a stopped worker left half-written
    assert main(["eval", str(suite), "--out", str(out), "--resume"]) == 2
    assert "resume with --log mcap" in capsys.readouterr().err
    (out / "logs" / ".near_x.mcap.partial-123").write_bytes(b"MCAP")
    resumed = run_cli("eval", str(suite), "--out", str(out), "--resume", "--log", "mcap")
    assert resumed.returncode == 0, resumed.stderr
    assert not list((out / "logs").glob(".*"))
