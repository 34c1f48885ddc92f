"""Ctrl-C anywhere in a ``--video`` run: the encoders' threads and ffmpeg are stopped with
a deadline, so the run ends at once with exit 130 and leaves nothing (a file of its own, so
that the scheduler can put it beside the other slow tests)."""

import signal
import subprocess
import sys
import time

from conftest import default_sigint


def test_ctrl_c_at_twenty_points_of_a_video_run_exits_130_within_10_s(tmp_path):
    """At twenty points of a run, told apart by how many frames it has written (from its
    folder just begun, before the encoders start, to its last frame, while they finish):
    each Ctrl-C stops the run in under 10 s with exit 130 and nothing left behind (the
    encoders' threads and ffmpeg are stopped with a deadline, never joined without one)."""
    frames = 46  # 3 s at the camera's 15 Hz, the first frame at t = 0
    command = [
        sys.executable, "-m", "pbtrack", "run", "chase_vision", "--video", "--frames",
        "--out", "o", "--set", "world.duration=3", "--set", "camera.width=160",
        "--set", "camera.height=120",
    ]  # fmt: skip
    landed = 0
    for i in range(20):
        at = round(i * frames / 19)  # frames written when Ctrl-C is sent: 0, 2, …, 46
        folder = tmp_path / f"stop{i}"
        folder.mkdir()
        process = subprocess.Popen(
            command, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            preexec_fn=default_sigint,
        )  # fmt: skip
        deadline = time.monotonic() + 120
        while process.poll() is None and time.monotonic() < deadline:
            staged = list(folder.glob(".o.partial-*"))
            if staged and len(list((staged[0] / "frames").glob("*.png"))) >= at:
                break
            time.sleep(0.005)
        process.send_signal(signal.SIGINT)
        stopped = time.monotonic()
        _, err = process.communicate(timeout=30)
        if (folder / "o").exists():  # it ended first (Ctrl-C then stops Python's exit)
            assert at == frames, (i, err)  # only possible after the last frame
            assert process.returncode in (0, -signal.SIGINT), (i, err)
            assert sorted(p.name for p in folder.iterdir()) == ["o"]
            assert (folder / "o" / "replay.mp4").stat().st_size > 0
            continue
        landed += 1
        assert time.monotonic() - stopped < 10, f"point {i}"
        assert process.returncode == 130, (i, err)
        assert err.count("\n") == 1 and "interrupted" in err, (i, err)
        assert list(folder.iterdir()) == [], (i, err)
    assert landed >= 19
