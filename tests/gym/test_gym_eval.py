"""A policy on a suite through pbtrack/Track-v0: the records, the returns and the folder."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest
from conftest import default_sigint

pytest.importorskip("gymnasium", reason="the gym extra is not installed")

from pbtrack.eval.episode import run_episode
from pbtrack.eval.suite import load_suite
from pbtrack.gym.evaluate import evaluate_policy, main, policy_factory

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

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
    captured = capsys.readouterr()
    assert "| tracker | near, perception.mode=vision | 2 | 2 |" in captured.out
    assert "episode/s" not in captured.err  # no progress bar where stderr is no terminal
    assert {p.name for p in out.iterdir()} >= {"returns.md", "results.jsonl", "summary.md"}
    assert len((out / "results.jsonl").read_text().splitlines()) == 4
    assert main(["tracker", suite, "--out", str(out)]) == 2
    assert "already exists" in capsys.readouterr().err
    assert main(["random", suite, "--out", str(out), "--resume"]) == 2  # another evaluation
    assert "holds another evaluation" in capsys.readouterr().err
    # a factory that raises: every episode fails, each with the reason, and the suite ends
    assert main(["math:sqrt", suite, "--out", str(tmp_path / "sqrt")]) == 0
    captured = capsys.readouterr()
    assert "failed (4 episodes): TypeError: must be real number, not TrackEnv" in captured.err
    assert "4 episodes run, 4 failed of 4" in captured.out
    # what cannot be called at all is refused before anything runs
    assert main(["math:pi", suite, "--out", str(tmp_path / "pi")]) == 2
    assert "math:pi is a float, not a factory to call" in capsys.readouterr().err
    assert main(["tracker", suite, "--out", ""]) == 2  # the current folder
    assert "is the current folder" in capsys.readouterr().err
    assert main(["tracker", suite, "--out", str(tmp_path / ("x" * 300))]) == 2
    (tmp_path / "file").write_text("")
    assert main(["tracker", suite, "--out", str(tmp_path / "file" / "sub")]) == 2
    assert "file stands in its way" in capsys.readouterr().err
    assert main(["nobody", suite, "--out", str(tmp_path / "x")]) == 2
    assert main(["tracker", "no_such_suite", "--out", str(tmp_path / "y")]) == 2
    assert main(["tracker", suite, "--out", str(tmp_path / "z"), "--resume"]) == 2
    assert "nothing to resume" in capsys.readouterr().err
    assert not any((tmp_path / name).exists() for name in "xyz")
    with pytest.raises(ModuleNotFoundError):
        policy_factory("no_such_module:make")


def test_a_module_that_is_not_there_is_named_as_the_policy(suite, tmp_path, capsys):
    assert main(["nomod:make", suite, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["python -m pbtrack.gym.evaluate: policy: 'nomod:make': No module named 'nomod'"]


def test_ctrl_c_keeps_the_finished_episodes_and_resume_finishes(suite, tmp_path, capsys):
    """Ctrl-C after the first episode: one line, exit 130, the finished episodes kept; then
    --resume runs the rest, and the records are those of an uninterrupted evaluation."""
    out = tmp_path / "stopped"
    command = [sys.executable, "-m", "pbtrack.gym.evaluate", "tracker", suite, "--out", str(out)]
    child = subprocess.Popen(command, stderr=subprocess.PIPE, text=True, preexec_fn=default_sigint)
    results = out / "results.jsonl"
    deadline = time.monotonic() + 120
    while not (results.is_file() and results.read_text()) and time.monotonic() < deadline:
        time.sleep(0.05)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    assert child.returncode == 130, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "--resume` finishes" in err
    kept = len(results.read_text().splitlines())
    assert 1 <= kept < 4
    assert main(["tracker", suite, "--out", str(out), "--resume"]) == 0
    assert f"{4 - kept} episodes run, {kept} already done, 0 failed of 4" in capsys.readouterr().out
    whole = tmp_path / "whole"
    assert main(["tracker", suite, "--out", str(whole)]) == 0

    def metrics(folder):
        lines = (folder / "results.jsonl").read_text().splitlines()
        return {r["id"]: (r["metrics"], r["returns"]) for r in map(json.loads, lines)}

    assert metrics(out) == metrics(whole)
