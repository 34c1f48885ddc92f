"""The detector's short cuts give what their definitions give, bit for bit: the colour mask
against the hue circle, the components found in the mask's box against the whole image's,
each blob's centre against its pixels' mean, and a frame's candidates' nearest depths,
worked out once; and it runs in a forked child."""

import multiprocessing as mp

import cv2
import numpy as np
import pytest

from pbtrack.perception.blob import Blob, HsvThresholds, _closed_around, detect_blobs
from pbtrack.perception.pixels import NearestDepths, in_whole_image, nearest_depth
from pbtrack.sensors.frame import Frame


def _random_image(rng, height, width):
    """Noise with discs of random colours on it: blobs of every hue, cut and touching."""
    image = rng.integers(0, 256, (height, width, 3), dtype=np.uint8)
    for _ in range(int(rng.integers(1, 6))):
        colour = tuple(int(c) for c in rng.integers(0, 256, 3))
        centre = (int(rng.integers(0, width)), int(rng.integers(0, height)))
        cv2.circle(image, centre, int(rng.integers(1, 12)), colour, -1)
    return image


def _hue_circle_mask(image, thresholds):
    """The definition: hue within the tolerance on the hue circle (OpenCV's 0–180), and
    saturation and value at least their minima."""
    hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV).astype(np.int64)
    apart = np.abs(hsv[:, :, 0] - round(thresholds.hue))
    apart = np.minimum(apart, 180 - apart)
    return (
        (apart <= thresholds.hue_tolerance)
        & (hsv[:, :, 1] >= thresholds.min_saturation)
        & (hsv[:, :, 2] >= thresholds.min_value)
    )


@pytest.mark.parametrize("hue", [0.0, 4.0, 90.0, 172.0, 179.0])
@pytest.mark.parametrize("tolerance", [0.5, 10.0, 10.7, 45.0, 89.5, 90.0])
def test_the_colour_mask_is_the_hue_band_on_the_circle(hue, tolerance):
    rng = np.random.default_rng([int(hue), int(10 * tolerance)])
    thresholds = HsvThresholds(hue, tolerance, 100, 50)
    for _ in range(5):
        image = _random_image(rng, 60, 80)
        assert np.array_equal(thresholds.mask(image), _hue_circle_mask(image, thresholds))


@pytest.mark.parametrize("size", [(7, 9), (60, 80), (240, 320)])
def test_components_in_the_masks_box_are_the_whole_images(size):
    # the closing and the labels worked out in the set pixels' box (grown, on even
    # coordinates) give the whole image's: the same components, in the same order, with
    # the same boxes, areas and centres (OpenCV's, moved by the box's corner)
    rng = np.random.default_rng(size)
    height, width = size
    components = 0
    for _ in range(30):
        binary = np.zeros(size, np.uint8)
        top, left = int(rng.integers(0, height)), int(rng.integers(0, width))
        bottom = int(rng.integers(top + 1, height + 1))
        right = int(rng.integers(left + 1, width + 1))
        binary[top:bottom, left:right] = 255 * (rng.random((bottom - top, right - left)) < 0.4)
        if not binary.any():
            continue
        whole = cv2.morphologyEx(binary, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))
        _, _, stats, centroids = cv2.connectedComponentsWithStats(whole, connectivity=8)
        y, x, cut = _closed_around(binary)
        _, _, cut_stats, cut_centroids = cv2.connectedComponentsWithStats(cut, connectivity=8)
        assert len(cut_stats) == len(stats)
        for (cx, cy, w, h, area), (u, v), row, centre in zip(
            cut_stats[1:].tolist(),
            cut_centroids[1:].tolist(),
            stats[1:].tolist(),
            centroids[1:],
            strict=True,
        ):
            components += 1
            assert [cx + x, cy + y, w, h, area] == row
            moved = ((round(u * area) + x * area) / area, (round(v * area) + y * area) / area)
            assert moved == tuple(centre.tolist())
    assert components > 20


def test_each_blob_centre_is_its_pixels_mean_bit_for_bit():
    rng = np.random.default_rng(7)
    thresholds = HsvThresholds(0.0, 25.0, 60, 40)
    blobs = 0
    for _ in range(40):
        image = _random_image(rng, 70, 90)
        depth = rng.uniform(0.5, 20.0, image.shape[:2]).astype(np.float32)
        for blob in detect_blobs(image, thresholds, 1, (30.0, 30.0), 5.0, depth, 40.0):
            blobs += 1
            assert (blob.u, blob.v) == (float(blob.cols.mean()), float(blob.rows.mean()))
            assert blob.area == blob.rows.size
        # in the whole image's coordinates too (a window's blobs moved by its corner)
        found = detect_blobs(image, thresholds)
        for moved in in_whole_image(found, (13, 13 + 70, 101, 101 + 90)):
            assert (moved.u, moved.v) == (float(moved.cols.mean()), float(moved.rows.mean()))
    assert blobs > 40  # the images did have blobs


def _detect_in_a_fork(queue):
    image = np.zeros((49, 49, 3), np.uint8)
    cv2.circle(image, (24, 24), 8, (230, 0, 0), -1)
    queue.put(len(detect_blobs(image, HsvThresholds(0.0, 10.0, 120, 60))))


@pytest.mark.skipif("fork" not in mp.get_all_start_methods(), reason="no fork here")
def test_detection_works_in_a_forked_child_of_a_process_whose_opencv_threads_ran():
    # OpenCV's thread pool does not survive a fork: a child that changes its thread count
    # (cv2.setNumThreads) waits for the parent's workers for ever. Vector envs fork.
    big = (np.random.default_rng(0).random((480, 640)) < 0.5).astype(np.uint8)
    cv2.connectedComponentsWithStats(big, connectivity=8)  # the parent's workers ran
    context = mp.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_detect_in_a_fork, args=(queue,))
    child.start()
    child.join(60)
    if child.is_alive():
        child.kill()
    assert child.exitcode == 0 and queue.get(timeout=5) == 1


def _disc_blob(u, v, radius):
    rows, cols = np.mgrid[0:40, 0:40]
    inside = (rows - v) ** 2 + (cols - u) ** 2 <= radius**2
    r, c = rows[inside], cols[inside]
    x, y = int(c.min()), int(r.min())
    box = (x, y, int(c.max()) - x + 1, int(r.max()) - y + 1)
    return Blob(float(c.mean()), float(r.mean()), int(r.size), box, 1.0, 1.0, r, c)


def test_a_frames_nearest_depths_are_each_blobs_own():
    depth = np.linspace(1.0, 9.0, 1600, dtype=np.float32).reshape(40, 40)
    frame = Frame(np.zeros((40, 40, 3), np.uint8), depth, np.zeros(3), np.eye(3),
                  (0, 40, 0, 40), (40, 40))  # fmt: skip
    near, far = _disc_blob(8.0, 6.0, 4.0), _disc_blob(30.0, 33.0, 5.0)
    base = (0.0, 0.0, 0.0)
    for interior in (True, False):
        memo = NearestDepths(None, interior)
        for blob in (near, far, near, far):
            expected = nearest_depth(blob, frame, None, base, interior)
            assert memo.of(blob, frame, base) == expected
            memo.clear()
    memo = NearestDepths(None, True)
    assert memo.of(near, frame, base) < memo.of(far, frame, base)
