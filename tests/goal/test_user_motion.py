"""A user's goal motion, named as module:attribute in the scenario's goal.motion.type."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pbtrack
from pbtrack.errors import ScenarioError

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

EXAMPLES = Path(__file__).parents[2] / "examples"
TESTS = Path(__file__).parents[1]
LINE = {"heading": 2.0, "speed": 0.5}  # Ex. 4's goal motion


def _run(world, motion, **extra):
    overrides = {"experiment": None, "goal.motion": motion, "world.duration": 30.0, **extra}
    return pbtrack.run(pbtrack.load_scenario("paper/ex4_line", overrides), world)


def test_a_user_line_flies_as_the_built_in_line_bit_for_bit(world):
    built_in = _run(world, {"type": "line", **LINE})
    user = _run(world, {"type": "user_motion:line", **LINE})
    assert set(built_in.trajectory) == set(user.trajectory)
    for column, values in built_in.trajectory.items():
        nan = np.asarray(values).dtype.kind == "f"
        assert np.array_equal(values, user.trajectory[column], equal_nan=nan), column
    assert user.metrics["capture_time"] == built_in.metrics["capture_time"]


def test_the_example_figure_eight_is_where_its_formula_puts_it(world, monkeypatch):
    monkeypatch.syspath_prepend(str(EXAMPLES))
    size, period = 6.0, 40.0
    result = _run(
        world,
        {"type": "figure_eight:make", "size": size, "period": period},
        **{"world.duration": 5.0},
    )
    scenario = result.scenario
    t = np.asarray(result.trajectory["t"])
    w = 2 * math.pi / period
    x = scenario.goal.x + size * np.sin(w * t)
    y = scenario.goal.y + 0.5 * size * np.sin(2 * w * t)
    assert np.allclose(result.trajectory["goal_x"], x, atol=1e-12)
    assert np.allclose(result.trajectory["goal_y"], y, atol=1e-12)


def test_the_motion_draws_from_the_episodes_seeded_generator(world):
    runs = [_run(world, {"type": "user_motion:jitter"}, seed=s) for s in (1, 1, 2)]
    same, other = runs[0].trajectory["goal_heading"], runs[2].trajectory["goal_heading"]
    assert np.array_equal(same, runs[1].trajectory["goal_heading"])
    assert same[0] != other[0]


def _pbtrack(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(EXAMPLES), str(TESTS)]))
    return subprocess.run(
        [sys.executable, "-m", "pbtrack", *args],
        capture_output=True, text=True, env=env, cwd=cwd, timeout=300, check=False,
    )  # fmt: skip


def test_the_motion_runs_in_eval_workers_as_in_one_run(tmp_path):
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        "seeds: 2\n"
        "set: {world.duration: 8.0, experiment: null, goal.motion: {type: 'user_motion:jitter'}}\n"
        "blocks:\n  - {name: jitter, base: paper/ex4_line}\n"
    )
    done = _pbtrack("eval", str(suite), "--workers", "2", "--out", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    lines = (tmp_path / "out" / "results.jsonl").read_text().splitlines()
    records = {r["seed"]: r for r in map(json.loads, lines)}
    assert len(records) == 2 and all(r["status"] == "ok" for r in records.values())
    for seed, record in records.items():
        alone = _pbtrack(
            "run", "paper/ex4_line", "--set", "experiment=null", "--set", "world.duration=8",
            "--set", "goal.motion={type: 'user_motion:jitter'}", "--seed", str(seed),
            "--out", str(tmp_path / f"alone{seed}"),
        )  # fmt: skip
        assert alone.returncode == 0, alone.stderr
        metrics = json.loads((tmp_path / f"alone{seed}" / "metrics.json").read_text())
        assert record["metrics"]["min_range"] == metrics["min_range"]


@pytest.mark.parametrize(
    ("motion", "words"),
    [
        ({"type": "no_module_here:make"}, "cannot import"),
        ({"type": "user_motion:no_state"}, "without a state() method"),
        ({"type": "user_motion:two_numbers"}, "did not give (x, y, heading, speed)"),
        ({"type": "user_motion:line", "sped": 1.0}, "failed"),
        ({"type": "user_motion:absent"}, "no callable 'absent'"),
    ],
)
def test_a_broken_motion_is_refused_when_the_scenario_loads(motion, words):
    with pytest.raises(ScenarioError, match=r"goal\.motion\.type") as caught:
        pbtrack.load_scenario("paper/ex4_line", {"experiment": None, "goal.motion": motion})
    assert words in str(caught.value) and "\n" not in str(caught.value)


def test_a_motion_that_fails_mid_run_is_one_line_naming_its_key(tmp_path):
    done = _pbtrack(
        "run", "paper/ex4_line", "--set", "experiment=null", "--set", "world.duration=3",
        "--set", "goal.motion={type: 'user_motion:fails_later'}", "--out", str(tmp_path / "r"),
    )  # fmt: skip
    assert done.returncode == 1 and done.stderr.count("\n") == 1
    assert "goal.motion.type" in done.stderr and "out of track" in done.stderr
    assert "internal error" not in done.stderr and not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    ("motion", "words"),
    [
        ("user_motion:exits_at_once", "called sys.exit(3)"),
        ("user_motion:strings", "'1.0' is not a number"),
        ("user_motion:far_away", "out of bounds"),
    ],
)
def test_a_hostile_motion_is_refused_when_the_scenario_loads(motion, words):
    with pytest.raises(ScenarioError, match=r"goal\.motion\.type") as caught:
        pbtrack.load_scenario(
            "paper/ex4_line", {"experiment": None, "goal.motion": {"type": motion}}
        )
    assert words in str(caught.value)


def test_a_motion_that_exits_mid_run_is_one_line_naming_the_scenario(tmp_path):
    done = _pbtrack(
        "run", "paper/ex4_line", "--set", "experiment=null", "--set", "world.duration=3",
        "--set", "goal.motion={type: 'user_motion:exits_later'}", "--out", str(tmp_path / "r"),
    )  # fmt: skip
    assert done.returncode == 1 and done.stderr.count("\n") == 1
    assert done.stderr.startswith("pbtrack: paper/ex4_line: goal.motion.type:")
    assert "sys.exit(0)" in done.stderr and not (tmp_path / "r").exists()


def test_a_motion_that_changes_the_folder_leaves_the_outputs_where_asked(tmp_path):
    done = _pbtrack(
        "run", "paper/ex4_line", "--set", "experiment=null", "--set", "world.duration=3",
        "--set", "goal.motion={type: 'user_motion:moves_away'}", "--out", "here", cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["here"]
    assert (tmp_path / "here" / "metrics.json").is_file()


def test_an_episode_whose_motion_exits_fails_alone(tmp_path):
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        "seeds: 1\n"
        "set: {world.duration: 3.0, experiment: null}\n"
        "blocks:\n"
        "  - name: a\n    base: paper/ex4_line\n    factors:\n      goal.motion:\n"
        "        - {type: 'user_motion:exits_later'}\n        - {type: 'user_motion:line'}\n"
    )
    done = _pbtrack("eval", str(suite), "--workers", "2", "--out", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    lines = (tmp_path / "out" / "results.jsonl").read_text().splitlines()
    status = sorted((r["status"], r.get("error", "")[:40]) for r in map(json.loads, lines))
    assert [s for s, _ in status] == ["failed", "ok"]
    assert "PluginError" in status[0][1]
