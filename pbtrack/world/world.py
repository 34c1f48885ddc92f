"""One PyBullet world in DIRECT mode, owned by one object; every call names its client."""

from __future__ import annotations

import contextlib
import logging
import math
import tempfile
import warnings
import weakref
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from pbtrack.angles import yaw_from_quaternion
from pbtrack.assets import urdf_path
from pbtrack.closing import Closing
from pbtrack.config.schema import (
    GROUND_COLOR,
    BoxObstacle,
    CylinderObstacle,
    GoalConfig,
    GroundConfig,
    LightingConfig,
    Scenario,
    footprint_radius,
)
from pbtrack.world.bullet import pb, silenced
from pbtrack.world.ground import write_ground_model, write_texture

log = logging.getLogger(__name__)

ROBOT_AXLE_HEIGHT = 0.165
"""Height of base_link (the wheel axles) above the ground [m]: the wheel radius."""
GOAL_MODEL_RADIUS = 0.25
"""Radius of the ball in ``goal_ball.urdf`` [m]; scaled to the scenario's goal radius."""
CLEARANCE_HORIZON = 10.0
"""Obstacles farther than this from the robot are not measured [m]."""
SHADOW_LIGHT_DISTANCE = 10.0
"""How far from the world's origin TinyRenderer puts the light to render its shadow map [m].
The map looks at the origin through the camera's own projection, so shadows fall only near
the origin. Chosen among 2, 10, 30 and 100 m by looking at the frames: at 2 m (TinyRenderer's
own) acne covers the ground, from 30 m on streaks fan out over it."""


_FOLDERS: dict[int, tempfile.TemporaryDirectory[str]] = {}
"""The model folders of this process's builds under way, by client."""


def remove_folders() -> None:
    """Remove the model folders of every build under way in this process, with no PyBullet
    call: for a worker about to end at once (terminated, or its parent gone)."""
    for folder in list(_FOLDERS.values()):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ResourceWarning)
            folder.cleanup()
    _FOLDERS.clear()


def _release(client: int) -> None:
    """What :meth:`World.close` frees, for a world collected unclosed."""
    with contextlib.suppress(pb.error):
        pb.disconnect(physicsClientId=client)


class World(Closing):
    """A PyBullet client with a ground, the robot, the goal and the obstacles of one scenario.

    Build it once per process and call :meth:`build` for each episode: PyBullet does not free
    shapes on reset, so a world per episode would leak. Use it as a context manager, or call
    :meth:`close`.
    """

    def __init__(self) -> None:
        self.client = pb.connect(pb.DIRECT)
        if self.client < 0:
            raise RuntimeError("could not start a PyBullet DIRECT client")
        self._folder: Path | None = None  # the model files of the build under way
        # a world never closed (an environment left to the garbage collector) still lets
        # its client go, without a warning
        self._release = weakref.finalize(self, _release, self.client)
        self._model_templates: dict[str, ET.ElementTree] = {}
        self.robot_id = -1
        self.goal_id = -1
        self.ground_id = -1
        self.obstacle_ids: list[int] = []
        self.decoy_ids: list[int] = []
        self.solid_ids: list[int] = []
        """The bodies the robot can hit: the obstacles, then the decoys (their indices in
        :meth:`obstacles_in_contact` and :meth:`clearance`); set by each build."""
        self.light_arguments: dict[str, object] = {}
        """The build's lighting, as ``getCameraImage``'s keyword arguments."""
        self.shadows = False
        """Whether the build's lighting casts shadows."""
        self._lit = False  # some build of this client had lighting
        self.joints: dict[str, int] = {}
        self.links: dict[str, int] = {}
        self._goal_z = GOAL_MODEL_RADIUS
        self.memo: dict[tuple[object, ...], object] = {}
        """Results worth keeping across episodes of this world (e.g. identified parameters)."""
        self._com_offset: tuple[float, ...] = (0.0, 0.0, 0.0)
        self._quat_cache: tuple[float, tuple[float, float, float, float]] = (
            math.nan,
            (0.0, 0.0, 0.0, 1.0),
        )

    # -- lifetime ------------------------------------------------------------------------
    def close(self) -> None:
        if self.client >= 0:
            self._release.detach()
            with silenced() if self.memo.get("egl") else contextlib.nullcontext():
                pb.disconnect(physicsClientId=self.client)
            self.client = -1

    @contextlib.contextmanager
    def _model_folder(self) -> Iterator[Path]:
        """A folder for the model files a build writes (sized obstacles, a textured
        ground), removed once PyBullet has read them: nothing is left on disk between
        builds, so a process killed while it runs leaves none behind."""
        folder = tempfile.TemporaryDirectory(prefix="pbtrack-models-")
        _FOLDERS[self.client] = folder
        self._folder = Path(folder.name)
        try:
            yield self._folder
        finally:
            self._folder = None
            _FOLDERS.pop(self.client, None)
            folder.cleanup()

    # -- building ------------------------------------------------------------------------
    def build(
        self,
        scenario: Scenario,
        physics_hz: int | None = None,
        obstacles: Sequence[CylinderObstacle | BoxObstacle] | None = None,
        decoys: Sequence[tuple[float, tuple[float, float, float]]] = (),
    ) -> None:
        """Reset the simulation and load the scenario's bodies at their start poses.

        ``obstacles`` replaces the scenario's list (a drawn obstacle field included);
        ``decoys``: a ball of each (radius [m], RGB), solid, placed by
        :meth:`set_decoy_positions`.
        """
        with self._model_folder():
            self._build(scenario, physics_hz, obstacles, decoys)

    def _build(
        self,
        scenario: Scenario,
        physics_hz: int | None,
        obstacles: Sequence[CylinderObstacle | BoxObstacle] | None,
        decoys: Sequence[tuple[float, tuple[float, float, float]]],
    ) -> None:
        cid = self.client
        pb.resetSimulation(physicsClientId=cid)
        # Obstacle models are rewritten under the same names at every build (see
        # _sized_model), so PyBullet must read them again rather than from its file cache.
        pb.setPhysicsEngineParameter(enableFileCaching=0, physicsClientId=cid)
        pb.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        pb.setTimeStep(1.0 / (physics_hz or scenario.world.physics_hz), physicsClientId=cid)
        self.ground_id = self._load_ground(scenario.world.ground)
        self._set_lighting(scenario.world.lighting)
        robot = scenario.robot
        yaw0 = 0.0 if robot.yaw == "aligned" else robot.yaw
        self.robot_id = pb.loadURDF(
            str(urdf_path("husky.urdf")),
            basePosition=(robot.x, robot.y, ROBOT_AXLE_HEIGHT),
            baseOrientation=pb.getQuaternionFromEuler((0.0, 0.0, yaw0)),
            flags=pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_IMPLICIT_CYLINDER,
            physicsClientId=cid,
        )
        # PyBullet's base pose is that of the base's centre of mass, not of base_link
        self._com_offset = tuple(pb.getDynamicsInfo(self.robot_id, -1, physicsClientId=cid)[3])
        self.joints, self.links = {}, {"base_link": -1}
        for index in range(pb.getNumJoints(self.robot_id, physicsClientId=cid)):
            info = pb.getJointInfo(self.robot_id, index, physicsClientId=cid)
            self.joints[info[1].decode()] = index
            self.links[info[12].decode()] = index
        self._load_goal(scenario.goal)
        obstacles = scenario.obstacles if obstacles is None else obstacles
        self.obstacle_ids = [self._load_obstacle(k, o) for k, o in enumerate(obstacles)]
        # for culling clearance queries: each obstacle's footprint circle, the robot's reach
        self._obstacle_circles = np.array(
            [(o.x, o.y, footprint_radius(o)) for o in obstacles]
        ).reshape(-1, 3)
        self._robot_reach = self._reach()
        self.decoy_ids = [self._load_ball(radius, color) for radius, color in decoys]
        self._decoy_z = [radius for radius, _ in decoys]
        self.solid_ids = self.obstacle_ids + self.decoy_ids

    def _load_goal(self, goal: GoalConfig) -> None:
        """The goal's ball at its start: a target, not a solid (the robot passes through
        it; rays still see it)."""
        cid = self.client
        self._goal_z = goal.radius
        self.goal_id = pb.loadURDF(
            str(urdf_path("goal_ball.urdf")),
            basePosition=(goal.x, goal.y, goal.radius),
            globalScaling=goal.radius / GOAL_MODEL_RADIUS,
            useFixedBase=True,
            physicsClientId=cid,
        )
        pb.changeVisualShape(self.goal_id, -1, rgbaColor=(*goal.color, 1.0), physicsClientId=cid)
        for link in self.links.values():
            pb.setCollisionFilterPair(
                self.robot_id, self.goal_id, link, -1, enableCollision=0, physicsClientId=cid
            )

    def _load_ball(self, radius: float, color: tuple[float, float, float]) -> int:
        """A solid ball of ``radius`` [m] and ``color`` (a decoy), below the ground until it
        is placed."""
        body = pb.loadURDF(
            str(urdf_path("goal_ball.urdf")),
            basePosition=(0.0, 0.0, -10.0 - radius),
            globalScaling=radius / GOAL_MODEL_RADIUS,
            useFixedBase=True,
            physicsClientId=self.client,
        )
        pb.changeVisualShape(body, -1, rgbaColor=(*color, 1.0), physicsClientId=self.client)
        return body

    def _reach(self) -> float:
        """The radius of a sphere about the base that holds the robot's geometry however it
        tilts [m]."""
        cid = self.client
        base = np.array(pb.getBasePositionAndOrientation(self.robot_id, physicsClientId=cid)[0])
        reach = 0.0
        for link in self.links.values():
            low, high = (np.array(c) for c in pb.getAABB(self.robot_id, link, physicsClientId=cid))
            farthest = np.maximum(np.abs(low - base), np.abs(high - base))
            reach = max(reach, float(np.linalg.norm(farthest)))
        return reach

    def _load_ground(self, ground: GroundConfig) -> int:
        """The ground: ``urdf/plane.urdf`` as it is, or recoloured, or (with a texture) a
        mesh of the same size whose UVs repeat the texture (see :mod:`pbtrack.world.ground`)."""
        cid = self.client
        if ground.texture == "none":
            body = pb.loadURDF(str(urdf_path("plane.urdf")), useFixedBase=True, physicsClientId=cid)
            if ground.color != GROUND_COLOR:
                pb.changeVisualShape(body, -1, rgbaColor=(*ground.color, 1.0), physicsClientId=cid)
            return body
        folder = self._folder
        assert folder is not None  # in a build
        model = write_ground_model(folder, ground.texture, ground.scale)
        body = pb.loadURDF(str(model), useFixedBase=True, physicsClientId=cid)
        # written and loaded at each build (a reset frees PyBullet's textures)
        texture = write_texture(folder / f"texture_{ground.texture}.png", ground.texture)
        texture_id = pb.loadTexture(str(texture), physicsClientId=cid)
        pb.changeVisualShape(
            body,
            -1,
            textureUniqueId=texture_id,
            rgbaColor=(*ground.color, 1.0),
            physicsClientId=cid,
        )
        return body

    def _set_lighting(self, lighting: LightingConfig | None) -> None:
        """What the camera passes to ``getCameraImage`` for this build's light.

        A client keeps the last light it was given (through resets too): once a build has
        lighting, a later one without it passes TinyRenderer's own values (tested: the same
        pixels as passing nothing to a fresh client).
        """
        self.shadows = lighting is not None and lighting.shadows
        if lighting is None and not self._lit:
            self.light_arguments = {}
            return
        self._lit = True
        lighting = lighting or LightingConfig()
        self.light_arguments = {
            "lightDirection": lighting.direction,
            "lightColor": lighting.color,
            "lightAmbientCoeff": lighting.ambient,
            "lightDiffuseCoeff": lighting.diffuse,
            "lightSpecularCoeff": lighting.specular,
            "lightDistance": SHADOW_LIGHT_DISTANCE,
        }

    def _load_obstacle(self, slot: int, obstacle: CylinderObstacle | BoxObstacle) -> int:
        if isinstance(obstacle, CylinderObstacle):
            path = self._sized_model(
                slot,
                "cylinder.urdf",
                {"radius": f"{obstacle.radius:.6g}", "length": f"{obstacle.height:.6g}"},
                "cylinder",
            )
            height, yaw = obstacle.height, 0.0
        else:
            path = self._sized_model(
                slot, "box.urdf", {"size": " ".join(f"{s:.6g}" for s in obstacle.size)}, "box"
            )
            height, yaw = obstacle.size[2], obstacle.yaw
        body = pb.loadURDF(
            str(path),
            basePosition=(obstacle.x, obstacle.y, height / 2.0),
            baseOrientation=pb.getQuaternionFromEuler((0.0, 0.0, yaw)),
            useFixedBase=True,
            flags=pb.URDF_USE_IMPLICIT_CYLINDER,
            physicsClientId=self.client,
        )
        pb.changeVisualShape(
            body, -1, rgbaColor=(*obstacle.color, 1.0), physicsClientId=self.client
        )
        return body

    def _sized_model(self, slot: int, name: str, attributes: dict[str, str], tag: str) -> Path:
        """The bundled obstacle model ``name`` with its geometry resized, written as the
        model of obstacle ``slot`` of this build.

        One file per slot, rewritten at each build: a file per size, as random fields draw
        them, made this process's memory grow without bound (pathlib's interned names and
        PyBullet's file cache; measured: 18 MB over 1000 episodes, flat now).
        """
        tree = self._model_templates.get(name)
        if tree is None:
            tree = self._model_templates[name] = ET.parse(urdf_path(f"obstacles/{name}"))
        for element in tree.iter(tag):
            element.attrib.update(attributes)
        assert self._folder is not None  # in a build
        path = self._folder / f"obstacle_{slot}.urdf"
        tree.write(path)
        return path

    # -- moving bodies (kinematic) -------------------------------------------------------
    def _yaw_quaternion(self, yaw: float) -> tuple[float, float, float, float]:
        if yaw != self._quat_cache[0]:
            half = 0.5 * yaw
            self._quat_cache = (yaw, (0.0, 0.0, math.sin(half), math.cos(half)))
        return self._quat_cache[1]

    def set_robot_pose(self, x: float, y: float, yaw: float) -> None:
        """Place the robot's base_link at (x, y) [m] with heading ``yaw`` [rad], wheels on the
        ground."""
        quaternion = self._yaw_quaternion(yaw)
        pb.resetBasePositionAndOrientation(
            self.robot_id,
            _moved((x, y, ROBOT_AXLE_HEIGHT), quaternion, self._com_offset, 1.0),
            quaternion,
            physicsClientId=self.client,
        )

    def set_base_pose(self, position: Sequence[float], orientation: Sequence[float]) -> None:
        """Put base_link at ``position`` [m] with ``orientation`` (quaternion): the pose that
        :meth:`base_pose` gives."""
        pb.resetBasePositionAndOrientation(
            self.robot_id,
            _moved(position, orientation, self._com_offset, 1.0),
            orientation,
            physicsClientId=self.client,
        )

    def set_goal_position(self, x: float, y: float) -> None:
        """Place the goal ball's centre above (x, y) [m]."""
        pb.resetBasePositionAndOrientation(
            self.goal_id, (x, y, self._goal_z), (0.0, 0.0, 0.0, 1.0), physicsClientId=self.client
        )

    def set_decoy_positions(self, positions: Sequence[tuple[float, float]]) -> None:
        """Place each decoy ball's centre above its (x, y) [m]."""
        for body, z, (x, y) in zip(self.decoy_ids, self._decoy_z, positions, strict=True):
            pb.resetBasePositionAndOrientation(
                body, (x, y, z), (0.0, 0.0, 0.0, 1.0), physicsClientId=self.client
            )

    # -- queries -------------------------------------------------------------------------
    def base_pose(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """base_link's position [m] and orientation (quaternion) in the world.

        PyBullet holds the pose of the base's centre of mass (the URDF's inertial origin,
        6 cm above base_link); this and :meth:`set_base_pose` are where the offset is
        applied, both ways.
        """
        position, orientation = pb.getBasePositionAndOrientation(
            self.robot_id, physicsClientId=self.client
        )
        return _moved(position, orientation, self._com_offset, -1.0), tuple(orientation)

    def robot_pose(self) -> tuple[float, float, float]:
        """base_link's position (x, y) [m] and yaw [rad, wrapped]."""
        position, orientation = pb.getBasePositionAndOrientation(
            self.robot_id, physicsClientId=self.client
        )
        x, y, _ = _moved(position, orientation, self._com_offset, -1.0)
        return x, y, yaw_from_quaternion(*orientation)

    def robot_velocity(self) -> tuple[float, float]:
        """The robot's forward speed [m/s] (along its heading) and yaw rate [rad/s]."""
        (vx, vy, _), (_, _, wz) = pb.getBaseVelocity(self.robot_id, physicsClientId=self.client)
        _, (qx, qy, qz, qw) = pb.getBasePositionAndOrientation(
            self.robot_id, physicsClientId=self.client
        )
        yaw = yaw_from_quaternion(qx, qy, qz, qw)
        return vx * math.cos(yaw) + vy * math.sin(yaw), wz

    def obstacles_in_contact(self) -> set[int]:
        """Indices (into :attr:`solid_ids`: the obstacles, then the decoys) of the bodies
        touching the robot now.

        PyBullet also reports contact points a little apart (within its contact threshold,
        for the solver's sake); only those at zero distance or less are touching.
        """
        touching = {
            p[2]
            for p in pb.getContactPoints(bodyA=self.robot_id, physicsClientId=self.client)
            if p[8] <= 0.0
        }
        return {i for i, body in enumerate(self.solid_ids) if body in touching}

    def clearance(self) -> tuple[float, set[int]]:
        """Distance from the robot's geometry to the nearest obstacle's or decoy's surface
        [m], negative inside (``inf`` when none is within :data:`CLEARANCE_HORIZON`), and
        the indices (into :attr:`solid_ids`) of those at zero distance or less.

        PyBullet is asked only about obstacles that could be the nearest or touching: in
        order of a lower bound (centre distance less the obstacle's footprint radius and the
        robot's reach), until the bound passes the nearest distance found.
        """
        nearest, touching = self._decoy_clearance()
        if not self.obstacle_ids:
            return nearest, touching
        x, y = pb.getBasePositionAndOrientation(self.robot_id, physicsClientId=self.client)[0][:2]
        circles = self._obstacle_circles
        bounds = np.hypot(circles[:, 0] - x, circles[:, 1] - y) - circles[:, 2] - self._robot_reach
        for index in np.argsort(bounds, kind="stable"):
            if bounds[index] > max(nearest, 0.0) or bounds[index] > CLEARANCE_HORIZON:
                break
            points = pb.getClosestPoints(
                self.robot_id,
                self.obstacle_ids[index],
                CLEARANCE_HORIZON,
                physicsClientId=self.client,
            )
            distance = min((p[8] for p in points), default=math.inf)
            nearest = min(nearest, distance)
            if distance <= 0.0:
                touching.add(int(index))
        return nearest, touching

    def _decoy_clearance(self) -> tuple[float, set[int]]:
        """The nearest decoy's distance [m] and the indices of those touching."""
        nearest, touching = math.inf, set()
        for k, body in enumerate(self.decoy_ids):
            points = pb.getClosestPoints(
                self.robot_id, body, CLEARANCE_HORIZON, physicsClientId=self.client
            )
            distance = min((p[8] for p in points), default=math.inf)
            nearest = min(nearest, distance)
            if distance <= 0.0:
                touching.add(len(self.obstacle_ids) + k)
        return nearest, touching


def _moved(
    position: Sequence[float],
    orientation: Sequence[float],
    offset: Sequence[float],
    sign: float,
) -> tuple[float, ...]:
    """``position`` [m] moved by ``sign`` times ``offset``, a vector in the frame of
    ``orientation`` (quaternion x, y, z, w)."""
    qx, qy, qz, qw = orientation
    ox, oy, oz = offset
    x, y, z = position
    if qx == 0.0 and qy == 0.0 and ox == 0.0 and oy == 0.0:  # upright: a vertical offset stays
        return (x, y, z + sign * oz)
    # the quaternion's rotation applied to the offset: o + 2w(q × o) + 2 q × (q × o)
    tx, ty, tz = 2.0 * (qy * oz - qz * oy), 2.0 * (qz * ox - qx * oz), 2.0 * (qx * oy - qy * ox)
    rx = ox + qw * tx + (qy * tz - qz * ty)
    ry = oy + qw * ty + (qz * tx - qx * tz)
    rz = oz + qw * tz + (qx * ty - qy * tx)
    return (x + sign * rx, y + sign * ry, z + sign * rz)
