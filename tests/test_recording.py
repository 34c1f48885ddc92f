"""--video and --frames: MP4s that read back with the expected frame count and size."""

import csv
import json

import cv2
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
    assert done.stderr == "" and "ven =" not in done.stdout  # the plugin's prints silenced
    assert done.stdout.count("\n") == 2
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["detection_rate"] >= 0.98
    assert metrics["los_rmse_deg"] <= 0.5


def test_every_frame_is_the_whole_view_when_windows_touch_the_edges(tmp_path):
    """The headline run: near its end the goal is large and off-centre, and the detection
    window touches the image's edges (at frame 412 it covers 319 of the 320 columns). Each
    frame of the video and each PNG must still be the whole 320 × 240 view, and the video's
    frames must be the PNGs' (a frame of another size would shear every later one)."""
    out = tmp_path / "run"
    done = run_cli("run", "chase_vision", "--video", "--frames", "--out", str(out))
    assert done.returncode == 0, done.stderr
    rows = np.genfromtxt(out / "frames.csv", delimiter=",", names=True)
    assert np.any((rows["rendered"] > 0.5) & (rows["rendered"] < 1.0))  # edge-wide windows
    pngs = sorted((out / "frames").glob("*.png"))
    assert len(pngs) == len(rows)
    reader = imageio_ffmpeg.read_frames(str(out / "camera.mp4"))
    assert tuple(next(reader)["size"]) == (320, 240)
    decoded = [np.frombuffer(f, np.uint8).reshape(240, 320, 3) for f in reader]
    assert len(decoded) == len(pngs)
    for png, frame in zip(pngs, decoded, strict=True):
        image = cv2.cvtColor(cv2.imread(str(png)), cv2.COLOR_BGR2RGB)
        assert image.shape == (240, 320, 3), png.name
        assert np.abs(image.astype(int) - frame).mean() < 8.0, png.name  # H.264's loss only
    # `detected` is 1 or 0 on the camera's frames and empty between them
    with (out / "trajectory.csv").open() as f:
        detected = [row["detected"] for row in csv.DictReader(f)]
    assert sum(value != "nan" for value in detected) == len(rows)
    assert set(detected) <= {"0.0", "1.0", "nan"}


def test_the_top_view_draws_a_random_obstacle_field(tmp_path):
    """`clutter_random` has no fixed obstacles, only a field drawn from the seed."""
    out = tmp_path / "run"
    done = run_cli(
        "run", "clutter_random", "--video", "--set", "world.duration=0.5", "--out", str(out)
    )
    assert done.returncode == 0, done.stderr
    reader = imageio_ffmpeg.read_frames(str(out / "topdown.mp4"))
    next(reader)
    first = np.frombuffer(next(reader), np.uint8).reshape(480, 480, 3).astype(int)
    grey = np.all(np.abs(first - 150) < 12, axis=-1)  # obstacles are drawn (150, 150, 150)
    assert grey.sum() > 14 * 20  # its 14 obstacles, some 20 px and more each
