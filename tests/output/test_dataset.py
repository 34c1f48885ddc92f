"""``pbtrack dataset``: the COCO file, its boxes against the goal's projection, the images."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest
from conftest import run_cli

from pbtrack.output.dataset import Coco, DatasetLog
from pbtrack.resolve import load_scenario
from pbtrack.sensors.camera import Intrinsics
from pbtrack.sim.runner import run_scenario

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

NEAR = {"world.duration": 3.0, "goal.x": 4.0, "goal.y": 2.0, "goal.motion.speed": 0.25}
SUITE = """\
description: a tiny suite, oracle and vision
seeds: 1
set: {world.duration: 1.0, camera.width: 160, camera.height: 120}
blocks:
  - name: near
    base: chase_vision
    factors:
      perception.mode: [oracle, vision]
"""


def _sphere_box(centre, radius, position, rotation, k):
    """The box [u0, v0, u1, v1] of a sphere's image, in closed form: the image planes through
    the optical centre tangent to the sphere (x = a·z and y = b·z), in OpenCV's pixels."""
    x, y, z = np.asarray(rotation).T @ (np.asarray(centre) - np.asarray(position))
    bounds = []
    for lateral, f, c in ((x, k.fx, k.cx), (y, k.fy, k.cy)):
        root = math.sqrt(lateral**2 + z**2 - radius**2)
        slopes = [(lateral * z + s * radius * root) / (z**2 - radius**2) for s in (-1, 1)]
        bounds.append([f * a + c for a in slopes])
    (u0, u1), (v0, v1) = bounds
    return u0, v0, u1, v1


def depth_of(root, image):
    return cv2.imread(str(root / image["depth_file"]), cv2.IMREAD_UNCHANGED)


def _centroid(rle: dict) -> tuple[float, float]:
    """The centroid (x, y) of a COCO uncompressed RLE mask, in COCO's pixels."""
    height, width = rle["size"]
    flat = np.repeat(np.arange(len(rle["counts"])) % 2, rle["counts"]).astype(bool)
    rows, cols = np.nonzero(flat.reshape((height, width), order="F"))
    return cols.mean() + 0.5, rows.mean() + 0.5


def test_run_lengths_are_cocos_and_keep_a_one_pixel_sliver():
    from pbtrack.output.dataset import run_lengths

    mask = np.zeros((4, 3), bool)
    mask[1:3, 0] = True  # column 0, rows 1-2
    mask[0, 2] = True  # a single pixel
    assert run_lengths(mask) == {"size": [4, 3], "counts": [1, 2, 5, 1, 3]}
    full = np.ones((2, 2), bool)
    assert run_lengths(full) == {"size": [2, 2], "counts": [0, 4]}


def test_boxes_are_the_projected_sphere_and_the_run_is_unchanged(tmp_path, world):
    scenario = load_scenario("chase_vision", NEAR)
    coco = Coco("test")
    poses = []

    def make(episode):
        log = DatasetLog(tmp_path, "near", coco, episode)
        original = log.on_tick

        def on_tick(tick):
            if tick.camera is not None:
                goal, _, pose = episode.frame_truth()
                poses.append((goal, pose))
            original(tick)

        log.on_tick = on_tick
        return log

    logged = run_scenario(scenario, world, logs=[make])
    plain = run_scenario(scenario, world)
    for key, column in plain.trajectory.items():  # labelling renders again, and changes nothing
        assert np.array_equal(column, logged.trajectory[key], equal_nan=column.dtype.kind == "f")
    images, annotations = coco.data["images"], coco.data["annotations"]
    assert len(images) == len(poses) == len(logged.frames["t"])
    assert len(annotations) == len(images)  # in the open and tracked: the goal in every frame
    k = Intrinsics.from_config(scenario.camera)
    radius = scenario.goal.radius
    for annotation, (goal, (position, rotation)) in zip(annotations, poses, strict=True):
        left, top, width, height = annotation["bbox"]
        u, v = annotation["centre"]
        assert left <= u <= left + width and top <= v <= top + height  # the centre is inside
        u0, v0, u1, v1 = _sphere_box((goal.x, goal.y, radius), radius, position, rotation, k)
        # the box's pixel edges against the closed-form silhouette's: within 1.5 px (the
        # renderer's sphere is a mesh inside the true one, and its rasteriser has its own
        # rule for a pixel on an edge; measured up to 1.15 px here)
        for edge, expected in ((left, u0), (left + width, u1), (top, v0), (top + height, v1)):
            assert edge == pytest.approx(expected, abs=1.5)
    # the true centre against the mask's centroid (COCO's pixels: a pixel's centre is at
    # +0.5): a ball's image is a disc about its centre, so they agree on average
    offsets = [np.subtract(a["centre"], _centroid(a["segmentation"])) for a in annotations]
    assert np.all(np.abs(np.mean(offsets, axis=0)) <= 0.3), np.mean(offsets, axis=0)
    sky = depth_of(tmp_path, images[0])[0, :]  # the top row: the sky, nothing in view
    assert not sky.any()
    first = cv2.imread(str(tmp_path / images[0]["file_name"]))
    assert first.shape == (240, 320, 3)
    depth = cv2.imread(str(tmp_path / images[0]["depth_file"]), cv2.IMREAD_UNCHANGED)
    assert depth.dtype == np.uint16
    r0 = logged.frames["range_true"][0]  # the ball's nearest point, along the axis, in mm
    u, v = (round(c - 0.5) for c in annotations[0]["centre"])
    assert depth[v, u] == pytest.approx(1000 * (r0 - radius), rel=0.05)


@pytest.mark.filterwarnings("ignore:__array__ implementation:DeprecationWarning")  # pycocotools'
def test_the_command_writes_a_valid_coco_dataset_from_a_suite(tmp_path):
    coco_api = pytest.importorskip("pycocotools.coco", reason="pycocotools is not installed")
    suite = tmp_path / "tiny.yaml"
    suite.write_text(SUITE)
    out = tmp_path / "data"
    done = run_cli("dataset", str(suite), "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert "1 oracle episode left out" in done.stderr
    coco = coco_api.COCO(str(out / "annotations.json"))  # pycocotools' own reading
    assert coco.getCatIds() == [1]
    images = coco.loadImgs(coco.getImgIds())
    assert len(images) == 16  # 1 s at 15 frames/s, ticks 0 … 60
    for image in images:
        assert (out / image["file_name"]).is_file() and (out / image["depth_file"]).is_file()
        for annotation in coco.loadAnns(coco.getAnnIds(imgIds=image["id"])):
            mask = coco.annToMask(annotation)  # the mask, as pycocotools decodes it
            assert mask.sum() == annotation["area"]
            rows, cols = np.nonzero(mask)
            left, top, width, height = annotation["bbox"]
            assert (cols.min(), rows.min()) == (left, top)
            assert (cols.max() + 1 - left, rows.max() + 1 - top) == (width, height)
    bad = run_cli("dataset", "paper/ex1_stationary", "--out", str(tmp_path / "x"))
    assert bad.returncode == 2 and "needs 'vision'" in bad.stderr
    again = run_cli("dataset", str(suite), "--out", str(out))
    assert again.returncode == 2 and "already exists" in again.stderr
    assert json.loads((out / "annotations.json").read_text())["images"]  # untouched
