"""`pbtrack eval` end to end: executors agree, an interrupted suite resumes, failures are
recorded and do not stop the suite, and the reports rebuild from results.jsonl alone."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import default_sigint, run_cli

from pbtrack.cli import main
from pbtrack.eval.episode import run_episode
from pbtrack.eval.run import evaluate
from pbtrack.eval.suite import load_suite

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

TIMING_FREE = "metrics"  # what must agree between runs (wall time is kept apart)


def lines(path):
    text = path.read_text(encoding="utf-8")
    assert text == "" or text.endswith("\n")
    return [json.loads(line) for line in text.splitlines()]


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    outcome = evaluate("smoke", out, workers=2)
    return out, outcome


def test_smoke_on_two_local_workers(local_run):
    out, outcome = local_run
    records = lines(out / "results.jsonl")
    suite = load_suite("smoke")
    assert sorted(r["id"] for r in records) == sorted(e.id for e in suite.episodes)
    assert all(r["status"] == "ok" for r in records), [r.get("error") for r in records]
    assert outcome.ran == 8 and outcome.failed == 0
    assert not (out / "logs").exists()  # no episode logs unless asked (--log)
    assert not any("log_file" in r for r in records)
    for name in ("summary.md", "summary.csv", "capture_vs_N.png", "vision_vs_oracle.png"):
        assert (out / name).stat().st_size > 0
    rows = (out / "summary.csv").read_text().splitlines()
    assert len(rows) == 1 + 4  # a header and the four cells
    caught = sum(r["metrics"]["captured"] for r in records)
    assert caught == sum(int(row.split(",")[5]) for row in rows[1:])  # the "captured" column
    vision = [r for r in records if r["cell"]["perception.mode"] == "vision"]
    assert all(
        r["metrics"]["los_rmse_in_view_deg"] < 0.1 for r in vision
    )  # the vision issue's bound


def test_a_local_ray_in_this_process_gives_each_episodes_own_metrics(tmp_path):
    """The Python API with ``executor="ray"``, Ray already imported here (so a Ray of the
    process's own, with its token in the environment): each episode's metrics are those of
    the episode run alone."""
    pytest.importorskip("ray", reason="Ray cannot be installed on this platform")
    suite = tmp_path / "two.yaml"
    suite.write_text(
        "seeds: 2\nset: {world.duration: 3.0, camera.width: 80, camera.height: 60}\n"
        "blocks:\n  - {name: near, base: chase_vision}\n"
    )
    evaluate(str(suite), tmp_path / "out", workers=2, executor="ray")
    on_ray = {r["id"]: r[TIMING_FREE] for r in lines(tmp_path / "out" / "results.jsonl")}
    alone = {e.id: run_episode(e.spec())[TIMING_FREE] for e in load_suite(str(suite)).episodes}
    assert len(alone) == 2 and on_ray == alone


def test_an_interrupted_suite_resumes_with_every_episode_once(local_run, tmp_path, capsys):
    out = tmp_path / "eval"
    results = out / "results.jsonl"
    process = subprocess.Popen(
        [sys.executable, "-m", "pbtrack", "eval", "smoke", "--out", str(out), "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,  # even where the tests run with SIGINT ignored (`&`)
    )
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline and process.poll() is None:
        if results.exists() and len(results.read_text().splitlines()) >= 2:
            break
        time.sleep(0.05)
    assert process.poll() is None, "the suite ended before it could be interrupted"
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "--resume" in stderr
    partial = lines(results)  # every line whole
    assert 2 <= len(partial) < 8
    assert main(["eval", "smoke", "--out", str(out)]) == 2  # without --resume: refused
    assert "--resume" in capsys.readouterr().err
    outcome = evaluate("smoke", out, workers=2, resume=True)
    assert outcome.skipped == len(partial) and outcome.ran == 8 - len(partial)
    finished = lines(results)
    ids = [r["id"] for r in finished]
    assert len(ids) == len(set(ids)) == 8
    reference = {r["id"]: r[TIMING_FREE] for r in lines(local_run[0] / "results.jsonl")}
    assert {r["id"]: r[TIMING_FREE] for r in finished} == reference  # deterministic


def test_an_episode_that_raises_is_recorded_and_the_suite_goes_on(tmp_path):
    (tmp_path / "boom_law.py").write_text(
        "class Boom:\n"
        "    def yaw_rate(self, law_input):\n"
        "        if law_input.t > 1.0:\n"
        "            raise RuntimeError('boom at 1 s')\n"
        "        return 0.0\n"
        "def make():\n"
        "    return Boom()\n"
    )
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        """\
seeds: 2
set: {world.duration: 5.0}
blocks:
  - name: fine
    base: chase_random
  - name: crashing
    base: chase_random
    set: {guidance.law: "boom_law:make"}
"""
    )
    out = tmp_path / "out"
    done = run_cli("eval", str(suite), "--out", str(out), "--workers", "1", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    records = {r["id"]: r for r in lines(out / "results.jsonl")}
    assert len(records) == 4
    assert all(records[f"fine/seed={s}"]["status"] == "ok" for s in (0, 1))
    for seed in (0, 1):
        failed = records[f"crashing/seed={seed}"]
        assert failed["status"] == "failed"
        assert "boom at 1 s" in failed["error"]
    summary = (out / "summary.md").read_text()
    assert "2 failed" in summary and "boom at 1 s" in summary
    # the report rebuilds from results.jsonl alone
    (out / "summary.md").unlink()
    rebuilt = run_cli("report", str(out))
    assert rebuilt.returncode == 0, rebuilt.stderr
    assert (out / "summary.md").read_text() == summary


def test_ray_missing_is_a_clear_message(tmp_path, monkeypatch):
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    (tmp_path / "ray").mkdir()
    (tmp_path / "ray" / "__init__.py").write_text("raise ImportError('no ray here')\n")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "pbtrack",
            "eval",
            "smoke",
            "--executor",
            "ray",
            "--out",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )
    assert done.returncode == 2
    assert "pip install 'pbtrack[ray]'" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()  # refused before the folder was made
