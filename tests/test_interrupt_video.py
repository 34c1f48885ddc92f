"""Ctrl-C anywhere in a ``--video`` run: the encoders' threads and ffmpeg are stopped with
a deadline, so the run ends at once with exit 130 and leaves nothing (a file of its own, so
that the scheduler can put it beside the other slow tests)."""

import signal
import subprocess
import sys
import time

import pytest
from conftest import default_sigint

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

FRAMES = 31  # 2 s at the camera's 15 Hz, the first frame at t = 0
COMMAND = [
    sys.executable, "-m", "pbtrack", "run", "chase_vision", "--video", "--frames",
    "--out", "o", "--set", "world.duration=2", "--set", "camera.width=160",
    "--set", "camera.height=120",
]  # fmt: skip


def _frames_written(folder):
    staged = list(folder.glob(".o.partial-*"))
    return len(list((staged[0] / "frames").glob("*.png"))) if staged else -1


def test_ctrl_c_at_twenty_points_of_a_video_run_exits_130_within_10_s(tmp_path):
    """At twenty points of a run, told apart by how many frames it has written (from its
    folder just begun, before the encoders start, to its last frame, while they finish):
    each Ctrl-C stops the run in under 10 s with exit 130 and nothing left behind. Two runs
    at a time, each stopped at its own point."""
    points = [round(i * FRAMES / 19) for i in range(20)]  # frames written: 0, 2, …, 31
    landed = 0
    for pair in (points[i::10] for i in range(10)):
        runs = []
        for at in pair:
            folder = tmp_path / f"at{at}-{len(runs)}"
            folder.mkdir()
            process = subprocess.Popen(
                COMMAND, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                preexec_fn=default_sigint,
            )  # fmt: skip
            runs.append([at, folder, process, None])
        deadline = time.monotonic() + 120
        while any(r[3] is None for r in runs) and time.monotonic() < deadline:
            for run in runs:
                at, folder, process, sent = run
                if sent is None and (process.poll() is not None or _frames_written(folder) >= at):
                    process.send_signal(signal.SIGINT)
                    run[3] = time.monotonic()
            time.sleep(0.005)
        for at, folder, process, sent in runs:
            _, err = process.communicate(timeout=30)
            if (folder / "o").exists():  # it ended first (Ctrl-C then stops Python's exit)
                assert at == FRAMES, (at, err)  # only possible after the last frame
                assert process.returncode in (0, -signal.SIGINT), (at, err)
                assert sorted(p.name for p in folder.iterdir()) == ["o"]
                assert (folder / "o" / "replay.mp4").stat().st_size > 0
                continue
            landed += 1
            assert time.monotonic() - sent < 10, f"at {at} frames"
            assert process.returncode == 130, (at, err)
            assert err.count("\n") == 1 and "interrupted" in err, (at, err)
            assert list(folder.iterdir()) == [], (at, err)
    assert landed >= 19
