"""examples/learned_detector: trained on a short `pbtrack dataset`, it finds the goal's
pixels on frames it was not trained on, and plugs in by the detector contract."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import run_cli

pytest.importorskip("sklearn", reason="the learn extra (scikit-learn) is not installed")
pytestmark = pytest.mark.slow  # a dataset, a training and a run

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SHORT = ["--set", "world.duration=4.0", "--set", "camera.preset=realistic"]
LOOKALIKES = ["--set", "world.distractors={count: 4, x: [3.0, 20.0], y: [-2.0, 16.0]}"]


def test_trained_on_a_dataset_it_scores_and_runs(tmp_path):
    data = tmp_path / "data"
    made = run_cli("dataset", "chase_vision", "--out", str(data), *SHORT, *LOOKALIKES)
    assert made.returncode == 0, made.stderr
    model = tmp_path / "model.pkl"
    trained = subprocess.run(
        [sys.executable, str(EXAMPLES / "learned_detector" / "train.py"), str(data),
         "--out", str(model)],
        capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip
    assert trained.returncode == 0, trained.stderr
    words = trained.stdout.split()
    precision = float(words[words.index("precision") + 1].rstrip(","))
    recall = float(words[words.index("recall") + 1])
    assert precision > 0.8 and recall > 0.8  # on held-out frames' pixels
    env = {**os.environ, "PYTHONPATH": str(EXAMPLES)}
    out = tmp_path / "run"
    ran = subprocess.run(
        [sys.executable, "-m", "pbtrack", "run", "chase_vision", "--out", str(out), *SHORT,
         "--set", "perception.detector=learned_detector.detector:make",
         "--set", f"perception.detector_options={{model: '{model}'}}"],
        capture_output=True, text=True, timeout=300, env=env, check=False,
    )  # fmt: skip
    assert ran.returncode == 0, ran.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["detection_rate"] > 0.9
    assert metrics["wrong_target_fraction"] < 0.05


def test_without_a_model_it_says_how_to_train_one(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(EXAMPLES)}
    ran = subprocess.run(
        [sys.executable, "-m", "pbtrack", "run", "chase_vision", "--out", str(tmp_path / "r"),
         "--set", "perception.detector=learned_detector.detector:make",
         "--set", f"perception.detector_options={{model: '{tmp_path / 'none.pkl'}'}}"],
        capture_output=True, text=True, timeout=300, env=env, check=False,
    )  # fmt: skip
    assert ran.returncode != 0
    assert "train one first" in ran.stderr and "Traceback" not in ran.stderr
