"""A video's end: the final tick's view, then a held closing frame whose banner says how the
run ended, as it was judged."""

import imageio_ffmpeg
import numpy as np
import pytest

from pbtrack.output import style
from pbtrack.output.ending import closing_frame, held_frames
from pbtrack.output.video import Recording
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.sim.sinks import Ending


def _in_color(image, color, tolerance=30):
    """How many pixels of ``image`` are within ``tolerance`` of ``color`` in each channel."""
    return int(np.all(np.abs(image.astype(int) - color) <= tolerance, axis=-1).sum())


@pytest.mark.parametrize("size", [(320, 240), (160, 120), (1224, 748)])
@pytest.mark.parametrize("outcome", ["captured", "false_capture", "timeout"])
def test_the_closing_frame_darkens_the_last_and_names_the_outcome_in_its_colour(size, outcome):
    width, height = size
    rng = np.random.default_rng(0)
    last = rng.integers(200, 256, (height, width, 3), dtype=np.uint8)  # a bright frame
    kept = last.copy()
    closing = closing_frame(last, Ending(outcome, 4.62, 0.46, 0.5))
    assert np.array_equal(last, kept)  # the frame given, already written, is left as it was
    assert closing.shape == last.shape and closing.dtype == np.uint8
    edge = closing[: height // 8].astype(float)  # above the banner: darkened to 45 %
    assert edge.mean() == pytest.approx(0.45 * kept[: height // 8].mean(), rel=0.02)
    title = _in_color(closing, style.outcome_rgb(outcome), tolerance=12)
    assert title > 0.002 * width * height  # the title's strokes, in the outcome's colour
    assert _in_color(kept, style.outcome_rgb(outcome), tolerance=12) < title / 20
    written = np.flatnonzero(np.any(np.abs(closing.astype(int) - (255, 255, 255)) < 40, -1).any(0))
    assert written.min() > 0.03 * width and written.max() < 0.97 * width  # inside the frame


def test_each_other_outcome_gets_its_own_title():
    last = np.full((240, 320, 3), 200, np.uint8)
    frames = {
        outcome: closing_frame(last, Ending(outcome, 3.0, 1.2, 0.5))
        for outcome in ("captured", "false_capture", "lost", "escaped", "collision", "timeout")
    }
    for outcome, frame in frames.items():
        others = [o for o in frames if o != outcome]
        assert all(np.abs(frame.astype(int) - frames[o]).sum() > 0 for o in others), outcome


def _decoded(path):
    reader = imageio_ffmpeg.read_frames(str(path))
    width, height = next(reader)["size"]
    return [np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader]


class _Ends:
    """A frame sink that keeps how the run ended."""

    def __init__(self):
        self.frames, self.endings = 0, []

    def write(self, frame):
        self.frames += 1

    def finish(self, ending):
        self.endings.append(ending)


@pytest.mark.slow  # an end-to-end run with its three videos
def test_a_video_ends_on_the_capture_then_holds_a_banner_that_says_captured(world, tmp_path):
    """The headline chase started 1.5 m from the goal: caught at t = 2.58 s, at a control tick
    between camera frames (15 frames/s, 60 ticks/s). Each video shows that final tick once
    more than frames.csv has frames, then holds its closing frame 1.5 s (22 frames): the
    final tick's darkened under the banner, CAPTURED in the outcome's colour."""
    near = {"robot.x": 12.5, "robot.y": 8.0, "robot.yaw": 0.5, "world.duration": 4.0}
    scenario = load_scenario("chase_vision", near)
    ends = _Ends()
    with Recording(tmp_path, scenario, video=True, frames=False) as recording:
        result = run_scenario(scenario, world, sinks=[recording, ends])
    m, t = result.metrics, result.trajectory["t"]
    assert m["end_reason"] == "captured" and (len(t) - 1) % 4 != 0  # between camera frames
    (ending,) = ends.endings
    assert ending.outcome == "captured" and ending.t == t[-1]
    assert ending.range_true == result.trajectory["range_true"][-1] <= 0.5
    assert ending.final is not None and ending.final.t == t[-1]  # the capture itself
    assert ending.final.record.range_true == pytest.approx(ending.range_true)
    camera_frames, held = len(result.frames["t"]), held_frames(scenario.camera.rate_hz)
    assert ends.frames == camera_frames and held == 22
    color = style.outcome_rgb("captured")
    for name in ("camera.mp4", "topdown.mp4", "replay.mp4"):
        frames = _decoded(tmp_path / name)
        assert len(frames) == camera_frames + 1 + held, name
        final, closing = frames[-held - 1].astype(int), frames[-1].astype(int)
        assert all(np.abs(f.astype(int) - closing).mean() < 2 for f in frames[-held:]), name
        top = slice(0, final.shape[0] // 8)  # above the banner: the final tick's, darkened
        assert closing[top].mean() == pytest.approx(0.45 * final[top].mean(), abs=4), name
        assert _in_color(closing, color, 20) > 0.002 * closing[..., 0].size, name
        assert _in_color(final, color, 20) < 0.0005 * final[..., 0].size, name
