"""--video and --frames: MP4s that read back with the expected frame count and size."""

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
