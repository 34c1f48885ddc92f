"""``--log rerun``: a run as a Rerun recording (``run.rrd``), on the timeline ``sim`` (the
simulated time), with the content of the MCAP log as Rerun entities (``ENTITIES``):

- ``world/base`` (the true base, every tick) ``/head`` (the pan-tilt head) ``/camera`` (the
  optical frame: its pinhole and the frame's ``image``, JPEG, as rendered: a window is the
  crop it is, its principal point shifted; the accepted blob and the goal's true centre as
  2-D points in ``detections``), and the footprint;
- ``world/goal`` (its pose every tick, a sphere), ``world/decoys/K`` (each decoy's, the
  same), ``world/obstacles`` (static), ``world/odometry`` (the believed position),
  ``world/paths`` (the robot's and the goal's paths so far, every 0.5 s), ``world/lidar``
  (each scan's hit points),
  ``world/obstacle_model`` (the fitted circles and the polar histogram H(γ) at each scan);
- ``tracker/*`` (σ̂, σ̂̇, r̂, N, c as scalars; the mode as text) and ``truth/*`` (range, LOS),
  every tick.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from pbtrack import footprint
from pbtrack.config.schema import BoxObstacle, CylinderObstacle
from pbtrack.errors import MissingExtraError
from pbtrack.output import style
from pbtrack.output.poses import OPTICAL_IN_HEAD, camera_head, histogram_outline

if TYPE_CHECKING:
    from pbtrack.env.episode import Episode
    from pbtrack.sim.tick import CameraView, Tick

TIMELINE = "sim"
PATH_EVERY = 0.5
"""The robot's and the goal's paths so far are logged every this long [s]."""
SCALARS = ("los_est", "los_rate_est", "range_est", "N", "c")
ENTITIES = (
    "world/base",
    "world/base/footprint",
    "world/base/head",
    "world/base/head/camera",
    "world/base/head/camera/image",
    "world/base/head/camera/detections",
    "world/goal",
    "world/obstacles",
    "world/odometry",
    "world/paths",
    "world/lidar",
    "world/obstacle_model/circles",
    "world/obstacle_model/histogram",
    *(f"tracker/{name}" for name in SCALARS),
    "tracker/mode",
    "truth/range",
    "truth/los",
)
"""Every entity a vision run with obstacles logs (a run without a camera or obstacles logs
those it has)."""


def require_rerun() -> Any:
    try:
        import rerun
    except ImportError:
        raise MissingExtraError(
            "--log rerun needs the Rerun SDK, an optional extra: pip install 'pbtrack[rerun]'"
        ) from None
    return rerun


def _layout(rr: Any) -> Any:
    """The recording's default layout: the world in 3-D, the camera, σ̂ against σ and r̂
    against r."""
    rrb = rr.blueprint
    ends = {"start": rrb.TimeRangeBoundary.infinite(), "end": rrb.TimeRangeBoundary.infinite()}
    whole_run = rrb.VisibleTimeRange(TIMELINE, **ends)  # every tick, not the last seconds
    whole_axis = rrb.TimeAxis(view_range=rrb.TimeRange(**ends))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="world"),
            rrb.Vertical(
                rrb.Spatial2DView(origin="world/base/head/camera", name="camera"),
                rrb.TimeSeriesView(
                    origin="/",
                    contents=["tracker/los_est", "truth/los"],
                    name="σ̂ and σ [rad]",
                    time_ranges=whole_run,
                    axis_x=whole_axis,
                ),
                rrb.TimeSeriesView(
                    origin="/",
                    contents=["tracker/range_est", "truth/range"],
                    name="r̂ and r [m]",
                    time_ranges=whole_run,
                    axis_x=whole_axis,
                ),
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=TIMELINE),
        collapse_panels=True,
    )


def _rgb(color: Any) -> list[int]:
    return [round(255 * c) for c in color]


SERIES = {
    "tracker/los_est": ("σ̂ (vision)", style.rgb(style.ESTIMATE), 1.5),
    "tracker/range_est": ("r̂ (vision)", style.rgb(style.ESTIMATE), 1.5),
    "truth/los": ("σ (truth)", (200, 200, 200), 4.0),
    "truth/range": ("r (truth)", (200, 200, 200), 4.0),
}
"""Each plotted series' name, colour and width [px]: the truth broad and light grey (the
viewer's background is dark), the estimate thin and green over it, so both show where they
agree."""


def _series_styles(rec: Any, rr: Any) -> None:
    for entity, (name, color, width) in SERIES.items():
        rec.log(entity, rr.SeriesLines(colors=[color], widths=[width], names=[name]), static=True)


def _log_scene(rec: Any, rr: Any, episode: Episode) -> None:
    """What stays put: the obstacles, the goal's ball, the footprint, the camera's pinhole."""
    scenario = episode.scenario
    centres, sizes, box_colors, c_centres, c_radii, c_lengths, c_colors = ([] for _ in range(7))
    for o in episode.obstacles:
        if isinstance(o, CylinderObstacle):
            c_centres.append([o.x, o.y, o.height / 2])
            c_radii.append(o.radius)
            c_lengths.append(o.height)
            c_colors.append(_rgb(o.color))
        elif isinstance(o, BoxObstacle):
            centres.append([o.x, o.y, o.size[2] / 2])
            sizes.append(list(o.size))
            box_colors.append(_rgb(o.color))
    if c_centres:
        rec.log(
            "world/obstacles",
            rr.Cylinders3D(centers=c_centres, radii=c_radii, lengths=c_lengths, colors=c_colors),
            static=True,
        )
    if centres:
        rec.log(
            "world/obstacles/boxes",
            rr.Boxes3D(centers=centres, sizes=sizes, colors=box_colors),
            static=True,
        )
    radius = scenario.goal.radius
    rec.log(
        "world/goal",
        rr.Ellipsoids3D(half_sizes=[[radius] * 3], colors=[_rgb(scenario.goal.color)]),
        static=True,
    )
    for k, decoy in enumerate(episode.decoys):
        rec.log(
            f"world/decoys/{k}",
            rr.Ellipsoids3D(half_sizes=[[decoy.radius] * 3], colors=[_rgb(decoy.color)]),
            static=True,
        )
    rec.log(
        "world/base/footprint",
        rr.Boxes3D(sizes=[[footprint.LENGTH, footprint.WIDTH, 0.3]], colors=[[230, 180, 20, 150]]),
        static=True,
    )
    if episode.camera is not None:
        k = episode.camera.intrinsics
        rec.log(
            "world/base/head/camera",
            rr.Transform3D(quaternion=rr.Quaternion(xyzw=list(OPTICAL_IN_HEAD))),
            rr.Pinhole(
                focal_length=[k.fx, k.fy],
                principal_point=[k.cx + 0.5, k.cy + 0.5],  # Rerun's origin: a corner
                width=k.width,
                height=k.height,
                camera_xyz=rr.ViewCoordinates.RDF,
                image_plane_distance=1.0,
            ),
            static=True,
        )


class RerunLog:
    """Writes one run into ``path`` as it goes (an :class:`~pbtrack.sim.tick.Observer`)."""

    def __init__(self, path: Path, episode: Episode) -> None:
        rr = self._rr = require_rerun()
        self._episode = episode
        scenario = episode.scenario
        self._rec = rr.RecordingStream("pbtrack", recording_id=f"{scenario.name}-{scenario.seed}")
        self._rec.save(path, default_blueprint=_layout(rr))
        rec = self._rec
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        _series_styles(rec, rr)
        _log_scene(rec, rr, episode)
        self.frames = 0
        self.scans = 0
        self._paths: tuple[list[list[float]], list[list[float]]] = ([], [])
        self._path_every = max(1, round(PATH_EVERY * scenario.world.control_hz))

    def on_tick(self, tick: Tick) -> None:
        rr, rec, episode = self._rr, self._rec, self._episode
        observation, t = tick.observation, tick.t
        rec.set_time(TIMELINE, duration=t)
        position, orientation = episode.world.base_pose()
        rec.log(
            "world/base",
            rr.Transform3D(translation=list(position), quaternion=rr.Quaternion(xyzw=orientation)),
        )
        truth = tick.truth
        goal = truth.goal
        rec.log(
            "world/goal", rr.Transform3D(translation=[goal.x, goal.y, episode.scenario.goal.radius])
        )
        for k, (decoy, state) in enumerate(zip(episode.decoys, truth.decoys, strict=True)):
            rec.log(
                f"world/decoys/{k}", rr.Transform3D(translation=[state.x, state.y, decoy.radius])
            )
        odometry = observation.odometry
        rec.log("world/odometry", rr.Points3D([[odometry.x, odometry.y, 0.02]], radii=0.05))
        robot_path, goal_path = self._paths
        robot_path.append([position[0], position[1], 0.02])
        goal_path.append([goal.x, goal.y, 0.02])
        if observation.tick % self._path_every == 0:
            rec.log(
                "world/paths",
                rr.LineStrips3D([robot_path, goal_path], colors=[[40, 90, 220], [220, 60, 60]]),
            )
        if episode.camera is not None:
            relative, head = camera_head(episode.camera, position, orientation)
            rec.log(
                "world/base/head",
                rr.Transform3D(translation=relative.tolist(), quaternion=rr.Quaternion(xyzw=head)),
            )
        decision = tick.decision
        assert decision is not None
        estimate = decision.estimate
        values = {
            "los_est": estimate.los if estimate else math.nan,
            "los_rate_est": estimate.los_rate if estimate else math.nan,
            "range_est": estimate.range if estimate else math.nan,
            "N": decision.nav_constant,
            "c": decision.c,
        }
        for name, value in values.items():
            if math.isfinite(value):
                rec.log(f"tracker/{name}", rr.Scalars(value))
        rec.log("tracker/mode", rr.TextLog(decision.mode.value))
        rec.log("truth/range", rr.Scalars(truth.target.range))
        rec.log("truth/los", rr.Scalars(truth.target.los))
        if tick.camera is not None and tick.camera.image is not None:
            self._frame(tick.camera)
        if tick.obstacles is not None and observation.scan_due:
            self._scan(tick)

    def _frame(self, camera: CameraView) -> None:
        """The frame delivered now, in the whole image: a window rendered alone is put where
        it lies, the rest black (Rerun's viewer wants one image size per entity)."""
        rr, rec, record = self._rr, self._rec, camera.record
        image = camera.image
        assert image is not None
        rgb = image.rgb
        if not image.whole:
            top, bottom, left, right = image.window
            rgb = np.zeros((*image.image_size, 3), np.uint8)
            rgb[top:bottom, left:right] = image.rgb
        ok, jpeg = cv2.imencode(".jpg", rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, 90])
        assert ok
        rec.log(
            "world/base/head/camera/image",
            rr.EncodedImage(contents=jpeg.tobytes(), media_type="image/jpeg"),
        )
        points, colors = [], []
        detection = camera.detection
        if detection is not None:  # Rerun's pixel origin is the top-left corner, as COCO's
            points.append([detection.u + 0.5, detection.v + 0.5])
            colors.append([30, 230, 50])
        if math.isfinite(record.u_true):
            points.append([record.u_true + 0.5, record.v_true + 0.5])
            colors.append([255, 128, 0])
        rec.log(
            "world/base/head/camera/detections",
            rr.Points2D(points, colors=colors, radii=3.0) if points else rr.Clear(recursive=False),
        )
        self.frames += 1

    def _scan(self, tick: Tick) -> None:
        rr, rec, model = self._rr, self._rec, tick.obstacles
        assert model is not None
        scan = model.scan
        if scan is not None:
            hits = scan.points()
            rec.log(
                "world/lidar",
                rr.Points3D(np.column_stack([hits, np.full(len(hits), 0.3)]), radii=0.03),
            )
            self.scans += 1
        circles = model.circles
        rec.log(
            "world/obstacle_model/circles",
            rr.Cylinders3D(
                centers=[[c.x, c.y, 0.02] for c in circles],
                radii=[c.radius for c in circles],
                lengths=[0.04] * len(circles),
                colors=[[30, 130, 255, 180]] * len(circles),
            ),
        )
        state = tick.truth.base
        reach = self._episode.scenario.lidar.range
        outline = [
            [x, y, 0.05]
            for x, y in histogram_outline(model.gammas, model.histogram, state.x, state.y, reach)
        ]
        if outline:
            outline.append(outline[0])
            rec.log("world/obstacle_model/histogram", rr.LineStrips3D([outline]))

    def close(self) -> None:
        self._rec.flush()
        self._rec.disconnect()
