"""The scenario schema. SI units throughout: metres, seconds, radians.

The sections live in modules of their own (``config/world.py``, ``robot.py``, ``goal.py``,
``guidance.py``, ``camera.py``, ``perception.py``, ``obstacles.py``, on the building blocks
of ``primitives.py``); this module holds the whole :class:`Scenario` and names them all.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import (
    Field,
    field_validator,
    model_validator,
)

from pbtrack.config.camera import MOUNT_TILT, REALISTIC_CAMERA, CameraConfig, CameraNoise
from pbtrack.config.draws import Draws
from pbtrack.config.goal import (
    MOTION_TYPES,
    PLUGIN_TAG,
    CircleMotion,
    GoalConfig,
    LineMotion,
    Motion,
    RandomMotion,
    StationaryMotion,
    UserMotion,
    WaypointsMotion,
    WeaveMotion,
)
from pbtrack.config.guidance import LAWS, PURSUIT_LAWS, AvoidanceConfig, GuidanceConfig
from pbtrack.config.obstacles import (
    BoxObstacle,
    CylinderObstacle,
    Obstacle,
    ObstacleFieldConfig,
    footprint_radius,
    inside_footprint,
)
from pbtrack.config.perception import LidarConfig, PerceptionConfig
from pbtrack.config.primitives import (
    MAX_COORDINATE,
    MAX_SPEED,
    NAME_LENGTH,
    NAME_PATTERN,
    TEXT_LENGTH,
    KeyedError,
    Section,
)
from pbtrack.config.robot import OdometryNoise, RobotConfig
from pbtrack.config.world import (
    GROUND_COLOR,
    DecoysConfig,
    DistractorsConfig,
    GroundConfig,
    LightingConfig,
    WorldConfig,
)


class Variant(Section):
    label: Annotated[
        str, Field(min_length=1, max_length=NAME_LENGTH, pattern=r"^[^\x00-\x1f\x7f]*$")
    ]
    """Names the run in reports and its folder (labels differ within an experiment)."""
    set: dict[str, object]
    """Overrides by dotted key, as with ``--set``; checked against the scenario when it is
    loaded."""


class ExperimentConfig(Section):
    title: Annotated[str, Field(max_length=TEXT_LENGTH)]
    """The experiment's heading in ``paper.md``."""
    variants: Annotated[list[Variant], Field(min_length=1, max_length=200)]
    """The runs of the experiment; ``pbtrack paper`` runs each on top of this scenario."""

    @field_validator("variants")
    @classmethod
    def _labels_differ(cls, variants: list[Variant]) -> list[Variant]:
        labels = [variant.label for variant in variants]
        repeated = sorted({label for label in labels if labels.count(label) > 1})
        if repeated:
            raise ValueError(f"labels must differ (repeated: {repeated})")
        return variants


class Scenario(Section):
    @property
    def draws_obstacles(self) -> bool:
        """Some of its obstacles are drawn from the seed: a random field, distractors."""
        return self.obstacle_field is not None or self.world.distractors is not None

    @property
    def has_obstacles(self) -> bool:
        """Its episodes hold obstacles: listed ones, drawn ones, or decoys."""
        return bool(self.obstacles) or self.draws_obstacles or self.world.decoys is not None

    @model_validator(mode="after")
    def _sections_agree(self) -> Scenario:
        """What one section asks of another: the sensors' rates divide the control rate,
        the render window has its detection window, the clipping planes are in order, the
        smallest blob fits the image, and neither start is inside an obstacle."""
        if self.world.control_hz % self.lidar.rate_hz:
            raise KeyedError(
                "lidar.rate_hz",
                f"must divide world.control_hz ({self.world.control_hz}) "
                f"(got {self.lidar.rate_hz})",
            )
        if self.world.control_hz % self.camera.rate_hz:
            raise KeyedError(
                "camera.rate_hz",
                f"must divide world.control_hz ({self.world.control_hz}) "
                f"(got {self.camera.rate_hz})",
            )
        if self.camera.render_window and not self.perception.detection_window:
            raise KeyedError("camera.render_window", "needs perception.detection_window: true")
        if self.camera.near >= self.camera.far:
            raise KeyedError(
                "camera.near",
                f"must be less than camera.far ({self.camera.far}) (got {self.camera.near})",
            )
        pixels = self.camera.width * self.camera.height
        if self.perception.min_area > pixels:
            raise KeyedError(
                "perception.min_area",
                f"must be ≤ the image's {pixels} pixels (camera.width × camera.height) "
                f"(got {self.perception.min_area})",
            )
        self._starts_clear()
        return self

    def _starts_clear(self) -> None:
        """Neither the robot nor the goal may start inside a fixed obstacle."""
        starts = {"robot": (self.robot.x, self.robot.y), "goal": (self.goal.x, self.goal.y)}
        for index, obstacle in enumerate(self.obstacles):
            for who, (x, y) in starts.items():
                if inside_footprint(obstacle, x, y):
                    raise KeyedError(
                        f"obstacles.{index}",
                        f"contains the {who}'s start ({x}, {y}); move one of them",
                    )

    name: Annotated[str, Field(max_length=NAME_LENGTH, pattern=NAME_PATTERN)] = ""
    """Names the run and its default output folder: letters, digits, ``_ . + / -`` and
    spaces, at most 100 characters."""
    description: Annotated[str, Field(max_length=TEXT_LENGTH)] = ""
    """One line (or a paragraph) on what the scenario shows; `pbtrack scenarios` lists it."""
    seed: Annotated[int, Field(strict=True, ge=0, lt=2**63)] = 0
    """Seeds every random draw of the run (goal manoeuvres, obstacle field, noise)."""
    world: WorldConfig = WorldConfig()
    robot: RobotConfig = RobotConfig()
    goal: GoalConfig = GoalConfig()
    guidance: GuidanceConfig = GuidanceConfig()
    perception: PerceptionConfig = PerceptionConfig()
    camera: CameraConfig = CameraConfig()
    obstacles: Annotated[list[Obstacle], Field(max_length=1000)] = []
    """Fixed obstacles; ``type`` picks ``cylinder`` or ``box``."""
    obstacle_field: ObstacleFieldConfig | None = None
    """A random field of obstacles drawn from the seed, added to ``obstacles``."""
    lidar: LidarConfig = LidarConfig()
    avoidance: AvoidanceConfig = AvoidanceConfig()
    experiment: ExperimentConfig | None = None
    """Variants of this scenario that ``pbtrack paper`` runs (and suites may use as levels)."""
    per_seed: Annotated[Draws, Field(max_length=100)] = {}
    """The start's keys drawn afresh from each seed where a varied start is asked for (the
    Gymnasium environment's resets, ``pbtrack run --vary-start``), as in a suite:
    ``{robot.yaw: {uniform: [-0.5, 0.5]}, goal.x: {choice: [11, 17]}}``. Empty: the robot's
    heading and the goal's ± 0.5 rad, the goal's x and y ± 2 m, about the scenario's own."""


__all__ = [
    "GROUND_COLOR",
    "LAWS",
    "MAX_COORDINATE",
    "MAX_SPEED",
    "MOTION_TYPES",
    "MOUNT_TILT",
    "NAME_LENGTH",
    "PLUGIN_TAG",
    "PURSUIT_LAWS",
    "REALISTIC_CAMERA",
    "AvoidanceConfig",
    "BoxObstacle",
    "CameraConfig",
    "CameraNoise",
    "CircleMotion",
    "CylinderObstacle",
    "DecoysConfig",
    "DistractorsConfig",
    "ExperimentConfig",
    "GoalConfig",
    "GroundConfig",
    "GuidanceConfig",
    "KeyedError",
    "LidarConfig",
    "LightingConfig",
    "LineMotion",
    "Motion",
    "Obstacle",
    "ObstacleFieldConfig",
    "OdometryNoise",
    "PerceptionConfig",
    "RandomMotion",
    "RobotConfig",
    "Scenario",
    "Section",
    "StationaryMotion",
    "UserMotion",
    "Variant",
    "WaypointsMotion",
    "WeaveMotion",
    "WorldConfig",
    "footprint_radius",
]
