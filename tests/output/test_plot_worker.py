"""The figures drawn by a forked child: the same files as drawn here, and drawn here when the
child cannot; no child left behind."""

import os
import pickle
import signal
import subprocess
import sys

import pytest

import pbtrack
from pbtrack.output.plot_worker import PlotWorker, draw, plain
from pbtrack.output.run_dir import figures, write_run

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")

SHORT = {"world.duration": 3.0}


@pytest.fixture(scope="module")
def result():
    return pbtrack.run(
        pbtrack.load_scenario("clutter_random", {**SHORT, "camera.width": 96, "camera.height": 72})
    )


def _gone(pid):
    try:
        os.waitpid(pid, os.WNOHANG)
    except ChildProcessError:
        return True
    return False


def test_the_childs_figures_are_the_ones_drawn_here(result, tmp_path, monkeypatch):
    here, there = tmp_path / "here", tmp_path / "there"
    write_run(here, result)  # no worker: drawn in this process
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    with PlotWorker() as worker:
        pid = worker._pid
        assert pid is not None
        write_run(there, result, worker)
    assert _gone(pid)  # reaped, no zombie
    names = sorted(p.name for p in here.iterdir())
    assert {"path.png", "los.png"} <= set(names)
    assert names == sorted(p.name for p in there.iterdir())
    for name in names:
        assert (here / name).read_bytes() == (there / name).read_bytes(), name


def test_the_child_is_sent_plain_data_that_draws_the_same_figures(tmp_path):
    """What the child unpickles imports neither the schema nor pydantic (a third of a second
    more on its path), and draws the same bytes: obstacles, the avoidance's switches and
    its polar histogram's engagement included."""
    ex6 = pbtrack.run(pbtrack.load_scenario("paper/ex6_obstacle_moving"))
    here, there = tmp_path / "here", tmp_path / "there"
    jobs = figures(here, ex6)
    assert {"plot_paths", "plot_histogram"} <= {name for name, *_ in jobs} and ex6.switches
    code = "import pickle, sys; pickle.loads(sys.stdin.buffer.read()); print(*sys.modules)"
    loaded = subprocess.run(
        [sys.executable, "-c", code], input=pickle.dumps(plain(jobs)), capture_output=True,
        check=True,
    ).stdout.decode().split()  # fmt: skip
    assert "pbtrack.output.plot_worker" in loaded
    assert not [m for m in loaded if m.startswith(("pbtrack.config", "pydantic"))], loaded
    draw(jobs)
    draw(plain(figures(there, ex6)))
    names = sorted(p.name for p in here.iterdir())
    assert names == ["histogram.png", "path.png"]
    for name in names:
        assert (here / name).read_bytes() == (there / name).read_bytes(), name


def test_a_child_that_died_leaves_the_figures_to_this_process(result, tmp_path, monkeypatch):
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    worker = PlotWorker()
    os.kill(worker._pid, signal.SIGKILL)
    worker.start(figures(tmp_path, result))
    worker.finish()
    assert (tmp_path / "path.png").stat().st_size > 0
    assert worker._pid is None


def test_one_core_or_no_fork_draws_here(result, tmp_path, monkeypatch):
    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    worker = PlotWorker()
    assert worker._pid is None
    worker.start(figures(tmp_path, result))
    worker.finish()
    assert (tmp_path / "path.png").stat().st_size > 0


def test_closing_before_the_figures_ends_the_child(monkeypatch):
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    with PlotWorker() as worker:
        pid = worker._pid
    assert _gone(pid) and worker._pid is None


def test_a_run_loads_no_matplotlib_in_its_own_process(tmp_path):
    code = (
        "import sys; sys.argv = ['pbtrack', 'run', 'paper/ex1_stationary', '--set', "
        "'world.duration=2', '--out', sys.argv[1]]\n"
        "from pbtrack.cli import main\n"
        "main(); print('matplotlib' in sys.modules)\n"
    )
    import subprocess

    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "o")],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip().splitlines()[-1] == "False"  # the child drew path.png
    assert (tmp_path / "o" / "path.png").stat().st_size > 0
