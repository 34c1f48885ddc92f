"""The command line around the runs: validate, schema, help pages, -v, Ctrl-C, paper folders."""

import json
import re
import signal
import subprocess
import sys
import time
import weakref

import pytest
from conftest import default_sigint, run_cli

from pbtrack.cli import main

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them


def test_validate_a_scenario_and_a_suite_without_running_them(tmp_path, capsys):
    assert main(["validate", "chase_vision", "--set", "guidance.N=4"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and "chase_vision: valid scenario (vision, dynamic" in out
    assert main(["validate", "smoke"]) == 0
    assert "smoke: valid suite, 8 episodes in" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["validate", "chase_vision", "--set", "guidance.N=0.5"], ["guidance.N", "≥ 1"]),
        (["validate", "nope"], ["nope", "no such file"]),
        (["validate", "smoke", "--set", "guidance.N=0.5"], ["smoke", "guidance.N", "≥ 1"]),
    ],
)
def test_validate_names_the_problem(args, words, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and all(w in err for w in words), err


def test_schema_is_json_schema_of_a_scenario(capsys):
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert {"world", "robot", "goal", "guidance", "camera"} <= set(schema["properties"])


@pytest.mark.parametrize("command", ["run", "eval", "paper", "validate", "schema", "report"])
def test_every_subcommand_help_says_what_it_does(command, capsys):
    with pytest.raises(SystemExit) as stop:
        main([command, "--help"])
    assert stop.value.code == 0
    page = capsys.readouterr().out
    description = page.split("\n\n")[1]  # after the usage paragraph
    assert len(description.split()) >= 8, page


def test_verbose_logs_what_is_done(tmp_path):
    done = run_cli("-v", "run", "paper/ex1_stationary", "--out", str(tmp_path / "o"))
    assert done.returncode == 0, done.stderr
    assert "running paper/ex1_stationary" in done.stderr
    quiet = run_cli("run", "paper/ex1_stationary", "--out", str(tmp_path / "q"))
    assert quiet.stderr == ""


def test_paper_reruns_never_replace_or_merge_and_each_variant_has_a_folder(tmp_path):
    for _ in range(2):
        done = run_cli("paper", "--experiment", "paper/ex5_circle", cwd=tmp_path)
        assert done.returncode == 0, done.stderr
    made = sorted((tmp_path / "runs").iterdir())
    assert len(made) == 2 and all(p.name.startswith("paper-") for p in made)
    for folder in made:
        variants = sorted(p.name for p in (folder / "ex5_circle").iterdir() if p.is_dir())
        assert len(variants) == 6, variants  # "c = π/4" and "c = −π/4" apart
        assert "N_3_c_pi_over_4" in variants and "N_3_c_-pi_over_4" in variants
        assert (folder / "paper.md").is_file()


@pytest.mark.parametrize(
    ("signum", "wait_for", "extra"),
    [
        (signal.SIGINT, ".o.partial-*/frames/*.png", ["--video", "--frames"]),
        (signal.SIGTERM, ".o.partial-*", []),
        (signal.SIGHUP, ".o.partial-*", []),
    ],
)
def test_a_signal_during_a_run_stops_it_and_leaves_no_folder(tmp_path, signum, wait_for, extra):
    """Ctrl-C, a batch scheduler's SIGTERM and a closed terminal's SIGHUP alike."""
    process = subprocess.Popen(
        [sys.executable, "-m", "pbtrack", "run", "chase_vision", "--out", "o", *extra],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,  # even where the tests run with SIGINT ignored (`&`)
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not list(tmp_path.glob(wait_for)):
        time.sleep(0.05)
    time.sleep(0.3)
    assert process.poll() is None, "the run ended before it could be stopped"
    process.send_signal(signum)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert err.count("\n") == 1 and "interrupted" in err
    assert list(tmp_path.iterdir()) == []


def _ctrl_c_that_python_swallows():
    """Ctrl-C handled inside a weakref's callback, where Python prints "Exception ignored"
    for the KeyboardInterrupt and goes on (as it does in its import machinery's own)."""

    class Body:
        pass

    def callback(_):
        signal.raise_signal(signal.SIGINT)  # the handler runs here, in the callback

    body = Body()
    ref = weakref.ref(body, callback)
    del body
    return ref


@pytest.mark.skipif(
    signal.getsignal(signal.SIGINT) is not signal.default_int_handler,
    reason="Ctrl-C is ignored in this process (a background job)",
)
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")  # the swallowing
def test_a_ctrl_c_that_python_swallows_still_stops_the_run(tmp_path, monkeypatch, capsys):
    from pbtrack.sim.runner import Run

    step = Run.step
    ticks = []

    def step_and_press(self, command):
        ticks.append(1)
        if len(ticks) == 20:
            _ctrl_c_that_python_swallows()
        return step(self, command)

    monkeypatch.setattr(Run, "step", step_and_press)
    code = main(["run", "paper/ex1_stationary", "--out", str(tmp_path / "o")])
    assert capsys.readouterr().err.endswith("interrupted; nothing half-written was left\n")
    assert code == 130 and len(ticks) == 20  # at the tick it came, not at the run's end
    assert list(tmp_path.iterdir()) == []


def test_a_pursuit_law_set_on_the_command_line_takes_its_own_n_and_c(tmp_path):
    """Ex. 4's file writes N = 3 and c = 0 for PN; --set guidance.law=deviated_pursuit takes
    N = 1 and c = lead in their place, says so in one line, and flies exactly as PN with
    N = 1 and c = 30° (the same law); an N written on the command line beside it is refused."""
    law = run_cli(
        "run", "paper/ex4_line", "--out", str(tmp_path / "law"),
        "--set", "guidance.law=deviated_pursuit", "--set", "guidance.lead=30deg",
    )  # fmt: skip
    assert law.returncode == 0, law.stderr
    notice = law.stderr.strip().splitlines()
    assert len(notice) == 1 and "guidance.N = 3.0, guidance.c = 0.0" in notice[0]
    pn = run_cli(
        "run", "paper/ex4_line", "--out", str(tmp_path / "pn"),
        "--set", "guidance.N=1", "--set", "guidance.c=30deg",
    )  # fmt: skip
    assert pn.returncode == 0, pn.stderr
    trajectories = [(tmp_path / f / "trajectory.csv").read_bytes() for f in ("law", "pn")]
    assert trajectories[0] == trajectories[1]
    both = run_cli(
        "validate", "paper/ex4_line", "--set", "guidance.law=deviated_pursuit",
        "--set", "guidance.N=3",
    )  # fmt: skip
    assert both.returncode == 2
    assert both.stderr.strip().splitlines()[-1].endswith("(set on the command line)")
    assert len(both.stderr.strip().splitlines()) == 1


def _run_on_a_terminal(args, cwd):
    """``pbtrack ARGS`` with stderr on a pseudo-terminal of 100 × 24: (exit status,
    stdout, what the terminal showed)."""
    import fcntl
    import os
    import pty
    import select
    import struct
    import termios

    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    process = subprocess.Popen(
        [sys.executable, "-m", "pbtrack", *args], cwd=cwd, stdout=subprocess.PIPE,
        stderr=follower,
    )  # fmt: skip
    os.close(follower)
    shown = b""
    while select.select([leader], [], [], 120)[0]:
        try:
            chunk = os.read(leader, 65536)
        except OSError:  # the run closed its end
            break
        if not chunk:
            break
        shown += chunk
    os.close(leader)
    out = process.stdout.read().decode()
    return process.wait(60), out, shown.decode(errors="replace")


def test_run_shows_its_progress_on_a_terminal_and_nothing_in_a_pipe(tmp_path):
    """On a terminal: simulated time against the duration, the mode and the range, up to
    the end of the run (Ex. 1 ends at its capture, 36.98 s of 120); piped: stderr is empty.
    The run is the same, byte for byte, either way."""
    code, out, shown = _run_on_a_terminal(["run", "paper/ex1_stationary", "--out", "tty"], tmp_path)
    assert code == 0, shown
    lines = [line for line in shown.replace("\r", "\n").splitlines() if "%|" in line]
    assert len(lines) >= 2
    assert "t = 0.0 of 120 s" in lines[0]
    assert "t = 37.0 of 120 s, navigate, r = 0.10 m" in lines[-1]  # the capture radius
    piped = run_cli("run", "paper/ex1_stationary", "--out", "pipe", cwd=tmp_path)
    assert piped.returncode == 0 and piped.stderr == ""

    def steady(text):  # what a run prints, less its speed
        return re.sub(r"[\d.]+× real time", "× real time", text)

    assert steady(piped.stdout) == steady(out).replace("tty", "pipe")
    assert piped.stdout.startswith("paper/ex1_stationary: caught the goal at t = 36.98 s")
    bytes_ = [(tmp_path / f / "trajectory.csv").read_bytes() for f in ("tty", "pipe")]
    assert bytes_[0] == bytes_[1]
