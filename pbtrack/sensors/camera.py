"""The onboard camera on the pan joint: intrinsics and offscreen rendering.

Conventions: the optical frame is OpenCV's (x right, y down, z forward); the camera link's
frame is x forward, y left, z up. Depth is returned linear, along the optical axis [m].
"""

from __future__ import annotations

import contextlib
import functools
import math
from collections.abc import Iterator

import cv2
import numpy as np

from pbtrack import streams
from pbtrack.actuation.base import BaseState
from pbtrack.config.schema import MOUNT_TILT, CameraConfig
from pbtrack.errors import NotYetAvailableError
from pbtrack.sensors.frame import CameraMotion, CapturedView, Frame, Window
from pbtrack.sensors.imaging import (
    FrameNoise,
    gain_tables,
    jpeg,
    jpeg_aligned,
    linear_depth,
    lookup,
    sensed,
    to_linear,
    to_srgb,
)
from pbtrack.sensors.intrinsics import Intrinsics
from pbtrack.sensors.odometry import Pose, believed_pose, believed_position
from pbtrack.world import World
from pbtrack.world.bullet import pb, silenced

# Optical frame axes expressed in the camera link's frame: x_opt = −y_link, y_opt = −z_link,
# z_opt = x_link.
_LINK_FROM_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])

AE_TARGET = 0.18
"""Auto-exposure: the mean linear intensity it aims the middle of the image at."""
AE_RANGE = (1.0 / 16.0, 16.0)
"""... the gain it may apply on top of ``camera.gain``."""
BLUR_SPACING = 2.0
"""Motion blur: the scene is rendered at least once per this many pixels of motion [px]."""
MAX_SUBFRAMES = 12
"""... and at most this many times per frame."""


def _pitch(angle: float) -> np.ndarray:
    """Rotation about the camera link's y axis (left) by ``angle`` [rad]: positive pitches
    its x axis (forward) down."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _metered(rgb: np.ndarray, gain: float) -> float:
    """What auto-exposure meters in a whole image: the mean linear intensity, after ``gain``,
    of its middle (the central half each way), less the pixels the scene itself clips (the
    sky, once the head tilts up to a far goal): they tell the exposure nothing. All of the
    middle when every pixel there is clipped."""
    height, width = rgb.shape[:2]
    middle = rgb[height // 4 : 3 * height // 4, width // 4 : 3 * width // 4]
    clipped = cv2.inRange(middle, _WHITE, _WHITE)  # 255 where every channel is
    # middle[clipped == 0], each pixel's three bytes taken as one (20× faster, the same)
    pixels = np.ascontiguousarray(middle).view(np.dtype((np.void, 3))).reshape(-1)
    lit = pixels[clipped.reshape(-1) == 0].view(np.uint8).reshape(-1, 3)
    levels = lit if lit.size else middle
    return float(np.mean(lookup(levels, gain_tables(gain)[0])))


_WHITE = np.array([255, 255, 255], np.uint8)


def _yaw_quaternion(angle: float) -> tuple[float, float, float, float]:
    """Rotation about the world's vertical by ``angle`` [rad], as PyBullet's quaternion."""
    return (0.0, 0.0, math.sin(0.5 * angle), math.cos(0.5 * angle))


class Camera:
    """Renders the view from the robot's ``camera_link`` at a given pan angle."""

    def __init__(self, world: World, config: CameraConfig, seed: int = 0) -> None:
        self._world = world
        self.config = config
        self._noise = (
            FrameNoise(seed, (config.height, config.width)) if config.noise is not None else None
        )
        self._view: CapturedView | None = None
        self._motion: CameraMotion | None = None
        self.exposure_gain = 1.0
        """Auto-exposure's gain, on top of ``camera.gain`` (1 without it)."""
        self._metered: float | None = None  # the last whole image's middle, to act on next
        self.tilt = MOUNT_TILT
        """The head's tilt now: pitch down [rad]."""
        self._pan = 0.0
        self._odometry: BaseState | None = None
        self._depth_noise = (
            FrameNoise(seed, (config.height, config.width), channels=1, stream=streams.DEPTH_NOISE)
            if config.depth_noise > 0.0
            else None
        )
        self.intrinsics = Intrinsics.from_config(config)
        self._lens = (
            None if self.intrinsics.distortion is None else _lens_maps(world, self.intrinsics)
        )
        self._link = world.links["camera_link"]
        self._pan_joint = world.joints["camera_pan_joint"]
        self._projection = pb.computeProjectionMatrixFOV(
            math.degrees(self.intrinsics.vfov),
            config.width / config.height,
            config.near,
            config.far,
            physicsClientId=world.client,
        )
        self._renderer = pb.ER_TINY_RENDERER
        if config.renderer == "egl":
            if not world.memo.get("egl"):
                raise NotYetAvailableError(
                    "camera.renderer: 'egl' must be loaded before the world is built"
                )
            self._renderer = pb.ER_BULLET_HARDWARE_OPENGL

    def begin_frame(self, tick: int, motion: CameraMotion | None = None) -> None:
        """A frame is taken at control tick ``tick``: its pixels get that frame's noise, and
        the blur of ``motion`` (with ``camera.exposure``)."""
        for noise in (self._noise, self._depth_noise):
            if noise is not None:
                noise.begin(tick)
        self._motion = motion
        if self._metered is not None:  # auto-exposure acts on what the last frame metered
            step = min(2.0, max(0.5, AE_TARGET / max(self._metered, 1e-6)))
            self.exposure_gain = min(AE_RANGE[1], max(AE_RANGE[0], self.exposure_gain * step))
            self._metered = None

    def deliver(self, view: CapturedView | None) -> None:
        """The frame due now was captured at ``view`` (None: it is taken now)."""
        self._view = view
        if view is not None:
            self.begin_frame(view.tick, view.motion)

    def set_odometry(self, odometry: BaseState | None) -> None:
        """The robot's odometry now; None: the odometry is the truth, and so are the poses
        that :meth:`believed_pose` and :meth:`frame_pose` give."""
        self._odometry = odometry

    def believed_pose(self) -> Pose:
        """The camera's pose now as the robot believes it: its odometry's base pose and the
        mount at the pan encoder's angle (:meth:`pose` when the odometry is the truth)."""
        if self._odometry is None:
            return self.pose()
        return believed_pose(self.pose(), self._world.base_pose(), self._odometry)

    def believed_position(self) -> np.ndarray:
        """The position of :meth:`believed_pose` alone, without its rotation."""
        if self._odometry is None:
            return self.position()
        return believed_position(self.position(), self._world.base_pose(), self._odometry)

    def frame_pose(self) -> Pose:
        """The pose of the frame due now, where it was captured, as the robot believes it
        (from the odometry then)."""
        view = self._view
        if view is None:
            return self.believed_pose()
        if view.odometry is None:
            return view.pose
        return believed_pose(view.pose, view.base, view.odometry)

    def _true_frame_pose(self) -> Pose:
        """The true pose of the frame due now: where it is rendered from."""
        return self.pose() if self._view is None else self._view.pose

    def _render_poses(self, pose: Pose | None) -> tuple[Pose, Pose]:
        """The pose to render the frame due now from (the true one), and the pose it is
        labelled with (``pose``, or :meth:`frame_pose`: the believed one)."""
        label = pose or self.frame_pose()
        odometry = self._odometry if self._view is None else self._view.odometry
        if odometry is None:  # the odometry is the truth: so is the label
            return label, label
        return self._true_frame_pose(), label

    def set_pan(self, angle: float) -> None:
        """Put the pan joint at ``angle`` [rad] (the pan servo is modelled as kinematic)."""
        self._pan = angle
        pb.resetJointState(
            self._world.robot_id, self._pan_joint, angle, physicsClientId=self._world.client
        )

    def set_tilt(self, angle: float) -> None:
        """Tilt the head to ``angle`` [rad, down] (a servo about the optical centre)."""
        self.tilt = angle

    def position(self) -> np.ndarray:
        """The optical centre of :meth:`pose` alone [m]."""
        state = pb.getLinkState(
            self._world.robot_id,
            self._link,
            computeForwardKinematics=True,
            physicsClientId=self._world.client,
        )
        return np.array(state[4])

    def pose(self) -> Pose:
        """Optical centre [m] and world-from-optical rotation of the camera now: the truth
        (for the environment and evaluation; a tracker reads :meth:`believed_pose`)."""
        state = pb.getLinkState(
            self._world.robot_id,
            self._link,
            computeForwardKinematics=True,
            physicsClientId=self._world.client,
        )
        link_rotation = np.array(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        if self.tilt != MOUNT_TILT:  # the tilt head away from the mount's pitch
            link_rotation = link_rotation @ _pitch(self.tilt - MOUNT_TILT)
        return np.array(state[4]), link_rotation @ _LINK_FROM_OPTICAL

    def render(
        self,
        window: Window | None = None,
        pose: Pose | None = None,
        meter: bool = True,
    ) -> Frame:
        """Render RGB and depth as the camera gives them: through its lens (distortion) and
        its sensor (noise), of the whole image or of ``window`` only.

        The frame is rendered from the camera's true pose and labelled with ``pose``, the
        frame's pose as :meth:`frame_pose` gives it (asked for when None). A whole image is
        metered for ``camera.auto_exposure`` unless ``meter`` is False (a second render of a
        frame already taken, for a video or an observation, must not act on the camera).
        """
        c = self.config
        asked = window or (0, c.height, 0, c.width)
        if c.jpeg_quality is not None:  # compressed on the whole image's block grid
            window = jpeg_aligned(asked, (c.height, c.width))
        if self._lens is None:
            frame = self._render_ideal(window, pose)
        else:
            frame = self._through_lens(window or asked, pose)
        rgb, depth = frame.rgb, frame.depth
        gain = c.gain * self.exposure_gain
        if c.auto_exposure and meter and frame.whole:
            self._metered = _metered(rgb, gain)
        if self._noise is not None or gain != 1.0:
            z = None if self._noise is None else self._noise.normals(frame.window)
            rgb = sensed(rgb, gain, c.noise, z)
        if self._depth_noise is not None:
            z = self._depth_noise.normals(frame.window)
            noisy_depth = depth + np.float32(c.depth_noise) * depth * depth * z
            depth = np.clip(noisy_depth, np.float32(c.near), np.float32(c.far))
        if c.jpeg_quality is not None:
            rgb = jpeg(rgb, c.jpeg_quality)
            top, bottom, left, right = asked
            rows = slice(top - frame.window[0], bottom - frame.window[0])
            cols = slice(left - frame.window[2], right - frame.window[2])
            rgb, depth = rgb[rows, cols], depth[rows, cols]
            frame = Frame(rgb, depth, frame.position, frame.rotation, asked, frame.image_size)
        elif rgb is not frame.rgb or depth is not frame.depth:
            frame = Frame(
                rgb, depth, frame.position, frame.rotation, frame.window, frame.image_size
            )
        return frame

    def render_now(self) -> Frame:
        """The whole image from where the camera is now, in the scene as it is now (not a
        late frame's), labelled with the true pose: a video's view of a run's final tick.
        Like a second render of a frame, it does not act on the camera (no metering)."""
        view, self._view = self._view, None
        try:
            return self.render(None, self.pose(), meter=False)
        finally:
            self._view = view

    def _through_lens(self, window: Window, pose: Pose | None) -> Frame:
        """``window`` of the distorted image: the ideal pixels it samples rendered, then
        remapped (bilinear for colour, nearest for depth; black and far outside the view)."""
        assert self._lens is not None
        top, bottom, left, right = window
        map_u = self._lens[0][top:bottom, left:right]
        map_v = self._lens[1][top:bottom, left:right]
        c = self.config
        inside = (map_u > -1.0) & (map_u < c.width) & (map_v > -1.0) & (map_v < c.height)
        if inside.any():
            ideal_window = (
                max(0, math.floor(float(map_v[inside].min()))),
                min(c.height, math.ceil(float(map_v[inside].max())) + 2),
                max(0, math.floor(float(map_u[inside].min()))),
                min(c.width, math.ceil(float(map_u[inside].max())) + 2),
            )
        else:
            ideal_window = (0, 1, 0, 1)
        ideal = self._render_ideal(ideal_window, pose)
        u = map_u - np.float32(ideal_window[2])
        v = map_v - np.float32(ideal_window[0])
        rgb = cv2.remap(
            ideal.rgb, u, v, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0
        )
        depth = cv2.remap(
            ideal.depth, u, v, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT,
            borderValue=float(c.far),
        )  # fmt: skip
        return Frame(rgb, depth, ideal.position, ideal.rotation, window, ideal.image_size)

    def _render_ideal(
        self,
        window: Window | None = None,
        pose: Pose | None = None,
    ) -> Frame:
        """Render RGB and depth through the exposure (``camera.exposure``), centred on the
        frame's time (a driver stamps the middle of the exposure): the scene rendered at
        sub-frames spread evenly over it, one per ``BLUR_SPACING`` of image motion, with the
        robot (base, pan and tilt) and the goal moved along their motion, averaged in linear
        intensity (depth: the middle sub-frame's). The frame keeps the pose of its time."""
        motion, exposure = self._motion, self.config.exposure
        if exposure <= 0.0 or motion is None:
            return self._render_instant(window, pose)
        (position, _), label = self._render_poses(pose)
        blur = motion.blur(position, self.intrinsics.fx, exposure)
        count = min(MAX_SUBFRAMES, math.ceil(blur / BLUR_SPACING))
        if count <= 1:  # under a pixel or two: the instant's image
            return self._render_instant(window, pose)
        world = self._world
        then = self._view
        base = then.base if then is not None else world.base_pose()
        pan = then.pan if then is not None else self._pan
        (vx, vy), (gx, gy, gvx, gvy) = motion.velocity, motion.goal
        light, depth, frame = None, None, None
        tilt = then.tilt if then is not None else self.tilt
        with self._scene_saved():
            for k in range(count):
                s = exposure * (0.5 - (k + 0.5) / count)  # before the frame's time [s]
                (x, y, z), orientation = base
                turned = pb.multiplyTransforms(
                    (0.0, 0.0, 0.0), _yaw_quaternion(-motion.yaw_rate * s), (0, 0, 0), orientation
                )[1]
                world.set_base_pose((x - vx * s, y - vy * s, z), turned)
                self.set_pan(pan - motion.pan_rate * s)
                world.set_goal_position(gx - gvx * s, gy - gvy * s)
                self.tilt = tilt - motion.tilt_rate * s  # _scene_saved puts the head back
                frame = self._render_instant(window, render_from=self.pose())
                light = to_linear(frame.rgb) if light is None else light + to_linear(frame.rgb)
                if k == count // 2:
                    depth = frame.depth
        assert frame is not None and light is not None and depth is not None
        rgb = to_srgb(light / np.float32(count))
        return Frame(rgb, depth, label[0], label[1], frame.window, frame.image_size)

    def _render_instant(
        self,
        window: Window | None = None,
        pose: Pose | None = None,
        render_from: Pose | None = None,
    ) -> Frame:
        """Render RGB and depth from the true pose of the frame due now, labelled with
        ``pose`` (see :meth:`render`), of the whole image or of ``window`` only, in the scene
        of the frame due now; or from ``render_from``, in the scene as the caller has set it
        (and labelled so).

        A window is rendered through an off-centre frustum cut from the whole image's, at the
        same pixel pitch: TinyRenderer gives the pixels the whole image has there (tested; a
        rare pixel's shading differs by one level), at a cost that falls with their number.
        """
        if render_from is None:
            (position, rotation), label = self._render_poses(pose)
        else:
            (position, rotation), label = render_from, render_from
        client = self._world.client
        view = self._view_matrix(position, rotation)
        c = self.config
        if window is None:
            window = (0, c.height, 0, c.width)
            projection = self._projection
        else:
            projection = self._window_projection(window)
        top, bottom, left, right = window
        width, height = right - left, bottom - top
        shoot = functools.partial(
            pb.getCameraImage,
            width,
            height,
            view,
            projection,
            shadow=int(self._world.shadows),
            renderer=self._renderer,
            flags=pb.ER_NO_SEGMENTATION_MASK,
            physicsClientId=client,
            **self._world.light_arguments,
        )
        plain = render_from is not None or self._view is None  # the scene as it is
        if self._renderer == pb.ER_TINY_RENDERER and plain:
            _, _, rgba, depth_buffer, _ = shoot()
        else:  # the EGL plugin prints its vendor from C on its first renders: stdout kept clean
            with (
                silenced() if self._renderer != pb.ER_TINY_RENDERER else contextlib.nullcontext(),
                contextlib.nullcontext() if render_from is not None else self._scene_then(),
            ):
                _, _, rgba, depth_buffer, _ = shoot()
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)
        rgb = cv2.cvtColor(rgba, cv2.COLOR_RGBA2RGB)  # contiguous, as every step after wants
        buffer = np.asarray(depth_buffer, dtype=np.float32).reshape(height, width)
        depth = linear_depth(buffer, c.near, c.far)
        return Frame(rgb, depth, label[0], label[1], window, (c.height, c.width))

    def _view_matrix(self, position: np.ndarray, rotation: np.ndarray) -> tuple[float, ...]:
        forward, up = rotation[:, 2], -rotation[:, 1]
        return pb.computeViewMatrix(
            position.tolist(),
            (position + forward).tolist(),
            up.tolist(),
            physicsClientId=self._world.client,
        )

    def segmentation(self) -> np.ndarray:
        """Which body each pixel of the whole image shows in the frame due now (−1: none,
        the sky beyond ``camera.far``): the renderer's own segmentation, through the lens
        where it has one; at the instant of the frame (a blurred frame smears around it).
        For labels: it renders again, and changes nothing."""
        (position, rotation), _ = self._render_poses(None)
        c, world = self.config, self._world
        with self._scene_then():
            _, _, _, _, segmentation = pb.getCameraImage(
                c.width,
                c.height,
                self._view_matrix(position, rotation),
                self._projection,
                renderer=self._renderer,
                physicsClientId=world.client,
            )
        bodies = np.asarray(segmentation, dtype=np.int32).reshape(c.height, c.width)
        if self._lens is not None:  # (outside the ideal image: none)
            bodies = cv2.remap(
                bodies.astype(np.float32), *self._lens, cv2.INTER_NEAREST, borderValue=-1
            ).astype(np.int32)
        return bodies

    @contextlib.contextmanager
    def _scene_then(self) -> Iterator[None]:
        """With a frame delivered late: the robot, its pan head and the goal where they were
        when it was taken, for the render; then the whole world back as it was, bit for bit
        (PyBullet's saved state: contacts and solver warm start included)."""
        then = self._view
        if then is None:
            yield
            return
        world = self._world
        with self._scene_saved():
            world.set_base_pose(*then.base)
            self.set_pan(then.pan)
            world.set_goal_position(*then.goal)
            yield

    @contextlib.contextmanager
    def _scene_saved(self) -> Iterator[None]:
        """The world put back as it was, bit for bit, after whatever is moved inside, and
        the head's angles with it."""
        client = self._world.client
        saved = pb.saveState(physicsClientId=client)
        head = (self._pan, self.tilt)
        try:
            yield
        finally:
            pb.restoreState(saved, physicsClientId=client)
            pb.removeState(saved, physicsClientId=client)
            self._pan, self.tilt = head

    def _window_projection(self, window: Window) -> tuple[float, ...]:
        """The projection of the whole image's frustum cut down to ``window``."""
        top, bottom, left, right = window
        k, c = self.intrinsics, self.config
        # The window's edges sit where the whole image's columns ``left`` and ``right`` and rows
        # ``top`` and ``bottom`` begin, at the same pitch: its pixel j is the whole image's
        # pixel left + j, whether a renderer samples a pixel's corner (TinyRenderer) or its
        # centre (OpenGL). Rows count down, OpenGL's y points up.
        across, down = c.near / k.fx, c.near / k.fy
        return pb.computeProjectionMatrix(
            across * (left - 0.5 * k.width),
            across * (right - 0.5 * k.width),
            down * (0.5 * k.height - bottom),
            down * (0.5 * k.height - top),
            c.near,
            c.far,
            physicsClientId=self._world.client,
        )


def _lens_maps(world: World, intrinsics: Intrinsics) -> tuple[np.ndarray, np.ndarray]:
    """For each pixel of the distorted image, the ideal pixel it shows (float32 maps for
    ``cv2.remap``), made once per world and lens."""
    key = ("lens", intrinsics)
    if key not in world.memo:
        rows, cols = np.mgrid[0 : intrinsics.height, 0 : intrinsics.width]
        points = np.column_stack([cols.ravel(), rows.ravel()]).astype(np.float64)
        ideal = intrinsics.undistort_points(points).astype(np.float32)
        shape = (intrinsics.height, intrinsics.width)
        world.memo[key] = (ideal[:, 0].reshape(shape).copy(), ideal[:, 1].reshape(shape).copy())
    maps = world.memo[key]
    assert isinstance(maps, tuple)
    return maps
