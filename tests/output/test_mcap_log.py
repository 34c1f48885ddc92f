"""``--log mcap``: the file read back with the ``mcap`` reader, against the run's own outputs."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("foxglove", reason="the mcap extra is not installed")
mcap_reader = pytest.importorskip("mcap.reader", reason="the mcap reader is not installed")
protobuf = pytest.importorskip("mcap_protobuf.decoder", reason="mcap-protobuf-support is missing")

from pbtrack.angles import wrap_to_pi, yaw_from_quaternion  # noqa: E402
from pbtrack.output.mcap_log import TOPICS, McapLog  # noqa: E402
from pbtrack.resolve import load_scenario  # noqa: E402
from pbtrack.sim.runner import run_scenario  # noqa: E402

CLUTTER = {
    "world.duration": 4.0,
    "camera.width": 160,
    "camera.height": 120,
    "goal.x": 9.0,
    "goal.y": 7.0,
    "obstacle_field.x": [2.0, 12.0],
    "obstacle_field.y": [-4.0, 10.0],
    "obstacle_field.count": 5,
}


class _Json:
    """Decodes the JSON channels (``mcap`` has no JSON decoder of its own)."""

    def decoder_for(self, encoding, schema):
        return json.loads if encoding == "json" else None


def _messages(path, topics=None):
    with open(path, "rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[protobuf.DecoderFactory(), _Json()])
        out = []
        for schema, channel, message, decoded in reader.iter_decoded_messages(topics=topics):
            out.append((schema, channel, message, decoded))
        return out


@pytest.fixture(scope="module")
def logged(tmp_path_factory, world):
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    scenario = load_scenario("clutter_random", CLUTTER)
    result = run_scenario(scenario, world, logs=[lambda episode: McapLog(path, episode)])
    return path, result


def test_every_channel_is_there_with_its_schema(logged):
    path, _ = logged
    with open(path, "rb") as f:
        summary = mcap_reader.make_reader(f).get_summary()
    found = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert found == TOPICS
    encodings = {c.topic: c.message_encoding for c in summary.channels.values()}
    assert encodings["/tracker"] == encodings["/truth"] == "json"
    assert encodings["/tf"] == "protobuf"


def test_messages_match_the_runs_own_outputs(logged):
    path, result = logged
    messages = _messages(path)
    by_topic: dict[str, list] = {}
    for _, channel, message, decoded in messages:
        by_topic.setdefault(channel.topic, []).append((message, decoded))
    ticks = len(result.trajectory["t"])
    for topic in ("/tf", "/odom", "/tracker", "/truth"):
        assert len(by_topic[topic]) == ticks, topic
        times = [m.log_time for m, _ in by_topic[topic]]
        assert times == sorted(set(times)), topic  # one a tick, increasing
        assert times[-1] == round(result.trajectory["t"][-1] * 1e9)
    # one image, one calibration and one annotation set per row of frames.csv
    frames = len(result.frames["t"])
    for topic in ("/camera/image", "/camera/calibration", "/camera/detections"):
        assert len(by_topic[topic]) == frames, topic
    assert len(by_topic["/lidar"]) == result.metrics["scans"]
    # the base transform is trajectory.csv's pose
    trajectory = result.trajectory
    for i, (_, decoded) in enumerate(by_topic["/tf"]):
        base = next(t for t in decoded.transforms if t.child_frame_id == "base_link")
        assert base.translation.x == pytest.approx(trajectory["robot_x"][i], abs=1e-9)
        assert base.translation.y == pytest.approx(trajectory["robot_y"][i], abs=1e-9)
        q = base.rotation
        yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)
        assert wrap_to_pi(yaw - trajectory["robot_yaw"][i]) == pytest.approx(0.0, abs=1e-9)
    # the tracker's estimate and the truth, as trajectory.csv holds them
    for i, (message, _) in enumerate(by_topic["/tracker"]):
        row = json.loads(message.data)
        assert row["mode"] == trajectory["mode"][i]
        los = trajectory["los_est"][i]
        assert (row["los_est"] is None) == math.isnan(los)
        if not math.isnan(los):
            assert row["los_est"] == los
    truth = [json.loads(m.data)["range"] for m, _ in by_topic["/truth"]]
    assert np.array_equal(truth, trajectory["range_true"])


def test_an_image_decodes_to_its_calibrated_size_and_marks_the_true_centre(logged):
    import cv2

    path, result = logged
    images = _messages(path, ["/camera/image"])
    calibrations = _messages(path, ["/camera/calibration"])
    annotations = _messages(path, ["/camera/detections"])
    for (_, _, _, image), (_, _, _, k), (_, _, _, notes), u_true in zip(
        images, calibrations, annotations, result.frames["u_true"], strict=True
    ):
        rgb = cv2.imdecode(np.frombuffer(image.data, np.uint8), cv2.IMREAD_COLOR)
        assert rgb.shape[:2] == (k.height, k.width)
        assert image.format == "jpeg" and image.frame_id == k.frame_id == "camera_optical"
        if math.isfinite(u_true):  # the true centre, in the (possibly cropped) image
            left = 80 - k.K[2]  # the window's offset: cx of the whole camera is 80
            marks = [c.position.x - 0.5 + left for c in notes.circles]
            assert any(abs(x - u_true) < 1e-9 for x in marks)


def test_a_missing_extra_is_one_clear_line(monkeypatch):
    from conftest import hide_module

    from pbtrack.errors import MissingExtraError
    from pbtrack.output import mcap_log

    hide_module(monkeypatch, "foxglove")
    with pytest.raises(MissingExtraError, match=r"pip install 'pbtrack\[mcap\]'"):
        mcap_log.require_foxglove()


def test_quaternions_of_rotation_matrices():
    from scipy.spatial.transform import Rotation

    from pbtrack.output.poses import HEAD_FROM_OPTICAL, OPTICAL_IN_HEAD
    from pbtrack.output.poses import quaternion as _quaternion

    rotations = Rotation.random(500, random_state=0)
    for matrix, expected in zip(rotations.as_matrix(), rotations.as_quat(), strict=True):
        q = np.array(_quaternion(matrix))
        assert min(abs(q - expected).max(), abs(q + expected).max()) < 1e-12  # q and −q alike
    assert Rotation.from_quat(OPTICAL_IN_HEAD).as_matrix() == pytest.approx(HEAD_FROM_OPTICAL)


def test_the_cli_writes_run_mcap_into_the_run_folder(tmp_path):
    from conftest import run_cli

    out = tmp_path / "ex1"
    done = run_cli("run", "paper/ex1_stationary", "--log", "mcap", "--out", str(out))
    assert done.returncode == 0, done.stderr
    with open(out / "run.mcap", "rb") as f:
        summary = mcap_reader.make_reader(f).get_summary()
    topics = {c.topic for c in summary.channels.values()}
    assert topics == {"/tf", "/odom", "/tracker", "/truth", "/scene"}  # no camera, no lidar
    counts = summary.statistics.channel_message_counts
    by_topic = {c.topic: counts.get(c.id, 0) for c in summary.channels.values()}
    ticks = len((out / "trajectory.csv").read_text().splitlines()) - 1
    assert by_topic["/tf"] == by_topic["/tracker"] == ticks
    bad = run_cli("run", "paper/ex1_stationary", "--log", "bag", "--out", str(tmp_path / "x"))
    assert bad.returncode == 2 and "invalid choice: 'bag'" in bad.stderr
