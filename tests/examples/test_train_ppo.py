"""examples/train_ppo.py runs from its documentation: a short training, its files, the
held-out scores of the three policies."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

if importlib.util.find_spec("stable_baselines3") is None:  # not imported here: torch takes 3 s
    pytest.skip("the rl extra is not installed", allow_module_level=True)
pytestmark = pytest.mark.slow

SCRIPT = Path(__file__).resolve().parents[2] / "examples" / "train_ppo.py"


def test_a_short_training_writes_its_model_curve_and_scores(tmp_path):
    out = tmp_path / "ppo"
    args = [sys.executable, str(SCRIPT), "--steps", "600", "--envs", "1", "--eval-seeds", "2"]
    done = subprocess.run(
        [*args, "--duration", "1.0", "--out", str(out)],
        capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "episodes.csv", "evaluation.json", "learning_curve.png", "model.zip",
    ]  # fmt: skip
    scores = json.loads((out / "evaluation.json").read_text())
    for name in ("ppo", "tracker", "random"):
        assert scores[name]["episodes"] == 2 and scores[name]["seeds"] == [500, 501]
        assert scores[name]["end_reasons"] == ["timeout", "timeout"]  # 1 s: nobody catches
    rows = (out / "episodes.csv").read_text().splitlines()
    assert rows[0] == "timestep,return,end_reason" and len(rows) - 1 == scores["training_episodes"]
    assert scores["training_episodes"] == 1024 // 61  # one rollout of 1024 steps, 61 each
    assert scores["steps"] == 1024 and "trained 1024 steps" in done.stdout  # what it did
    again = subprocess.run([*args, "--out", str(out)], capture_output=True, text=True, check=False)
    assert again.returncode == 2 and again.stderr.count("\n") == 1  # the folder is taken
    assert "already exists" in again.stderr
