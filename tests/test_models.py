"""Every bundled model loads, and its links and joints are named and sized as documented."""

import pybullet as pb
import pytest

from pbtrack.assets import urdf_dir, urdf_path
from pbtrack.config.load import validate_scenario

ALL_MODELS = sorted(p.relative_to(urdf_dir()).as_posix() for p in urdf_dir().rglob("*.urdf"))


@pytest.fixture
def client():
    cid = pb.connect(pb.DIRECT)
    yield cid
    pb.disconnect(physicsClientId=cid)


def test_the_bundle_has_the_models():
    assert set(ALL_MODELS) >= {
        "husky.urdf",
        "goal_ball.urdf",
        "plane.urdf",
        "obstacles/cylinder.urdf",
        "obstacles/box.urdf",
    }


@pytest.mark.parametrize("name", ALL_MODELS)
def test_model_loads_with_every_link_and_joint_named(client, name):
    body = pb.loadURDF(str(urdf_path(name)), physicsClientId=client)
    assert body >= 0
    assert pb.getBodyInfo(body, physicsClientId=client)[0].decode()  # base link name
    for j in range(pb.getNumJoints(body, physicsClientId=client)):
        info = pb.getJointInfo(body, j, physicsClientId=client)
        assert info[1].decode() and info[12].decode()


def test_husky_has_huskys_dimensions(client):
    body = pb.loadURDF(
        str(urdf_path("husky.urdf")),
        flags=pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_IMPLICIT_CYLINDER,
        physicsClientId=client,
    )
    joints = {
        pb.getJointInfo(body, j, physicsClientId=client)[1].decode(): j
        for j in range(pb.getNumJoints(body, physicsClientId=client))
    }
    wheels = [n for n in joints if n.endswith("wheel_joint")]
    assert len(wheels) == 4
    for name in wheels:
        assert pb.getJointInfo(body, joints[name], physicsClientId=client)[2] == pb.JOINT_REVOLUTE
    # track 0.555 m, wheelbase 0.512 m
    fl = pb.getJointInfo(body, joints["front_left_wheel_joint"], physicsClientId=client)[14]
    fr = pb.getJointInfo(body, joints["front_right_wheel_joint"], physicsClientId=client)[14]
    rl = pb.getJointInfo(body, joints["rear_left_wheel_joint"], physicsClientId=client)[14]
    assert fl[1] - fr[1] == pytest.approx(0.555)
    assert fl[0] - rl[0] == pytest.approx(0.512)
    # wheel radius 0.165 m and the 0.99 x 0.67 m footprint, from the collision shapes
    wheel_shape = pb.getCollisionShapeData(
        body, joints["front_left_wheel_joint"], physicsClientId=client
    )[0]
    assert wheel_shape[2] == pb.GEOM_CYLINDER and wheel_shape[3][1] == pytest.approx(0.165)
    lo, hi = pb.getAABB(body, -1, physicsClientId=client)
    assert hi[0] - lo[0] == pytest.approx(0.99, abs=0.01)
    aabb = [pb.getAABB(body, j, physicsClientId=client) for j in [-1, *joints.values()]]
    width = max(a[1][1] for a in aabb) - min(a[0][1] for a in aabb)
    assert width == pytest.approx(0.67, abs=0.02)
    mass = sum(
        pb.getDynamicsInfo(body, j, physicsClientId=client)[0] for j in [-1, *joints.values()]
    )
    assert mass == pytest.approx(50.0, abs=2.0)
    assert {"camera_pan_joint", "camera_joint", "lidar_joint", "mast_joint"} <= set(joints)
    pan = pb.getJointInfo(body, joints["camera_pan_joint"], physicsClientId=client)
    assert pan[2] == pb.JOINT_REVOLUTE and pan[13] == pytest.approx((0.0, 0.0, 1.0))
    assert pan[8] > pan[9]  # no limits: a continuous joint


def test_obstacle_models_take_each_builds_sizes(world):
    # The obstacle models are rewritten under the same file names at every build: a cached
    # file would give the first build's sizes to every later one.
    for radius, box in ((0.3, (0.4, 1.0, 0.8)), (0.7, (1.6, 0.2, 1.2)), (0.3, (0.4, 1.0, 0.8))):
        scenario = validate_scenario(
            {
                "obstacles": [
                    {"type": "cylinder", "x": 5.0, "y": 0.0, "radius": radius, "height": 1.5},
                    {"type": "box", "x": -5.0, "y": 0.0, "size": list(box)},
                ],
                "goal": {"x": 0.0, "y": 10.0},
            },
            "test",
        )
        world.build(scenario)
        cylinder, block = (
            pb.getAABB(body, -1, physicsClientId=world.client) for body in world.obstacle_ids
        )
        assert cylinder[1][0] - cylinder[0][0] == pytest.approx(2 * radius, abs=0.01)
        assert cylinder[1][2] - cylinder[0][2] == pytest.approx(1.5, abs=0.01)
        for axis in range(3):
            assert block[1][axis] - block[0][axis] == pytest.approx(box[axis], abs=0.01)


def test_the_footprint_is_the_models(world):
    """pbtrack.footprint holds the robot's size once; the model as PyBullet builds it agrees."""
    import numpy as np

    from pbtrack import footprint
    from pbtrack.resolve import load_scenario
    from pbtrack.world.bullet import pb

    world.build(load_scenario("paper/ex1_stationary"))
    world.set_robot_pose(0.0, 0.0, 0.0)
    lows, highs = [], []
    for link in range(-1, pb.getNumJoints(world.robot_id, physicsClientId=world.client)):
        low, high = pb.getAABB(world.robot_id, link, physicsClientId=world.client)
        lows.append(low)
        highs.append(high)
    size = np.max(highs, axis=0) - np.min(lows, axis=0)
    assert size[0] == pytest.approx(footprint.LENGTH, abs=0.01)
    assert size[1] == pytest.approx(footprint.WIDTH, abs=0.01)
