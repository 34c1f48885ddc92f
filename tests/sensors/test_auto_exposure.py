"""Auto-exposure: the gain follows the scene's brightness, so the middle of the image reads
mid-grey in a dark world as in a bright one."""

from __future__ import annotations

import numpy as np
import pytest

from pbtrack.resolve import load_scenario
from pbtrack.sensors.camera import AE_TARGET, Camera
from pbtrack.sensors.imaging import to_linear

DARK = {"ambient": 0.12, "diffuse": 0.12}
BRIGHT = {"ambient": 0.9, "diffuse": 0.6}


def _middle(rgb):
    h, w = rgb.shape[:2]
    return float(np.mean(to_linear(rgb[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4])))


def _frames(world, light, auto, count=12):
    scenario = load_scenario(
        "chase_vision", {"world.lighting": light, "camera.auto_exposure": auto}
    )
    world.build(scenario)
    camera = Camera(world, scenario.camera)
    means, gains = [], []
    for tick in range(count):
        camera.begin_frame(tick)
        gains.append(camera.exposure_gain)
        means.append(_middle(camera.render().rgb))
    camera.gains = gains
    return means, camera


@pytest.mark.parametrize("light", [DARK, BRIGHT])
def test_the_middle_of_the_image_settles_at_mid_grey(world, light):
    fixed, _ = _frames(world, light, False)
    auto, camera = _frames(world, light, True)
    assert auto[0] == fixed[0]  # the first frame is metered, not yet corrected
    assert auto[-1] == pytest.approx(AE_TARGET, rel=0.15)
    assert abs(auto[-1] - AE_TARGET) < abs(fixed[-1] - AE_TARGET)
    steps = np.array(camera.gains[1:]) / np.array(camera.gains[:-1])
    assert np.all((steps <= 2.0 + 1e-12) & (steps >= 0.5 - 1e-12))  # at most ×2 a frame


def test_without_auto_exposure_the_gain_stays(world):
    _, camera = _frames(world, DARK, False)
    assert camera.exposure_gain == 1.0


def test_the_clipped_sky_is_not_metered():
    from pbtrack.sensors.camera import _metered

    image = np.full((40, 40, 3), 100, np.uint8)
    image[:20] = 255  # the sky: clipped in the scene itself
    ground = float(to_linear(np.array([[[100, 100, 100]]], np.uint8))[0, 0, 0])
    assert _metered(image, 2.0) == pytest.approx(2.0 * ground, rel=1e-6)
    assert _metered(np.full((40, 40, 3), 255, np.uint8), 0.5) == pytest.approx(0.5)


def test_with_the_head_tilted_up_at_the_sky_a_dark_ground_still_reads_mid_grey(world):
    scenario = load_scenario("chase_vision", {"world.lighting": DARK})
    assert scenario.camera.auto_exposure  # on by default
    world.build(scenario)
    camera = Camera(world, scenario.camera)
    camera.set_tilt(0.0)  # level: the sky fills the top of the middle
    for tick in range(12):
        camera.begin_frame(tick)
        rgb = camera.render().rgb
    h, w = rgb.shape[:2]
    middle = rgb[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4]
    sky = np.all(middle == 255, axis=2)
    assert 0.2 < sky.mean() < 0.8
    assert float(np.mean(to_linear(middle[~sky]))) == pytest.approx(AE_TARGET, rel=0.2)


@pytest.mark.slow
def test_under_the_default_light_auto_exposure_changes_no_run(world):
    from pbtrack.sim.runner import run_scenario

    runs = [
        run_scenario(
            load_scenario("chase_vision", {"camera.auto_exposure": auto, "world.duration": 8.0}),
            world,
        )
        for auto in (True, False)
    ]
    for key, column in runs[0].trajectory.items():
        assert np.array_equal(column, runs[1].trajectory[key], equal_nan=column.dtype.kind == "f")
