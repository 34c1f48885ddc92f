"""The camera renders a window of its image with the pixels of the whole image."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pbtrack.resolve import load_scenario
from pbtrack.sensors.camera import Camera, Frame
from pbtrack.world import World
from pbtrack.world.egl import load_egl

WINDOWS = {
    "inside, on the goal": (42, 106, 130, 194),
    "left edge": (50, 150, 0, 90),
    "top right corner": (0, 64, 256, 320),
    "bottom edge, odd size": (203, 240, 17, 68),
    "one pixel": (120, 121, 160, 161),
}


def _camera(world: World, renderer: str) -> Camera:
    scenario = load_scenario(
        "chase_vision", {"camera.renderer": renderer, "goal.x": 4.0, "goal.y": 1.0}
    )
    if renderer == "egl":
        load_egl(world)
    world.build(scenario)
    camera = Camera(world, scenario.camera)
    camera.set_pan(math.atan2(1.0, 4.0))  # the goal near the image's centre
    return camera


def _check_windows(camera: Camera, exact: bool) -> None:
    whole = camera.render()
    assert whole.whole and whole.rgb.shape == (240, 320, 3)
    red = (whole.rgb[:, :, 0] > 150) & (whole.rgb[:, :, 1] < 80)
    goal_pixels = np.count_nonzero(red[42:106, 130:194])
    assert goal_pixels > 100  # the ball is in the first window
    for name, window in WINDOWS.items():
        top, bottom, left, right = window
        part = camera.render(window)
        assert not part.whole and part.window == window
        assert part.rgb.shape == (bottom - top, right - left, 3), name
        if exact:
            assert np.array_equal(part.rgb, whole.rgb[top:bottom, left:right]), name
        else:  # OpenGL (Mesa's llvmpipe here) rounds a few colours the other way
            step = np.abs(part.rgb.astype(int) - whole.rgb[top:bottom, left:right]).max(axis=2)
            assert step.max() <= 1 and np.count_nonzero(step) <= 0.01 * step.size, name
        # depth agrees to the rounding of the depth buffer, whose steps grow as depth²: a few
        # float32 steps for TinyRenderer (0.2 mm at 4 m), about one step of llvmpipe's coarser
        # buffer for OpenGL (measured: 3.1e-4 · depth²)
        reference = whole.depth[top:bottom, left:right]
        step = (1e-5 if exact else 5e-4) * reference**2
        assert np.allclose(part.depth, reference, rtol=0.0, atol=step), name
        rows, cols = np.array([top, bottom - 1]), np.array([left, right - 1])
        assert np.array_equal(part.depth_at(rows, cols), part.depth[[0, -1], [0, -1]])


def test_a_window_has_the_whole_images_pixels_tiny(world):
    _check_windows(_camera(world, "tiny"), exact=True)


def test_a_window_has_the_whole_images_pixels_egl():
    with World() as world:
        try:
            camera = _camera(world, "egl")
        except Exception as exc:  # no EGL on this machine: the CLI test covers the message
            pytest.skip(f"EGL not available: {exc}")
        _check_windows(camera, exact=False)


def test_a_window_at_the_top_left_corner_is_not_the_whole_image():
    def frame(window):
        top, bottom, left, right = window
        pixels = np.zeros((bottom - top, right - left, 3), np.uint8)
        return Frame(pixels, pixels[..., 0].astype(np.float32), None, None, window, (240, 320))

    assert frame((0, 240, 0, 320)).whole
    assert not frame((0, 240, 0, 319)).whole  # the headline run's frame 412
    assert not frame((0, 48, 0, 48)).whole
    assert not frame((10, 240, 0, 320)).whole
