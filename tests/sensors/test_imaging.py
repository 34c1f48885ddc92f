"""The image sensor's noise: measured on flat images and on rendered frames."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pbtrack.config.schema import CameraNoise
from pbtrack.resolve import load_scenario
from pbtrack.sensors.camera import Camera
from pbtrack.sensors.imaging import FrameNoise, jpeg, sensed, to_linear, to_srgb

NOISE = CameraNoise(shot=0.05, read=0.01)


def test_srgb_round_trips_every_level():
    levels = np.arange(256, dtype=np.uint8)
    assert np.array_equal(to_srgb(to_linear(levels)), levels)


@pytest.mark.parametrize("level", [40, 100, 160, 220])
def test_noise_on_a_flat_image_has_the_set_sigma(level):
    """σ(I)² = shot²·I + read², measured in linear intensity over 200 × 200 flat pixels."""
    flat = np.full((200, 200, 3), level, dtype=np.uint8)
    z = np.random.default_rng(0).standard_normal(flat.shape, dtype=np.float32)
    measured = to_linear(sensed(flat, 1.0, NOISE, z)).std()
    intensity = float(to_linear(np.uint8(level)))
    expected = math.sqrt(NOISE.shot**2 * intensity + NOISE.read**2)
    assert measured == pytest.approx(expected, rel=0.10)


def _camera(world, noise, seed=0, quality=None, depth_noise=0.0):
    scenario = load_scenario(
        "chase_vision",
        {
            "goal.x": 4.0,
            "goal.y": 1.0,
            "camera.noise": noise,
            "seed": seed,
            "camera.jpeg_quality": quality,
            "camera.depth_noise": depth_noise,
        },
    )
    world.build(scenario)
    camera = Camera(world, scenario.camera, scenario.seed)
    camera.set_pan(math.atan2(1.0, 4.0))
    return camera


def test_a_rendered_frame_carries_the_set_noise(world):
    clean = _camera(world, None).render().rgb
    camera = _camera(world, NOISE.model_dump())
    camera.begin_frame(0)
    frame = camera.render().rgb
    inside = (clean > 30) & (clean < 230)  # away from either end of the range: no clipping
    assert inside.mean() > 0.3
    lit = to_linear(clean[inside])
    scaled = (to_linear(frame[inside]) - lit) / np.sqrt(NOISE.shot**2 * lit + NOISE.read**2)
    assert scaled.std() == pytest.approx(1.0, rel=0.10)
    assert abs(scaled.mean()) < 0.05


def test_a_frame_has_one_noise_for_its_window_and_its_whole_image(world):
    camera = _camera(world, NOISE.model_dump(), seed=4)
    camera.begin_frame(30)
    whole, window = camera.render(), camera.render((42, 106, 130, 194))
    assert np.array_equal(window.rgb, whole.rgb[42:106, 130:194])
    camera.begin_frame(34)  # the next frame: other noise
    assert not np.array_equal(camera.render().rgb, whole.rgb)
    again = _camera(world, NOISE.model_dump(), seed=4)  # the same seed: the same noise
    again.begin_frame(30)
    assert np.array_equal(again.render().rgb, whole.rgb)


def test_frame_offsets_decorrelate_frames():
    noise = FrameNoise(1, (240, 320))
    noise.begin(0)
    first = noise.normals((0, 240, 0, 320)).copy()
    noise.begin(4)
    second = noise.normals((0, 240, 0, 320))
    assert abs(np.corrcoef(first.ravel(), second.ravel())[0, 1]) < 0.01


@pytest.mark.parametrize("gain", [0.5, 2.0])
def test_gain_scales_the_linear_intensity_and_saturates(gain):
    levels = np.arange(256, dtype=np.uint8).reshape(16, 16, 1).repeat(3, axis=2)
    out = to_linear(sensed(levels, gain, None, None))
    expected = np.minimum(to_linear(levels) * gain, 1.0)
    assert np.abs(out - expected).max() < 0.01  # within 8-bit rounding


def test_jpeg_windows_carry_the_whole_images_pixels(world):
    camera = _camera(world, None, quality=30)
    whole = camera.render()
    assert whole.rgb.shape == (240, 320, 3)
    for window in ((42, 106, 130, 194), (3, 17, 5, 29), (200, 240, 290, 320)):
        top, bottom, left, right = window
        part = camera.render(window)
        assert part.window == window and part.rgb.shape == (bottom - top, right - left, 3)
        assert np.array_equal(part.rgb, whole.rgb[top:bottom, left:right]), window


def test_lower_jpeg_quality_loses_more():
    clean = _camera_image()
    errors = [np.abs(jpeg(clean, q).astype(int) - clean).mean() for q in (95, 50, 10)]
    assert errors[0] < errors[1] < errors[2] and errors[0] < 1.0


def test_depth_noise_grows_with_the_square_of_the_distance(world):
    clean = _camera(world, None).render().depth
    camera = _camera(world, None, depth_noise=0.01)
    camera.begin_frame(0)
    noisy_depth = camera.render().depth
    near = clean < 20.0  # the floor, 1–20 m away
    scaled = (noisy_depth[near] - clean[near]) / (0.01 * clean[near] ** 2)
    assert scaled.std() == pytest.approx(1.0, rel=0.10) and abs(scaled.mean()) < 0.05


def _camera_image():
    from pbtrack.world import World

    with World() as world:
        return _camera(world, None).render().rgb


def test_depth_noise_never_puts_a_surface_behind_the_camera(world):
    camera = _camera(world, None, depth_noise=1.0)
    camera.begin_frame(0)
    depth = camera.render().depth
    near, far = camera.config.near, camera.config.far
    assert depth.min() >= np.float32(near) and depth.max() <= np.float32(far)


def test_the_realistic_preset_fills_the_defects_not_written():
    from pbtrack.config.schema import REALISTIC_CAMERA

    camera = load_scenario("chase_vision", {"camera.preset": "realistic"}).camera
    for key, value in REALISTIC_CAMERA.items():
        got = getattr(camera, key)
        got = got.model_dump() if hasattr(got, "model_dump") else got
        assert (list(got) if isinstance(got, tuple) else got) == value, key
    written = load_scenario(
        "chase_vision", {"camera.preset": "realistic", "camera.latency": 0.0}
    ).camera
    assert written.latency == 0.0 and written.jpeg_quality == 85
    assert load_scenario("chase_vision").camera.noise is None  # ideal by default


def test_a_gain_without_noise_is_a_table_of_the_levels_with_the_same_pixels():
    from pbtrack.sensors.imaging import _LINEAR, sensed, to_srgb

    rng = np.random.default_rng(0)
    image = rng.integers(0, 256, (61, 83, 3), dtype=np.uint8)
    image.reshape(-1)[:256] = np.arange(256)  # every level
    for gain in (1 / 16, 0.3, 0.93, 1.0, 1.7, 3.0, 16.0, 0.3, 1.7):  # (a table made once)
        elementwise = to_srgb(_LINEAR[image] * np.float32(gain))
        assert np.array_equal(sensed(image, gain, None, None), elementwise)


def test_the_depth_buffer_becomes_metres_as_its_formula_gives_them():
    from pbtrack.sensors.imaging import linear_depth

    near, far = 0.05, 60.0
    buffer = np.random.default_rng(1).random((37, 53), dtype=np.float32)
    buffer[0, :3] = (0.0, 1.0, 0.5)
    expected = far * near / (far - (far - near) * buffer)  # float32, as numpy gives it
    depth = linear_depth(buffer.copy(), near, far)
    assert depth.dtype == np.float32
    assert np.array_equal(depth.view(np.uint32), expected.view(np.uint32))  # bit for bit
    assert depth[0, 0] == pytest.approx(near)
    assert depth[0, 1] == pytest.approx(far, rel=1e-4)  # float32's cancellation at far
    # half way through the buffer is not half way in depth: 2·near·far / (far + near)
    assert depth[0, 2] == pytest.approx(2 * near * far / (far + near), rel=1e-6)


def test_the_gain_tables_are_the_metered_and_the_read_levels_bit_for_bit():
    from pbtrack.sensors.imaging import gain_tables, to_linear, to_srgb

    levels = np.arange(256, dtype=np.uint8)
    for gain in (1 / 16, 0.5, 0.9137, 1.0, 2.0, 16.0):
        exposed, read = gain_tables(gain)
        linear = to_linear(levels) * np.float32(gain)
        assert exposed.dtype == np.float32 and read.dtype == np.uint8
        assert np.array_equal(exposed.view(np.uint32), np.minimum(linear, 1.0).view(np.uint32))
        assert np.array_equal(read, to_srgb(linear))
        assert not exposed.flags.writeable and not read.flags.writeable  # shared: cached
