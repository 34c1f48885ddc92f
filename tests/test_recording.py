"""--video and --frames: MP4s that read back with the expected frame count and size."""

import csv
import json

import cv2
import imageio_ffmpeg
import numpy as np
import pytest
from conftest import run_cli

from pbtrack.env.placement import scenario_obstacles
from pbtrack.output import style
from pbtrack.output.ending import held_frames
from pbtrack.output.topview import FOOTER, HEADER
from pbtrack.output.video import Recording
from pbtrack.resolve import load_scenario

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them


def _decoded(path):
    """Every frame of an MP4, decoded: its size (width, height) and the frames."""
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    assert meta["codec"].startswith("h264"), path.name
    width, height = meta["size"]
    return (width, height), [np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader]


def test_every_video_of_a_run_with_obstacles_has_a_frame_for_each_camera_frame(tmp_path):
    """`clutter_random` (a random field of 14 obstacles): camera.mp4, topdown.mp4 and
    replay.mp4 each decode to one frame per row of frames.csv (the run ends on a camera
    frame), then the closing frame held 1.5 s, of the sizes the views have; the replay is
    the onboard view (scaled to the top view's height) beside the top view, over its strip
    of plots; the top view shows the field."""
    out = tmp_path / "run"
    done = run_cli(
        "run",
        "clutter_random",
        "--video",
        "--frames",
        *("--set", "world.duration=2.0", "--set", "camera.width=160", "--set", "camera.height=120"),
        "--out",
        str(out),
    )
    assert done.returncode == 0, done.stderr
    rows = np.genfromtxt(out / "frames.csv", delimiter=",", names=True)
    frames = 2 * 15 + 1  # 15 frames/s over 2 s, t = 0 included
    assert len(rows) == frames
    pngs = sorted((out / "frames").glob("*.png"))
    assert len(pngs) == frames and pngs[0].name == "000000.png"
    top_height = HEADER + 480 + FOOTER
    onboard_width = 2 * round(160 * top_height / 120 / 2)
    sizes = {
        "camera.mp4": (160, 120),
        "topdown.mp4": (480, top_height),
        "replay.mp4": (onboard_width + 480, top_height + Recording.STRIP),
    }
    decoded, held = {}, held_frames(15)
    for name, size in sizes.items():
        decoded[name] = _decoded(out / name)
        assert decoded[name][0] == size, name
        assert len(decoded[name][1]) == len(rows) + held, name
    assert not list(out.glob(".*"))  # no partial files left
    assert (out / "los.png").is_file()
    last_top = decoded["topdown.mp4"][1][-held - 1].astype(int)  # the last camera frame's
    replay = decoded["replay.mp4"][1][-held - 1].astype(int)
    assert np.abs(replay[:top_height, onboard_width:] - last_top).mean() < 6  # H.264's loss
    field = scenario_obstacles(load_scenario("clutter_random"))
    painted = np.zeros(last_top.shape[:2], bool)
    for color in {style.rgb(tuple(o.color)) for o in field}:  # each in its own colour
        painted |= np.all(np.abs(last_top - color) < 12, axis=-1)
    assert painted.sum() > 14 * 20  # its 14 obstacles, some 20 px and more each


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
    assert metrics["los_rmse_in_view_deg"] <= 0.5


def test_every_frame_is_the_whole_view_when_windows_touch_the_edges(tmp_path):
    """The headline chase, started near the goal (caught at 10.8 s): near its end the goal is
    large and off-centre, and the detection window touches the image's edges (17 frames
    render more than half the image but not all of it). Each frame of the video and each PNG
    must still be the whole 320 × 240 view, and the video's frames must be the PNGs' (a
    frame of another size would shear every later one), then the capture's own tick (between
    camera frames) and the closing frame, held."""
    out = tmp_path / "run"
    near = ("--set", "robot.x=8", "--set", "robot.y=14", "--set", "robot.yaw=0.5")
    done = run_cli("run", "chase_vision", *near, "--video", "--frames", "--out", str(out))
    assert done.returncode == 0, done.stderr
    rows = np.genfromtxt(out / "frames.csv", delimiter=",", names=True)
    assert np.any((rows["rendered"] > 0.5) & (rows["rendered"] < 1.0))  # edge-wide windows
    pngs = sorted((out / "frames").glob("*.png"))
    assert len(pngs) == len(rows)
    reader = imageio_ffmpeg.read_frames(str(out / "camera.mp4"))
    assert tuple(next(reader)["size"]) == (320, 240)
    decoded = [np.frombuffer(f, np.uint8).reshape(240, 320, 3) for f in reader]
    assert len(decoded) == len(pngs) + 1 + held_frames(15)
    for png, frame in zip(pngs, decoded[: len(pngs)], strict=True):
        image = cv2.cvtColor(cv2.imread(str(png)), cv2.COLOR_BGR2RGB)
        assert image.shape == (240, 320, 3), png.name
        assert np.abs(image.astype(int) - frame).mean() < 8.0, png.name  # H.264's loss only
    # `detected` is 1 or 0 on the camera's frames and empty between them
    with (out / "trajectory.csv").open() as f:
        detected = [row["detected"] for row in csv.DictReader(f)]
    assert sum(value != "nan" for value in detected) == len(rows)
    assert set(detected) <= {"0.0", "1.0", "nan"}
