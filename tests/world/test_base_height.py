"""The robot stands on its wheels: base_link at the axle height, the camera where the URDF
puts it, in kinematic and dynamic runs, and as the robot believes it under odometry noise."""

from __future__ import annotations

import pybullet as pb
import pytest

from pbtrack.env.episode import Episode
from pbtrack.env.types import Command
from pbtrack.resolve import load_scenario
from pbtrack.world.world import ROBOT_AXLE_HEIGHT

CAMERA_HEIGHT = 0.68
"""The optical centre's height in urdf/husky.urdf [m]: the axles at 0.165, the mast's top at
0.35 + 0.30, the camera 0.03 above the pan link."""


@pytest.mark.parametrize("actuation", ["kinematic", "dynamic"])
def test_the_camera_is_at_the_urdfs_height(world, actuation):
    overrides = {
        "robot.actuation": actuation,
        "world.duration": 1.0,
        "robot.odometry_noise": {"speed": 0.02, "yaw_rate": 0.001},
    }
    scenario = load_scenario("chase_vision", overrides)
    episode = Episode(scenario, world)
    episode.reset()
    camera = episode.camera
    heights, believed = [], []
    while not episode.done:
        episode.step(Command(0.5, 0.1, 0.0))
        link = pb.getLinkState(
            world.robot_id, world.links["camera_link"], physicsClientId=world.client
        )
        heights.append(link[4][2])
        believed.append(camera.believed_pose()[0][2])
        assert world.base_pose()[0][2] == pytest.approx(ROBOT_AXLE_HEIGHT, abs=0.005)
    assert heights and min(heights) == pytest.approx(CAMERA_HEIGHT, abs=0.005)
    assert max(heights) == pytest.approx(CAMERA_HEIGHT, abs=0.005)
    assert believed == pytest.approx([CAMERA_HEIGHT] * len(believed), abs=0.005)
