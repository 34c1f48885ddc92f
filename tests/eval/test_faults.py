"""Faults around a suite: a second eval on one folder, foreign or damaged results, killed
workers and a killed parent, an unreachable Ray address."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import run_cli
from fault_tasks import die_or_finish

from pbtrack.cli import main
from pbtrack.errors import ScenarioError
from pbtrack.eval.executors import DIED, run_local
from pbtrack.eval.results import FolderLock, ResultsLog
from pbtrack.eval.run import evaluate

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

TINY_SUITE = """\
description: one short oracle episode per seed
seeds: 2
set: {world.duration: 1.0}
blocks:
  - {name: blöck, base: paper/ex1_stationary}
"""
"""A suite of two ~0.1 s episodes, with a non-ASCII block name."""


def _suite(tmp_path, text=TINY_SUITE, name="tiny.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_a_second_eval_on_a_folder_in_use_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    with FolderLock(out):
        with pytest.raises(ScenarioError, match="another `pbtrack eval`"):
            evaluate(_suite(tmp_path), out, workers=1)
        assert not (out / "results.jsonl").exists()
    evaluate(_suite(tmp_path), out, workers=1)  # free again once the holder is gone
    assert len(ResultsLog(out / "results.jsonl").read()) == 2


def test_two_evals_started_together_run_each_episode_once(tmp_path):
    suite, out = _suite(tmp_path), tmp_path / "out"
    command = [sys.executable, "-m", "pbtrack", "eval", suite, "--out", str(out)]
    runs = [
        subprocess.Popen([*command, "--workers", "1"], stderr=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    results = [(run.wait(timeout=120), run.stderr.read()) for run in runs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    refused = next(err for code, err in results if code == 2)
    assert "another `pbtrack eval`" in refused or "not empty" in refused
    records = ResultsLog(out / "results.jsonl").read()
    assert sorted(r["id"] for r in records) == ["blöck/seed=0", "blöck/seed=1"]
    assert "| 2 |" in (out / "summary.md").read_text()


def test_resume_refuses_results_without_a_manifest_or_of_another_suite(tmp_path, capsys):
    out = tmp_path / "out"
    evaluate(_suite(tmp_path), out, workers=1)
    other = _suite(tmp_path, TINY_SUITE.replace("seeds: 2", "seeds: 3"), "other.yaml")
    with pytest.raises(ScenarioError, match="another suite"):
        evaluate(other, out, workers=1, resume=True)
    (out / "suite.json").unlink()
    with pytest.raises(ScenarioError, match=r"no suite\.json"):
        evaluate(_suite(tmp_path), out, workers=1, resume=True)
    (out / "suite.json").write_text("{not json")
    assert main(["eval", _suite(tmp_path), "--out", str(out), "--resume"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "suite.json" in err and "damaged" in err


def test_a_last_line_cut_inside_a_utf8_character_is_dropped_and_rerun(tmp_path):
    out = tmp_path / "out"
    evaluate(_suite(tmp_path), out, workers=1)
    path = out / "results.jsonl"
    data = path.read_bytes()
    second = data.index(b"\n") + 1
    cut = data.index("ö".encode(), second) + 1  # inside the two bytes of ö
    path.write_bytes(data[:cut])
    assert len(ResultsLog(path).read()) == 1
    report = run_cli("report", str(out))
    assert report.returncode == 0, report.stderr
    assert "1 episodes" in report.stdout and "cut short" in report.stderr
    outcome = evaluate(_suite(tmp_path), out, workers=1, resume=True)
    assert (outcome.skipped, outcome.ran) == (1, 1)
    assert path.read_bytes().decode("utf-8").count("\n") == 2


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished run of the tiny suite, to copy and damage."""
    root = tmp_path_factory.mktemp("finished")
    evaluate(_suite(root), root / "out", workers=1)
    return root


@pytest.mark.parametrize(
    "damage", ["{}\n", "not json\n", "[1, 2]\n", '{"id": 1}\n', b"\xff\xfe\n".decode("latin-1")]
)
def test_a_damaged_middle_line_is_named_never_skipped(finished, tmp_path, damage, capsys):
    shutil.copytree(finished, tmp_path, dirs_exist_ok=True)
    out = tmp_path / "out"
    path = out / "results.jsonl"
    first, second = path.read_text(encoding="utf-8").splitlines(keepends=True)
    path.write_bytes(first.encode() + damage.encode("latin-1") + second.encode())
    before = path.read_bytes()
    for args in (["report", str(out)], ["eval", _suite(tmp_path), "--out", str(out), "--resume"]):
        assert main(args) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
        assert "results.jsonl:2" in err and "damaged" in err
    assert path.read_bytes() == before  # nothing repaired behind the user's back


def test_a_killed_worker_charges_only_the_episode_that_kills_it(tmp_path):
    specs = [{"id": f"ok{k}", "sleep": 0.2} for k in range(5)]
    specs.insert(1, {"id": "killer", "die": True})
    specs.insert(4, {"id": "flaky", "die_once": True, "mark": str(tmp_path / "mark")})
    records = []
    run_local(specs, 2, records.append, task=die_or_finish)
    status = {r["id"]: r["status"] for r in records}
    assert len(records) == len(specs) == len(status)
    assert status.pop("killer") == "failed"
    assert all(s == "ok" for s in status.values()), status  # the flaky one ran again
    assert next(r for r in records if r["id"] == "killer")["error"] == DIED


HANG_SCRIPT = """
from fault_tasks import finish_then_hang_at_exit
from pbtrack.eval.executors import run_local
if __name__ == "__main__":
    run_local([{"id": "a"}], 1, lambda r: print(r["id"], r["status"]), finish_then_hang_at_exit)
"""


def test_a_worker_deaf_to_sigterm_is_killed_and_the_parent_exits(tmp_path):
    """A worker that cannot end on SIGTERM is killed: the executor's manager thread joins its
    workers without a timeout, so one left alive would keep the parent from ever exiting."""
    script = tmp_path / "hang.py"
    script.write_text(HANG_SCRIPT)
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1])}  # for fault_tasks
    done = subprocess.run(
        [sys.executable, str(script)], env=env, capture_output=True, text=True, timeout=90
    )  # a hang is a TimeoutExpired here; without the kill this never returns
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["a", "ok"]
    assert "did not end on SIGTERM; killed" in done.stderr


def _children(pid):
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return found


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_the_workers_leave_no_model_folder_behind(tmp_path, monkeypatch):
    """The pool's workers are terminated at its end: each removes its world's folder."""
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    monkeypatch.setenv("TMPDIR", str(temporary))  # the spawned workers' temporary folder
    evaluate(_suite(tmp_path), tmp_path / "o", workers=2)
    records = [json.loads(line) for line in (tmp_path / "o" / "results.jsonl").open()]
    assert [r["status"] for r in records] == ["ok", "ok"]
    assert list(temporary.iterdir()) == []


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc to find the workers")
def test_workers_end_when_the_parent_is_killed(tmp_path):
    suite = _suite(tmp_path, TINY_SUITE.replace("world.duration: 1.0", "world.duration: 600.0"))
    out = tmp_path / "o"
    parent = subprocess.Popen(
        [sys.executable, "-m", "pbtrack", "eval", suite, "--workers", "2", "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "TMPDIR": str(tmp_path)},  # what a SIGKILL leaves stays in there
    )
    deadline = time.monotonic() + 60
    workers = []
    while time.monotonic() < deadline and len(workers) < 2:
        time.sleep(0.2)
        workers = [pid for pid in _children(parent.pid) if b"resource_tracker" not in _cmdline(pid)]
    assert len(workers) >= 2, "the workers did not start"
    time.sleep(2.0)  # into their episodes
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(map(_alive, workers)):
        time.sleep(0.1)
    survivors = [pid for pid in workers if _alive(pid)]
    for pid in survivors:
        os.kill(pid, signal.SIGKILL)
    assert not survivors


def _cmdline(pid):
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def test_an_unreachable_ray_address_is_one_line_in_seconds(tmp_path):
    started = time.monotonic()
    done = run_cli(
        "eval",
        "smoke",
        "--executor",
        "ray",
        "--address",
        "127.0.0.1:9",
        "--out",
        str(tmp_path / "o"),
    )
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "127.0.0.1:9" in done.stderr
    assert not (tmp_path / "o").exists()
    assert time.monotonic() - started < 60  # Ray alone retries for minutes


def test_the_manifest_names_the_suite(tmp_path):
    out = tmp_path / "out"
    evaluate(_suite(tmp_path), out, workers=1)
    assert json.loads((out / "suite.json").read_text())["suite"] == "tiny"


def test_resume_refuses_a_suite_whose_base_file_changed(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text("robot: {x: 0.0, y: 0.0, yaw: aligned}\ngoal: {x: 5.0, y: 5.0}\n")
    suite = _suite(
        tmp_path, "seeds: 2\nset: {world.duration: 0.5}\nblocks:\n  - {name: b, base: base.yaml}\n"
    )
    out = tmp_path / "out"
    evaluate(suite, out, workers=1)
    path = out / "results.jsonl"
    path.write_text(path.read_text().splitlines(keepends=True)[0])  # as if interrupted
    base.write_text(base.read_text().replace("x: 5.0, y: 5.0", "x: 1.0, y: 1.0"))
    with pytest.raises(ScenarioError, match="another suite or another definition"):
        evaluate(suite, out, workers=1, resume=True)
