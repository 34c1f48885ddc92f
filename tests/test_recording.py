"""--video and --frames: MP4s that read back with the expected frame count and size."""

import json

import imageio_ffmpeg
import numpy as np
from conftest import run_cli


def test_video_and_frames(tmp_path):
    out = tmp_path / "run"
    done = run_cli(
        "run",
        "chase_vision",
        "--video",
        "--frames",
        "--set",
        "world.duration=2.0",
        "--set",
        "camera.width=160",
        "--set",
        "camera.height=120",
        "--out",
        str(out),
    )
    assert done.returncode == 0, done.stderr
    frames = 2 * 15 + 1  # 15 frames/s over 2 s, t = 0 included
    pngs = sorted((out / "frames").glob("*.png"))
    assert len(pngs) == frames and pngs[0].name == "000000.png"
    for name, size in (("camera.mp4", (160, 120)), ("topdown.mp4", (480, 480))):
        reader = imageio_ffmpeg.read_frames(str(out / name))
        meta = next(reader)
        assert tuple(meta["size"]) == size
        assert meta["codec"].startswith("h264")
        count = sum(1 for _ in reader)
        assert count == frames
    assert not list(out.glob(".*"))  # no partial files left
    for extra in ("frames.csv", "los.png"):
        assert (out / extra).is_file()
    rows = np.genfromtxt(out / "frames.csv", delimiter=",", names=True)
    assert len(rows) == frames


def test_recording_needs_vision(tmp_path):
    done = run_cli("run", "paper/ex1_stationary", "--video", "--out", str(tmp_path / "o"))
    assert done.returncode == 2
    assert "perception.mode" in done.stderr and "vision" in done.stderr


def test_egl_renderer_sees_the_goal_or_says_why_not(tmp_path):
    """`camera.renderer: egl` renders with PyBullet's EGL plugin (a software one where no GPU
    exists). Its colours and pixel convention differ from TinyRenderer's; vision must still
    see the goal. Where no EGL can be loaded, the run must fail with one clear line."""
    out = tmp_path / "run"
    done = run_cli(
        "run",
        "chase_vision",
        "--set",
        "camera.renderer=egl",
        "--set",
        "world.duration=1.0",
        "--out",
        str(out),
    )
    if done.returncode == 2:
        assert "camera.renderer" in done.stderr and "Traceback" not in done.stderr
        return
    assert done.returncode == 0, done.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["detection_rate"] >= 0.98
    assert metrics["los_rmse_deg"] <= 0.5
