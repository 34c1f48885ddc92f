"""A policy on a suite through pbtrack/Track-v0: the records, the returns and the folder."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("gymnasium", reason="the gym extra is not installed")

from pbtrack.eval.episode import run_episode
from pbtrack.eval.suite import load_suite
from pbtrack.gym.evaluate import evaluate_policy, main, policy_factory

SUITE = """\
description: two seeds of a near goal, oracle and vision
seeds: 2
set: {world.duration: 9.0, goal.x: 3.0, goal.y: 1.5, goal.motion.speed: 0.2,
      camera.width: 80, camera.height: 60}
blocks:
  - name: near
    base: chase_vision
    factors:
      perception.mode: [oracle, vision]
"""


@pytest.fixture
def suite(tmp_path):
    path = tmp_path / "near.yaml"
    path.write_text(SUITE)
    return str(path)


def test_the_tracker_policy_scores_as_pbtrack_eval_does(suite):
    records = evaluate_policy("tracker", suite, {"image": False}, progress=False)
    assert [r["status"] for r in records] == ["ok"] * 4
    for record, episode in zip(records, load_suite(suite).episodes, strict=True):
        expected = run_episode(episode.spec())  # what pbtrack eval records for it
        assert record["metrics"] == expected["metrics"]
        assert record["metrics"]["captured"]
        assert record["returns"]["capture"] > 0  # closed about 3 m, then the bonus
        assert record["steps"] == round(60 * record["metrics"]["sim_time"]) + 1


def test_a_random_policy_is_seeded_by_the_episode(tmp_path):
    short = tmp_path / "short.yaml"
    short.write_text(SUITE.replace("world.duration: 9.0", "world.duration: 2.0"))
    first = evaluate_policy("random", str(short), {"image": False}, progress=False)
    again = evaluate_policy("random", str(short), {"image": False}, progress=False)
    assert [r["returns"] for r in first] == [r["returns"] for r in again]
    assert first[0]["returns"] != first[1]["returns"]  # seeds 0 and 1
    assert not any(r["metrics"]["captured"] for r in first)


def test_the_script_writes_a_new_folder_and_refuses_a_used_one(suite, tmp_path, capsys):
    out = tmp_path / "tracker"
    assert main(["tracker", suite, "--out", str(out)]) == 0
    table = capsys.readouterr().out
    assert "| tracker | near, perception.mode=vision | 2 | 2 |" in table
    assert {p.name for p in out.iterdir()} >= {"returns.md", "records.json", "summary.md"}
    assert len(json.loads((out / "records.json").read_text())["records"]) == 4
    assert main(["tracker", suite, "--out", str(out)]) == 2
    assert "already exists" in capsys.readouterr().err
    # a factory that is no factory: every episode fails, each with the reason, and the suite ends
    assert main(["math:pi", suite, "--out", str(tmp_path / "pi")]) == 0
    captured = capsys.readouterr()
    assert "failed (4 episodes): TypeError: 'float' object is not callable" in captured.err
    (tmp_path / "file").write_text("")
    assert main(["tracker", suite, "--out", str(tmp_path / "file" / "sub")]) == 1
    assert main(["nobody", suite, "--out", str(tmp_path / "x")]) == 2
    assert main(["tracker", "no_such_suite", "--out", str(tmp_path / "y")]) == 2
    assert not (tmp_path / "y").exists()
    with pytest.raises(ModuleNotFoundError):
        policy_factory("no_such_module:make")
