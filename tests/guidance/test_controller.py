import math

import pytest

from pbtrack.config.schema import GuidanceConfig
from pbtrack.guidance.controller import Mode, PNGuidance, clamp


def test_without_a_wanted_c_pn_starts_at_once_with_c_from_the_initial_state():
    guidance = PNGuidance(GuidanceConfig(N=3.0), cruise_speed=1.0)
    guidance.start(0.0, los=math.radians(45), heading=math.radians(10))
    assert guidance.mode is Mode.NAVIGATE
    assert guidance.c == pytest.approx(math.radians(10) - 3 * math.radians(45))  # (23)


def test_a_wanted_c_is_reached_by_turning_in_place_first():
    config = GuidanceConfig(N=3.0, c=math.pi / 4)
    guidance = PNGuidance(config, cruise_speed=1.0)
    los, heading, dt = math.radians(45), 0.0, 1 / 60
    guidance.start(0.0, los, heading)
    assert guidance.mode is Mode.REGULATE
    t = 0.0
    while True:
        command = guidance.step(t, los, 0.0, heading)
        if command.mode is Mode.NAVIGATE:
            break
        assert command.speed == 0.0  # turning in place
        heading += clamp(command.yaw_rate, 2.0) * dt
        t += dt
        assert t < 10.0
    assert command.speed == 1.0
    assert guidance.c_at_pn_start == pytest.approx(math.pi / 4, abs=config.regulation_tolerance)
    assert guidance.pn_start_time == pytest.approx(t)


def test_rate_form_has_no_heading_feedback():
    guidance = PNGuidance(GuidanceConfig(N=4.0, law="pn_rate"), cruise_speed=1.0)
    guidance.start(0.0, 0.2, 0.5)
    assert guidance.step(0.0, 0.2, 0.01, 0.9).yaw_rate == pytest.approx(0.04)  # (21)


def test_clamp():
    assert clamp(3.0, 2.0) == 2.0
    assert clamp(-3.0, 2.0) == -2.0
    assert clamp(0.5, 2.0) == 0.5
