"""Shared helpers for the tests, and the environment they run in: nothing they start
writes into the user's home (matplotlib's cache goes to a temporary folder of this
process's), and a Ray they start listens on 127.0.0.1 only."""

from __future__ import annotations

import atexit
import functools
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

if "MPLCONFIGDIR" not in os.environ:  # before anything imports matplotlib; children inherit it
    os.environ["MPLCONFIGDIR"] = tempfile.mkdtemp(prefix="pbtrack-tests-mpl-")
    atexit.register(shutil.rmtree, os.environ["MPLCONFIGDIR"], ignore_errors=True)
os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")  # before Ray is imported
# Where bytecode is never written (PYTHONDONTWRITEBYTECODE), each of the hundreds of processes
# the suite starts (command lines, spawned eval workers, Ray's) would compile pbtrack again:
# they write it as Python does by default, beside the sources (git ignores it). A cache
# folder of the session's own (PYTHONPYCACHEPREFIX) would keep the tree clean but recompile
# every dependency into it once, which cost as much as it saved.
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)

import pytest

from pbtrack.config.schema import Scenario
from pbtrack.resolve import load_scenario
from pbtrack.world import World


@functools.cache
def bundled(name: str) -> Scenario:
    """A bundled scenario as written, loaded once per process: for choosing what to
    parametrize over when the tests are collected (each worker collects every module)."""
    return load_scenario(name)


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """``python -m pbtrack ARGS`` in a fresh process, as a user would run it."""
    return subprocess.run(
        [sys.executable, "-m", "pbtrack", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=300,
        check=False,
    )


@pytest.fixture(scope="session")
def world() -> World:
    """One PyBullet world for the whole session, rebuilt by each run (as the runner expects)."""
    with World() as shared:
        yield shared


def default_sigint() -> None:
    """For a child process: Ctrl-C's default action, which a shell's background job inherits
    as ignored (Python then installs no KeyboardInterrupt for it)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def hide_module(monkeypatch: pytest.MonkeyPatch, hidden: str) -> None:
    """Make ``import hidden`` fail, as where an optional extra is not installed."""
    import builtins

    real = builtins.__import__

    def fake(name: str, *args: object, **kwargs: object) -> object:
        if name == hidden:
            raise ImportError(name)
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake)


LONGEST_FIRST = (
    "test_vision_scenarios.py",
    "eval/test_ray_cluster.py",
    "eval/test_eval.py",
    "test_obstacle_runs.py",
    "test_interrupt_video.py",
    "eval/test_faults.py",
    "perception/test_detector_plugin.py",
    "tracker/test_identity.py",
    "test_scenarios.py",
    "gym/test_gym_env.py",
    "test_cli.py",
    "examples/test_learned_detector.py",
    "perception/test_consistency_gate.py",
    "test_recording.py",
    "test_dynamic.py",
    "test_paper.py",
)
"""The files of over 15 s each, longest first (as measured with ``--durations=0``), scheduled
before the rest: the two workers take a file whole (``--dist loadfile``), so a long one
started last would leave the other worker idle."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The long files first, then the other slow ones, then the rest (each in its order)."""
    tests = Path(__file__).parent

    def rank(item: pytest.Item) -> int:
        relative = Path(item.path).relative_to(tests).as_posix()
        if relative in LONGEST_FIRST:
            return LONGEST_FIRST.index(relative)
        return len(LONGEST_FIRST) + (0 if item.get_closest_marker("slow") else 1)

    items.sort(key=rank)
