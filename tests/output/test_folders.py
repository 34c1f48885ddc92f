"""Output folders: never overwritten, never shared by two runs, never half-written."""

import os
import subprocess
import sys
import time

import pytest
from conftest import run_cli

from pbtrack.errors import ScenarioError
from pbtrack.output import folders
from pbtrack.output.files import write_text
from pbtrack.output.folders import (
    StagedFolder,
    check_free,
    check_not_inside_results,
    default_folder,
)
from pbtrack.paper import _slug

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them


def _snapshot(root):
    return {p: p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_an_existing_run_folder_is_refused_and_left_as_it_was(tmp_path):
    out = tmp_path / "run"
    first = run_cli("run", "paper/ex1_stationary", "--out", str(out))
    assert first.returncode == 0, first.stderr
    before = _snapshot(tmp_path)
    again = run_cli(
        "run", "paper/ex1_stationary", "--set", "guidance.N=5", "--out", str(out), cwd=tmp_path
    )
    assert again.returncode == 2
    assert again.stderr.count("\n") == 1 and "already exists" in again.stderr
    assert _snapshot(tmp_path) == before
    assert not list(tmp_path.glob(".*partial*"))


@pytest.mark.parametrize("out", ["", ".", "here.txt"])
def test_the_current_folder_or_a_file_is_refused(tmp_path, out):
    (tmp_path / "scenario.yaml").write_text("mine\n")
    (tmp_path / "here.txt").write_text("mine\n")
    before = _snapshot(tmp_path)
    done = run_cli("run", "paper/ex1_stationary", "--out", out, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert _snapshot(tmp_path) == before


def test_an_empty_folder_may_be_used(tmp_path):
    (tmp_path / "empty").mkdir()
    check_free(tmp_path / "empty")
    with StagedFolder(tmp_path / "empty") as folder:
        write_text(folder.staging / "a.txt", "a")
    assert folder.path == tmp_path / "empty"
    assert (tmp_path / "empty" / "a.txt").read_text() == "a"


def test_a_failed_run_leaves_nothing(tmp_path):
    final = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt), StagedFolder(final) as folder:
        write_text(folder.staging / "trajectory.csv", "t\n0\n")
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def _interrupted_at_line(k, final):
    """Enter ``StagedFolder(final)`` with a Ctrl-C raised at its module's k-th line run;
    whether the interrupt came before the body."""
    lines = 0

    def tracer(frame, event, arg):
        nonlocal lines
        if event == "line" and frame.f_code.co_filename == folders.__file__:
            lines += 1
            if lines == k:
                raise KeyboardInterrupt
        return tracer

    sys.settrace(tracer)
    try:
        with StagedFolder(final):
            sys.settrace(None)
    except KeyboardInterrupt:
        return True
    finally:
        sys.settrace(None)
    return False


def test_a_ctrl_c_at_any_line_of_making_the_folder_leaves_nothing(tmp_path):
    """From the checks to the body's first line, wherever Ctrl-C lands (the staging folder
    about to be made, just made, named or not yet), nothing is left behind."""
    k = 1
    while _interrupted_at_line(k, tmp_path / f"run{k}"):
        assert list(tmp_path.iterdir()) == [], f"at line {k}"
        k += 1
    assert k > 10  # the lines of making it were all passed through
    assert [p.name for p in tmp_path.iterdir()] == [f"run{k}"]


def test_runs_that_pick_the_same_default_name_get_folders_of_their_own(tmp_path, monkeypatch):
    monkeypatch.setattr(folders.time, "strftime", lambda fmt: "20260101-000000")
    names = [default_folder("paper/ex1", tmp_path) for _ in range(3)]
    assert len(set(names)) == 1  # the same second: the same name
    staged = [StagedFolder(name, numbered=True) for name in names]
    for k, folder in enumerate(staged):  # every run is under way before any ends
        write_text(folder.staging / "metrics.json", str(k))
    for folder in staged:
        folder.__exit__(None, None, None)
    published = [folder.path for folder in staged]
    assert [p.name for p in published] == [
        "paper_ex1-20260101-000000",
        "paper_ex1-20260101-000000-2",
        "paper_ex1-20260101-000000-3",
    ]
    assert [(p / "metrics.json").read_text() for p in published] == ["0", "1", "2"]


def test_an_explicit_folder_taken_meanwhile_keeps_this_runs_outputs(tmp_path):
    final = tmp_path / "run"
    folder = StagedFolder(final)
    write_text(folder.staging / "metrics.json", "mine")
    final.mkdir()
    (final / "other.txt").write_text("theirs")
    with pytest.raises(ScenarioError, match="taken by another run"):
        folder.__exit__(None, None, None)
    assert (final / "other.txt").read_text() == "theirs"
    assert (folder.staging / "metrics.json").read_text() == "mine"


def test_two_runs_started_together_both_keep_their_results(tmp_path):
    command = [sys.executable, "-m", "pbtrack", "run", "paper/ex1_stationary"]
    runs = [
        subprocess.Popen(command, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        for _ in range(2)
    ]
    for run in runs:
        _, err = run.communicate(timeout=120)
        assert run.returncode == 0, err
    made = sorted((tmp_path / "runs").iterdir())
    assert len(made) == 2
    for folder in made:
        assert {"metrics.json", "trajectory.csv", "scenario.yaml", "path.png"} <= {
            p.name for p in folder.iterdir()
        }


@pytest.mark.parametrize("mask", [0o022, 0o027])
def test_files_and_folders_respect_the_umask(tmp_path, mask):
    previous = os.umask(mask)
    try:
        with StagedFolder(tmp_path / "run") as folder:
            write_text(folder.staging / "metrics.json", "{}")
    finally:
        os.umask(previous)
    assert (tmp_path / "run").stat().st_mode & 0o777 == 0o777 & ~mask
    assert (tmp_path / "run" / "metrics.json").stat().st_mode & 0o777 == 0o666 & ~mask


def test_default_names_are_one_safe_folder_name():
    name = default_folder("a/b\x00c" + "x" * 300).name
    assert "/" not in name and "\x00" not in name and len(name) <= folders.MAX_NAME + 16
    assert time.strftime("%Y") in name


def test_variant_labels_that_look_alike_get_folders_of_their_own():
    taken: set[str] = set()
    labels = ["c = π/4", "c = −π/4", "N = 2", "N/2", "N = 2"]
    slugs = [_slug(label, taken) for label in labels]
    assert len(set(slugs)) == len(labels)
    assert slugs[:4] == ["c_pi_over_4", "c_-pi_over_4", "N_2", "N_over_2"]


def test_a_folder_is_results_by_the_files_pbtrack_writes_there(tmp_path):
    """docs/ beside its paper.md page is not a `pbtrack paper` folder; one with paper.json is."""
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "paper.md").write_text("# a page\n")
    check_not_inside_results(tmp_path / "docs" / "standard")
    (tmp_path / "docs" / "paper.json").write_text("{}")
    with pytest.raises(ScenarioError, match=r"paper\.json"):
        check_not_inside_results(tmp_path / "docs" / "standard")
