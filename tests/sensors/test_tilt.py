"""The pan-tilt head: the tilt pitches the camera about its optical centre, and the tracker
keeps the goal centred vertically, so that a narrow view sees a far goal."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from pbtrack import Command, Episode
from pbtrack.assets import urdf_path
from pbtrack.errors import ScenarioError
from pbtrack.resolve import load_scenario
from pbtrack.sensors.camera import MOUNT_TILT, Camera
from pbtrack.sim.runner import run_scenario

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them


def test_the_fixed_tilt_is_the_mount_of_the_robot_model():
    text = urdf_path("husky.urdf").read_text()
    joint = re.search(r'<joint name="camera_joint".*?rpy="([^"]+)"', text, re.S)
    assert float(joint.group(1).split()[1]) == MOUNT_TILT


@pytest.mark.parametrize("tilt", [MOUNT_TILT, 0.0, -0.2, 0.6])
def test_the_tilt_is_the_optical_axis_pitch_down(world, tilt):
    scenario = load_scenario("chase_vision", {"goal.x": 20.0, "goal.y": 0.0})
    world.build(scenario)
    camera = Camera(world, scenario.camera)
    camera.set_tilt(tilt)
    _, rotation = camera.pose()
    forward, right = rotation[:, 2], rotation[:, 0]
    assert -math.asin(forward[2]) == pytest.approx(tilt, abs=1e-6)
    assert right[2] == pytest.approx(0.0, abs=1e-6)  # no roll


def _far_goal(hfov, tilt_rate=None, duration=60.0):
    """A goal 30 m away; the tilt head at ``tilt_rate`` (None: the default's, 1 rad/s)."""
    overrides = {"goal.x": 30.0, "goal.y": 0.0, "camera.hfov": hfov, "world.duration": duration}
    if tilt_rate is not None:
        overrides["camera.tilt_rate"] = tilt_rate
    return load_scenario("chase_vision", overrides)


def test_a_narrow_view_never_sees_a_far_goal_without_the_tilt_head(world):
    result = run_scenario(_far_goal("20deg", 0.0, duration=6.0), world)
    assert not np.any(result.frames["detected"])  # above the top of the image


@pytest.mark.parametrize("hfov", ["20deg", "40deg"])
def test_by_default_the_tilt_head_acquires_and_catches_a_goal_30_m_away(world, hfov):
    assert _far_goal(hfov).camera.tilt_rate == 1.0
    result = run_scenario(_far_goal(hfov), world)
    assert result.metrics["captured"]
    assert result.metrics["los_rmse_in_view_deg"] < 0.1
    frames = result.frames
    taken = frames["accepted"].astype(bool)
    assert taken[0]  # seen in the first frame: the head starts pointed at the goal
    height = load_scenario("chase_vision").camera.height
    off_centre = np.abs(frames["v"][taken] - (0.5 * height - 1.0))  # the principal point
    assert np.median(off_centre) < 5.0  # [px]: centred vertically


def test_the_head_keeps_to_its_rate_and_limits_and_a_fixed_head_ignores_tilt(world):
    for rate, wanted, limit in [(1.0, 2.0, 0.8), (1.0, -2.0, -0.35), (0.0, 0.5, MOUNT_TILT)]:
        scenario = load_scenario("chase_vision", {"camera.tilt_rate": rate})
        episode = Episode(scenario, world)
        observation = episode.reset()
        tilts = [observation.tilt]
        for _ in range(120):  # 2 s: long enough to reach either limit at 1 rad/s
            observation = episode.step(Command(0.0, 0.0, observation.pan, tilt=wanted))
            tilts.append(observation.tilt)
        steps = np.abs(np.diff(tilts))
        assert steps.max() <= rate / 60.0 + 1e-12  # the servo's rate
        assert tilts[-1] == pytest.approx(limit)


@pytest.mark.parametrize(
    ("field", "value"), [("tilt", math.nan), ("pan", math.inf), ("speed", "1"), ("yaw_rate", True)]
)
def test_a_command_that_is_not_a_finite_number_is_refused(world, field, value):
    episode = Episode(load_scenario("chase_vision", {"camera.tilt_rate": 1.0}), world)
    observation = episode.reset()
    command = Command(0.0, 0.0, observation.pan, tilt=0.3)
    with pytest.raises(ValueError, match=f"Command.{field} must be a finite number"):
        episode.step(dataclasses.replace(command, **{field: value}))


def test_tilt_limits_must_hold_the_mount():
    with pytest.raises(ScenarioError, match=r"camera\.tilt_limits.*mount"):
        load_scenario("chase_vision", {"camera.tilt_limits": [0.3, 0.8]})
