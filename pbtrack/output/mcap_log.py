"""``--log mcap``: a run as an MCAP file for Foxglove, in Foxglove's own schemas, on the
simulated clock (log time = the tick's time since t = 0, in nanoseconds).

Topics (``TOPICS`` names their schemas):

- ``/tf``: ``world → base_link`` (the true base: ``trajectory.csv``'s pose),
  ``base_link → camera_head`` (the pan-tilt head: x forward, z up),
  ``camera_head → camera_optical`` (x right, y down, z forward), ``world → goal`` and
  ``world → decoyK`` for each decoy, every tick;
- ``/odom``: the pose the robot believes (dead-reckoned under
  ``robot.odometry_noise``), every tick;
- ``/tracker``: σ̂, σ̂̇, r̂, the mode, N, c, the commanded heading and twist; ``/truth``: the
  true range and LOS; every tick (JSON);
- ``/camera/image`` (JPEG), ``/camera/calibration`` and ``/camera/detections`` (the
  accepted blob in green, the goal's true centre in orange), one of each per camera frame
  (the rows of ``frames.csv``). A frame rendered as a window (``camera.render_window``) is
  published as what it is, a crop: its calibration's principal point is shifted by the
  window's offset, so that it projects as the whole camera does;
- ``/lidar``: each scan, in the frame ``world`` at the scanner's believed pose;
- ``/scene``: the obstacles, the goal, the decoys and the robot's footprint at the start; at
  each scan the circles fitted to it and the polar histogram H(γ) drawn around the robot.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2

from pbtrack import footprint
from pbtrack.config.schema import BoxObstacle, CylinderObstacle
from pbtrack.errors import MissingExtraError
from pbtrack.output.poses import OPTICAL_IN_HEAD, camera_head, histogram_outline

if TYPE_CHECKING:
    from pbtrack.env.episode import Episode
    from pbtrack.sensors.frame import Frame
    from pbtrack.sensors.intrinsics import Intrinsics
    from pbtrack.sim.tick import CameraView, Tick

TOPICS = {
    "/tf": "foxglove.FrameTransforms",
    "/odom": "foxglove.PoseInFrame",
    "/tracker": "pbtrack.Tracker",
    "/truth": "pbtrack.Truth",
    "/camera/image": "foxglove.CompressedImage",
    "/camera/calibration": "foxglove.CameraCalibration",
    "/camera/detections": "foxglove.ImageAnnotations",
    "/lidar": "foxglove.LaserScan",
    "/scene": "foxglove.SceneUpdate",
}
"""Each topic and the name of its schema."""
JPEG_QUALITY = 90
_TRACKER_SCHEMA = {
    "type": "object",
    "properties": {
        key: {"type": kind}
        for key, kind in (
            ("mode", "string"),
            ("los_est", "number"),
            ("los_rate_est", "number"),
            ("range_est", "number"),
            ("detected", "boolean"),
            ("N", "number"),
            ("c", "number"),
            ("heading", "number"),
            ("cmd_speed", "number"),
            ("cmd_yaw_rate", "number"),
        )
    },
}
_TRUTH_SCHEMA = {
    "type": "object",
    "properties": {"range": {"type": "number"}, "los": {"type": "number"}},
}


def require_foxglove() -> Any:
    try:
        import foxglove
    except ImportError:
        raise MissingExtraError(
            "--log mcap needs the Foxglove SDK, an optional extra: pip install 'pbtrack[mcap]'"
        ) from None
    return foxglove


def _number(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


class McapLog:
    """Writes one run into ``path`` (which must not exist) as it goes.

    Args:
        path: the ``.mcap`` file to write.
        episode: the run's episode, reset.
    """

    def __init__(self, path: Path, episode: Episode) -> None:
        fox = require_foxglove()
        from foxglove import channels, messages

        self._fox, self._m = fox, messages
        self._episode = episode
        self._context = fox.Context()
        self._writer = fox.open_mcap(path, context=self._context)
        c, ctx = channels, self._context
        self._tf = c.FrameTransformsChannel("/tf", context=ctx)
        self._odom = c.PoseInFrameChannel("/odom", context=ctx)
        self._image = c.CompressedImageChannel("/camera/image", context=ctx)
        self._calibration = c.CameraCalibrationChannel("/camera/calibration", context=ctx)
        self._detections = c.ImageAnnotationsChannel("/camera/detections", context=ctx)
        self._lidar = c.LaserScanChannel("/lidar", context=ctx)
        self._scene = c.SceneUpdateChannel("/scene", context=ctx)
        self._tracker_channel = self._json_channel("/tracker", _TRACKER_SCHEMA)
        self._truth = self._json_channel("/truth", _TRUTH_SCHEMA)
        self.scans = 0
        self._scene_at_start(0)

    def _json_channel(self, topic: str, schema: dict[str, Any]) -> Any:
        fox = self._fox
        return fox.Channel(
            topic,
            schema=fox.Schema(
                name=TOPICS[topic],
                encoding="jsonschema",
                data=json.dumps(schema).encode(),
            ),
            message_encoding="json",
            context=self._context,
        )

    # -- helpers -------------------------------------------------------------------------
    def _stamp(self, t: float) -> Any:
        ns = round(t * 1e9)
        return self._m.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)

    def _vectors(self, position: Any, quaternion: Any) -> tuple[Any, Any]:
        m = self._m
        x, y, z = (float(v) for v in position)
        qx, qy, qz, qw = (float(v) for v in quaternion)
        return m.Vector3(x=x, y=y, z=z), m.Quaternion(x=qx, y=qy, z=qz, w=qw)

    def _pose(self, position: Any, quaternion: Any) -> Any:
        translation, rotation = self._vectors(position, quaternion)
        return self._m.Pose(position=translation, orientation=rotation)

    def _transform(self, t: float, parent: str, child: str, position: Any, quaternion: Any) -> Any:
        translation, rotation = self._vectors(position, quaternion)
        return self._m.FrameTransform(
            timestamp=self._stamp(t),
            parent_frame_id=parent,
            child_frame_id=child,
            translation=translation,
            rotation=rotation,
        )

    def _color(self, r: float, g: float, b: float, a: float = 1.0) -> Any:
        return self._m.Color(r=r, g=g, b=b, a=a)

    # -- the scene -------------------------------------------------------------------------
    def _scene_at_start(self, ns: int) -> None:
        m, episode = self._m, self._episode
        scenario = episode.scenario
        primitives_c, primitives_b = self._obstacle_primitives(episode.obstacles)
        goal = scenario.goal
        d = 2 * goal.radius
        entities = [
            m.SceneEntity(
                timestamp=self._stamp(0.0),
                frame_id="world",
                id="obstacles",
                cylinders=primitives_c,
                cubes=primitives_b,
            ),
            m.SceneEntity(
                timestamp=self._stamp(0.0),
                frame_id="goal",
                id="goal",
                frame_locked=True,
                spheres=[
                    m.SpherePrimitive(
                        pose=self._pose((0, 0, 0), (0, 0, 0, 1)),
                        size=m.Vector3(x=d, y=d, z=d),
                        color=self._color(*goal.color),
                    )
                ],
            ),
            *(
                m.SceneEntity(
                    timestamp=self._stamp(0.0),
                    frame_id=f"decoy{k}",
                    id=f"decoy{k}",
                    frame_locked=True,
                    spheres=[
                        m.SpherePrimitive(
                            pose=self._pose((0, 0, 0), (0, 0, 0, 1)),
                            size=m.Vector3(
                                x=2 * decoy.radius, y=2 * decoy.radius, z=2 * decoy.radius
                            ),
                            color=self._color(*decoy.color),
                        )
                    ],
                )
                for k, decoy in enumerate(episode.decoys)
            ),
            m.SceneEntity(
                timestamp=self._stamp(0.0),
                frame_id="base_link",
                id="footprint",
                frame_locked=True,
                cubes=[
                    m.CubePrimitive(
                        pose=self._pose((0, 0, 0.0), (0, 0, 0, 1)),
                        size=m.Vector3(x=footprint.LENGTH, y=footprint.WIDTH, z=0.3),
                        color=self._color(0.9, 0.7, 0.1, 0.6),
                    )
                ],
            ),
        ]
        self._scene.log(m.SceneUpdate(entities=entities), log_time=ns)

    def _obstacle_primitives(
        self, obstacles: Sequence[CylinderObstacle | BoxObstacle]
    ) -> tuple[list[Any], list[Any]]:
        """The obstacles as Foxglove's cylinders and cubes."""
        m = self._m
        primitives_c, primitives_b = [], []
        for o in obstacles:
            color = (
                self._color(*o.color, 1.0)
                if getattr(o, "color", None)
                else self._color(0.6, 0.6, 0.6)
            )
            if isinstance(o, CylinderObstacle):
                primitives_c.append(
                    m.CylinderPrimitive(
                        pose=self._pose((o.x, o.y, o.height / 2), (0, 0, 0, 1)),
                        size=m.Vector3(x=2 * o.radius, y=2 * o.radius, z=o.height),
                        color=color,
                    )
                )
            elif isinstance(o, BoxObstacle):
                q = (0.0, 0.0, math.sin(o.yaw / 2), math.cos(o.yaw / 2))
                primitives_b.append(
                    m.CubePrimitive(
                        pose=self._pose((o.x, o.y, o.size[2] / 2), q),
                        size=m.Vector3(x=o.size[0], y=o.size[1], z=o.size[2]),
                        color=color,
                    )
                )
        return primitives_c, primitives_b

    def _scene_at_scan(self, tick: Tick, ns: int) -> None:
        m, model, t = self._m, tick.obstacles, tick.t
        assert model is not None
        state = tick.truth.base  # drawn where the robot truly is
        circles = [
            m.CylinderPrimitive(
                pose=self._pose((c.x, c.y, 0.02), (0, 0, 0, 1)),
                size=m.Vector3(x=2 * c.radius, y=2 * c.radius, z=0.04),
                color=self._color(0.1, 0.5, 1.0, 0.7),
            )
            for c in model.circles
        ]
        reach = self._episode.scenario.lidar.range
        outline = histogram_outline(model.gammas, model.histogram, state.x, state.y, reach)
        points = [m.Point3(x=x, y=y, z=0.05) for x, y in outline]
        histogram = m.LinePrimitive(
            type=m.LinePrimitiveLineType.LineLoop,
            pose=self._pose((0, 0, 0), (0, 0, 0, 1)),
            thickness=0.03,
            scale_invariant=False,
            points=points,
            color=self._color(1.0, 0.3, 0.3, 0.8),
        )
        entity = m.SceneEntity(
            timestamp=self._stamp(t),
            frame_id="world",
            id="obstacle_model",
            cylinders=circles,
            lines=[histogram] if points else [],
        )
        self._scene.log(m.SceneUpdate(entities=[entity]), log_time=ns)

    # -- each tick -------------------------------------------------------------------------
    def _log_transforms(
        self, tick: Tick, base_position: Sequence[float], base_quaternion: Sequence[float]
    ) -> None:
        """``/tf``: the base, the goal, each decoy, the head and the optical frame now."""
        episode, truth, t = self._episode, tick.truth, tick.t
        goal = truth.goal
        transforms = [
            self._transform(t, "world", "base_link", base_position, base_quaternion),
            self._transform(
                t, "world", "goal", (goal.x, goal.y, episode.scenario.goal.radius), (0, 0, 0, 1)
            ),
            *(
                self._transform(t, "world", f"decoy{k}", (s.x, s.y, d.radius), (0, 0, 0, 1))
                for k, (d, s) in enumerate(zip(episode.decoys, truth.decoys, strict=True))
            ),
        ]
        if episode.camera is not None:
            relative, head = camera_head(episode.camera, base_position, base_quaternion)
            transforms.append(self._transform(t, "base_link", "camera_head", relative, head))
            transforms.append(
                self._transform(t, "camera_head", "camera_optical", (0, 0, 0), OPTICAL_IN_HEAD)
            )
        self._tf.log(self._m.FrameTransforms(transforms=transforms), log_time=round(t * 1e9))

    def on_tick(self, tick: Tick) -> None:
        """Log the tick that the tracker has just acted on, with the command it is given and
        the frame judged now (if one was delivered)."""
        m, episode = self._m, self._episode
        observation, command, t = tick.observation, tick.command, tick.t
        ns = round(t * 1e9)
        truth = tick.truth
        base_position, base_quaternion = episode.world.base_pose()
        self._log_transforms(tick, base_position, base_quaternion)
        odometry = observation.odometry
        self._odom.log(
            m.PoseInFrame(
                timestamp=self._stamp(t),
                frame_id="world",
                pose=self._pose(
                    (odometry.x, odometry.y, base_position[2]),
                    (0.0, 0.0, math.sin(odometry.yaw / 2), math.cos(odometry.yaw / 2)),
                ),
            ),
            log_time=ns,
        )
        decision = tick.decision
        assert decision is not None
        estimate = decision.estimate
        self._tracker_channel.log(
            {
                "mode": decision.mode.value,
                "los_est": _number(estimate.los) if estimate else None,
                "los_rate_est": _number(estimate.los_rate) if estimate else None,
                "range_est": _number(estimate.range) if estimate else None,
                "detected": bool(estimate and estimate.detected),
                "N": _number(decision.nav_constant),
                "c": _number(decision.c),
                "heading": _number(decision.heading),
                "cmd_speed": command.speed,
                "cmd_yaw_rate": command.yaw_rate,
            },
            log_time=ns,
        )
        self._truth.log({"range": truth.target.range, "los": truth.target.los}, log_time=ns)
        if tick.camera is not None and tick.camera.image is not None:
            self._frame(tick.camera, ns)
        if tick.obstacles is not None and observation.scan_due:
            self._scan(tick, ns)

    def _frame(self, camera: CameraView, ns: int) -> None:
        """The frame delivered now: the image as rendered, its calibration, the detection and
        the goal's true centre (``frames.csv``'s ``u_true``, ``v_true``)."""
        m, record = self._m, camera.record
        frame, seen = camera.image, camera.seen
        assert frame is not None
        top, _, left, _ = frame.window
        taken = seen.t
        stamp = self._stamp(taken)
        ok, jpeg = cv2.imencode(
            ".jpg", frame.rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY]
        )
        assert ok
        self._image.log(
            m.CompressedImage(
                timestamp=stamp, frame_id="camera_optical", data=jpeg.tobytes(), format="jpeg"
            ),
            log_time=ns,
        )
        self._calibrate(camera.intrinsics, frame, stamp, ns)
        circles = []
        detection = camera.detection
        if detection is not None:  # OpenCV's pixel centres; Foxglove's origin is a corner
            circles.append(
                m.CircleAnnotation(
                    timestamp=stamp,
                    position=m.Point2(x=detection.u - left + 0.5, y=detection.v - top + 0.5),
                    diameter=2.0 * detection.radius,
                    thickness=2.0,
                    fill_color=self._color(0, 0, 0, 0),
                    outline_color=self._color(0.1, 0.9, 0.2),
                )
            )
        if math.isfinite(record.u_true):
            u, v = record.u_true, record.v_true
            circles.append(
                m.CircleAnnotation(
                    timestamp=stamp,
                    position=m.Point2(x=u - left + 0.5, y=v - top + 0.5),
                    diameter=6.0,
                    thickness=2.0,
                    fill_color=self._color(1.0, 0.5, 0.0, 0.8),
                    outline_color=self._color(1.0, 0.5, 0.0),
                )
            )
        self._detections.log(m.ImageAnnotations(circles=circles), log_time=ns)

    def _calibrate(self, k: Intrinsics, frame: Frame, stamp: Any, ns: int) -> None:
        """The calibration of the frame's pixels (a window's principal point moved)."""
        m = self._m
        top, _, left, _ = frame.window
        height, width = frame.rgb.shape[:2]
        cx, cy = k.cx - left, k.cy - top
        distortion = list(k.distortion) if k.distortion else []
        self._calibration.log(
            m.CameraCalibration(
                timestamp=stamp,
                frame_id="camera_optical",
                width=width,
                height=height,
                distortion_model="plumb_bob",
                D=distortion,
                K=[k.fx, 0.0, cx, 0.0, k.fy, cy, 0.0, 0.0, 1.0],
                R=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                P=[k.fx, 0.0, cx, 0.0, 0.0, k.fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
            ),
            log_time=ns,
        )

    def _scan(self, tick: Tick, ns: int) -> None:
        m, model, t = self._m, tick.obstacles, tick.t
        assert model is not None
        scan = model.scan
        lidar = self._episode.lidar
        if scan is not None and lidar is not None:
            offsets = lidar.offsets
            yaw = float(scan.angles[0] - offsets[0])  # the scanner's believed heading
            self._lidar.log(
                m.LaserScan(
                    timestamp=self._stamp(t),
                    frame_id="world",
                    pose=self._pose(
                        (float(scan.origin[0]), float(scan.origin[1]), 0.0),
                        (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)),
                    ),
                    start_angle=float(offsets[0]),
                    end_angle=float(offsets[-1]),
                    ranges=scan.ranges.tolist(),
                ),
                log_time=ns,
            )
            self.scans += 1
        self._scene_at_scan(tick, ns)

    def close(self) -> None:
        self._writer.close()
