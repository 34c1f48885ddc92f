"""The top view of a chase, drawn frame by frame: robot, goal, obstacles and their paths,
framed so that everything drawn stays in the picture.

The frame starts around the robot's and the goal's starts and the obstacles, and widens
whenever the robot or the goal comes within a margin of its edge; it never narrows, so the
last frame of a video frames the whole chase. Over it: a metric grid, a scale bar, a legend,
the time, the guidance mode, the range, the line of sight to the goal beside the one to
where the tracker believes it is, the camera's field of view out to the camera's reach, and
(under vision) the obstacle circles fitted to the lidar beside the true obstacles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from pbtrack import footprint
from pbtrack.actuation.base import BaseState
from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
from pbtrack.env.placement import scenario_obstacles
from pbtrack.goal.motion import GoalState
from pbtrack.output import style
from pbtrack.output.draw import (
    WHITE,
    dashed_line,
    nice_step,
    polylines_finite,
    spans,
    text,
    text_width,
)
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.obstacles import Circle

HEADER, FOOTER = 26, 52  # [px] above and below the map
MARGIN = 1.5  # [m] kept between anything drawn and the map's edge
MIN_SPAN = 8.0  # [m] the narrowest view

ROBOT, GOAL, TRUTH = style.rgb(style.ROBOT), style.rgb(style.GOAL), style.rgb(style.TRUTH)
ESTIMATE, FITTED = style.rgb(style.ESTIMATE), style.rgb(style.FITTED)
OBSTACLE, FOV = style.rgb(style.OBSTACLE), style.rgb(style.FIELD_OF_VIEW)
DECOY = style.rgb(style.DECOY)
PAPER, GRID, LABEL, BAND = (250, 250, 250), (226, 226, 226), (120, 120, 120), (44, 44, 48)


def camera_reach(scenario: Scenario) -> float:
    """How far the camera can find the goal [m]: where the goal's disc shrinks to the
    detector's smallest blob, ``perception.min_area`` = π (f R / d)², or the far plane if
    nearer."""
    camera = scenario.camera
    focal = 0.5 * camera.width / math.tan(0.5 * camera.hfov)
    blob = math.sqrt(scenario.perception.min_area / math.pi)  # its radius [px]
    return min(camera.far, focal * scenario.goal.radius / blob)


def estimated_goal(
    estimate: LosEstimate | None, odometry: BaseState, state: BaseState
) -> tuple[float, float] | None:
    """Where the tracker believes the goal is, in the true world: σ̂ and r̂ taken relative to
    the robot as it believes itself to be, around its true pose."""
    if estimate is None:
        return None
    bearing = estimate.los - odometry.yaw + state.yaw
    return (
        state.x + estimate.range * math.cos(bearing),
        state.y + estimate.range * math.sin(bearing),
    )


class TopDown:
    """The top view; ``record`` each instant of the paths, ``draw`` a frame of it."""

    def __init__(self, scenario: Scenario, size: int = 480) -> None:
        self.side = size  # the map's width and height [px]
        self.shape = (HEADER + size + FOOTER, size, 3)
        self._obstacles = scenario_obstacles(scenario)  # a random field's too
        self._hfov = scenario.camera.hfov
        self._reach = camera_reach(scenario)
        self._goal_radius = scenario.goal.radius
        self._goal_color = style.rgb(tuple(scenario.goal.color))
        self._fits = scenario.perception.mode == "vision" and bool(self._obstacles)
        self._believes = scenario.robot.odometry_noise is not None  # a believed pose apart
        points = [(scenario.robot.x, scenario.robot.y), (scenario.goal.x, scenario.goal.y)]
        lo = np.min(points, axis=0) - MARGIN
        hi = np.max(points, axis=0) + MARGIN
        for o in self._obstacles:
            extent = o.radius if isinstance(o, CylinderObstacle) else 0.5 * math.hypot(*o.size[:2])
            lo = np.minimum(lo, (o.x - extent - MARGIN, o.y - extent - MARGIN))
            hi = np.maximum(hi, (o.x + extent + MARGIN, o.y + extent + MARGIN))
        self._robot: list[tuple[float, float]] = []
        self._goal: list[tuple[float, float]] = []
        self._decoys: list[list[tuple[float, float]]] = []  # each decoy's path
        decoys = scenario.world.decoys
        self._has_decoys = decoys is not None
        self._decoy_radius = scenario.goal.radius
        if decoys is not None and decoys.radius != "goal":
            self._decoy_radius = decoys.radius
        self._decoy_color = self._goal_color
        if decoys is not None and decoys.color != "goal":
            self._decoy_color = style.rgb(tuple(decoys.color))
        self._modes: list[tuple[int, str]] = []  # (first index, mode) of each stretch
        self._frame(lo, hi)

    # -- framing ----------------------------------------------------------------------------
    def _frame(self, lo: np.ndarray, hi: np.ndarray) -> None:
        """Show at least [lo, hi] (world, m), centred, at one scale on both axes."""
        span = max(float(np.max(hi - lo)), MIN_SPAN)
        self._lo = (lo + hi) / 2.0 - span / 2.0
        self._span = span
        self.scale = self.side / span  # [px/m]
        self._shapes = self._obstacle_shapes()
        self._background = self._draw_background()

    def _keep_in(self, x: float, y: float, margin: float) -> None:
        """Widen the frame if (x, y) comes within ``margin`` [m] of its edge."""
        lo, hi = self._lo, self._lo + self._span
        if lo[0] + margin <= x <= hi[0] - margin and lo[1] + margin <= y <= hi[1] - margin:
            return
        if not (math.isfinite(x) and math.isfinite(y)):
            return
        grow = margin + 0.05 * self._span  # a little more than needed: fewer reframings
        point = np.array([x, y])
        self._frame(np.minimum(lo, point - grow), np.maximum(hi, point + grow))

    def to_pixels(self, xy: np.ndarray) -> np.ndarray:
        """World points (n × 2) [m] to the map's pixels (u, v) [px], floats."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        u = (xy[:, 0] - self._lo[0]) * self.scale
        return np.column_stack((u, self.side - (xy[:, 1] - self._lo[1]) * self.scale))

    def _px(self, x: float, y: float) -> tuple[int, int]:
        u, v = self.to_pixels(np.array([x, y]))[0]
        return round(float(np.clip(u, -1e5, 1e5))), round(float(np.clip(v, -1e5, 1e5)))

    def paths(self) -> tuple[np.ndarray, np.ndarray]:
        """The robot's and the goal's recorded positions (n × 2) [m]."""
        return np.array(self._robot).reshape(-1, 2), np.array(self._goal).reshape(-1, 2)

    # -- recording and drawing ---------------------------------------------------------------
    def record(
        self,
        state: BaseState,
        goal: GoalState,
        mode: str = "navigate",
        decoys: Sequence[GoalState] = (),
    ) -> None:
        """Add an instant to the robot's, the goal's and the decoys' paths, without drawing."""
        if not self._modes or self._modes[-1][1] != mode:
            self._modes.append((len(self._robot), mode))
        self._robot.append((state.x, state.y))
        self._goal.append((goal.x, goal.y))
        self._keep_in(state.x, state.y, MARGIN)
        self._keep_in(goal.x, goal.y, MARGIN)
        if not self._decoys:
            self._decoys = [[] for _ in decoys]
        for path, decoy in zip(self._decoys, decoys, strict=True):
            path.append((decoy.x, decoy.y))
            self._keep_in(decoy.x, decoy.y, MARGIN)

    def draw(
        self,
        state: BaseState,
        goal: GoalState,
        pan: float,
        estimate: tuple[float, float] | None,
        t: float,
        mode: str,
        circles: Sequence[Circle] = (),
        believed: BaseState | None = None,
    ) -> np.ndarray:
        """The view now, with the paths recorded so far; ``estimate`` is where the tracker
        believes the goal is (world, m; see :func:`estimated_goal`), ``believed`` where the
        robot believes itself to be (dead-reckoned odometry: drawn as an outline)."""
        if estimate is not None:  # what is drawn stays in the picture: the estimate too
            self._keep_in(*estimate, 0.5)
        for c in circles:
            self._keep_in(c.x, c.y, c.radius + 0.3)
        image = self._background.copy()
        world = image[HEADER : HEADER + self.side]  # a view: drawing is clipped to the map
        self._draw_field_of_view(world, state, pan)
        for pixels, color in self._shapes:  # over the field of view: in their own colours
            cv2.fillPoly(world, [pixels], color, cv2.LINE_AA)
        self._draw_paths(world)
        for c in circles:
            radius = max(1, round(c.radius * self.scale))
            cv2.circle(world, self._px(c.x, c.y), radius, FITTED, 1, cv2.LINE_AA)
        robot, target = self._px(state.x, state.y), self._px(goal.x, goal.y)
        cv2.line(world, robot, target, TRUTH, 1, cv2.LINE_AA)
        if estimate is not None:
            guess = self._px(*estimate)
            dashed_line(world, robot, guess, ESTIMATE, 2)
            cv2.drawMarker(world, guess, ESTIMATE, cv2.MARKER_TILTED_CROSS, 12, 2, cv2.LINE_AA)
        self._draw_decoys(world)
        radius = max(3, round(self._goal_radius * self.scale))
        cv2.circle(world, target, radius, self._goal_color, -1, cv2.LINE_AA)
        cv2.circle(world, target, radius, TRUTH, 1, cv2.LINE_AA)
        self._draw_robot(world, state)
        if believed is not None and self._believes:
            self._keep_in(believed.x, believed.y, MARGIN)
            self._draw_robot(world, believed, outline=True)
        self._draw_header(image, t, mode, math.hypot(goal.x - state.x, goal.y - state.y))
        return image

    def _draw_field_of_view(self, world: np.ndarray, state: BaseState, pan: float) -> None:
        heading = state.yaw + pan
        arc = heading + np.linspace(-self._hfov / 2, self._hfov / 2, 16)
        reach = self._reach
        points = [(state.x, state.y)] + [
            (state.x + reach * math.cos(a), state.y + reach * math.sin(a)) for a in arc
        ]
        wedge = np.round(np.clip(self.to_pixels(np.array(points)), -1e5, 1e5)).astype(np.int32)
        x0, y0 = np.clip(wedge.min(axis=0) - 1, 0, self.side)
        x1, y1 = np.clip(wedge.max(axis=0) + 2, 0, self.side)
        if x0 >= x1 or y0 >= y1:
            return
        under = world[y0:y1, x0:x1]  # blend only where the wedge can be
        overlay = under.copy()
        cv2.fillPoly(overlay, [wedge - (x0, y0)], FOV, cv2.LINE_AA)
        under[:] = cv2.addWeighted(overlay, 0.35, under, 0.65, 0)

    def _draw_decoys(self, world: np.ndarray) -> None:
        """Each decoy where it was last recorded, ringed in the decoys' colour (it has the
        goal's own by default), and its path dotted."""
        radius = max(3, round(self._decoy_radius * self.scale))
        for path in self._decoys:
            if not path:
                continue
            pixels = self.to_pixels(np.array(path))
            for u, v in pixels[::4]:
                cv2.circle(world, (round(u), round(v)), 1, DECOY, -1, cv2.LINE_AA)
            where = self._px(*path[-1])
            cv2.circle(world, where, radius, self._decoy_color, -1, cv2.LINE_AA)
            cv2.circle(world, where, radius + 2, DECOY, 2, cv2.LINE_AA)

    def _draw_paths(self, world: np.ndarray) -> None:
        robot, goal = self.paths()
        if len(goal):
            polylines_finite(world, self.to_pixels(goal), GOAL, 1)
        if not len(robot):
            return
        pixels = self.to_pixels(robot)
        ends = [start for start, _ in self._modes[1:]] + [len(robot)]
        for (start, mode), end in zip(self._modes, ends, strict=True):
            polylines_finite(world, pixels[start : end + 1], style.mode_rgb(mode), 2)

    def _draw_robot(self, world: np.ndarray, state: BaseState, outline: bool = False) -> None:
        grow = max(1.0, 14.0 / (footprint.LENGTH * self.scale))  # at least 14 px long
        size = (grow * footprint.LENGTH, grow * footprint.WIDTH)
        body = ((state.x, state.y), size, math.degrees(state.yaw))
        corners = np.array([self._px(*c) for c in cv2.boxPoints(body)], np.int32)
        if outline:
            cv2.polylines(world, [corners], True, ROBOT, 2, cv2.LINE_AA)
            return
        cv2.fillPoly(world, [corners], ROBOT, cv2.LINE_AA)
        cv2.polylines(world, [corners], True, TRUTH, 1, cv2.LINE_AA)
        reach = 0.8 * grow
        nose = (state.x + reach * math.cos(state.yaw), state.y + reach * math.sin(state.yaw))
        cv2.line(world, self._px(state.x, state.y), self._px(*nose), TRUTH, 2, cv2.LINE_AA)

    def _draw_header(self, image: np.ndarray, t: float, mode: str, distance: float) -> None:
        x = text(image, f"t = {t:6.2f} s", (8, 18), 0.5)
        tag = mode.upper()
        left = x + 14
        width = text_width(tag, 0.45)
        cv2.rectangle(image, (left, 5), (left + width + 10, 21), style.mode_rgb(mode), -1)
        text(image, tag, (left + 5, 18), 0.45)
        words = f"range {distance:5.2f} m"
        text(image, words, (self.side - 8 - text_width(words, 0.5), 18), 0.5)

    # -- the parts that change only when the frame does --------------------------------------
    def _draw_background(self) -> np.ndarray:
        image = np.empty(self.shape, np.uint8)
        image[:] = BAND
        world = image[HEADER : HEADER + self.side]
        world[:] = PAPER
        self._draw_grid(world)
        self._draw_scale_bar(world)
        self._draw_legend(image[HEADER + self.side :])
        return image

    def _obstacle_shapes(self) -> list[tuple[np.ndarray, tuple[int, int, int]]]:
        """Each obstacle's outline in the map's pixels, with its own colour."""
        shapes = []
        for o in self._obstacles:
            if isinstance(o, CylinderObstacle):
                angles = np.linspace(0.0, 2 * math.pi, 24, endpoint=False)
                ring = np.column_stack(
                    (o.x + o.radius * np.cos(angles), o.y + o.radius * np.sin(angles))
                )
            elif isinstance(o, BoxObstacle):
                ring = cv2.boxPoints(((o.x, o.y), (o.size[0], o.size[1]), math.degrees(o.yaw)))
            else:
                continue
            pixels = np.round(np.clip(self.to_pixels(ring), -1e5, 1e5)).astype(np.int32)
            shapes.append((pixels, style.rgb(tuple(o.color))))
        return shapes

    def _draw_grid(self, world: np.ndarray) -> None:
        step = nice_step(self._span)
        for axis in (0, 1):
            value = math.ceil(self._lo[axis] / step) * step
            while value <= self._lo[axis] + self._span:
                if axis == 0:
                    u = self._px(value, 0.0)[0]
                    cv2.line(world, (u, 0), (u, self.side), GRID, 1)
                    words = f"{value:g}"
                    left = min(u + 2, self.side - 2 - text_width(words, 0.33))
                    text(world, words, (left, self.side - 4), 0.33, LABEL)
                else:
                    v = self._px(0.0, value)[1]
                    cv2.line(world, (0, v), (self.side, v), GRID, 1)
                    if v < self.side - 16:  # not on the x axis' labels
                        text(world, f"{value:g}", (2, v - 3), 0.33, LABEL)
                value += step

    def _draw_scale_bar(self, world: np.ndarray) -> None:
        length = nice_step(self._span, 5)
        pixels = round(length * self.scale)
        right, base = self.side - 12, self.side - 26  # above the grid's labels
        cv2.rectangle(world, (right - pixels - 6, base - 16), (right + 6, base + 6), PAPER, -1)
        cv2.line(world, (right - pixels, base), (right, base), TRUTH, 2)
        for end in (right - pixels, right):
            cv2.line(world, (end, base - 4), (end, base + 4), TRUTH, 1)
        words = f"{length:g} m"
        middle = right - pixels // 2 - text_width(words, 0.4) // 2
        text(world, words, (middle, base - 6), 0.4, TRUTH)

    def _draw_legend(self, band: np.ndarray) -> None:
        scale, x = 0.38, 8
        rows = (14, 30, 46)
        cv2.rectangle(band, (x, rows[0] - 7), (x + 12, rows[0] + 1), ROBOT, -1)
        x = text(band, "robot", (x + 16, rows[0]), scale) + 12
        cv2.circle(band, (x + 5, rows[0] - 3), 5, self._goal_color, -1, cv2.LINE_AA)
        x = text(band, "goal", (x + 14, rows[0]), scale) + 12
        cv2.line(band, (x, rows[0] - 3), (x + 16, rows[0] - 3), GOAL, 1, cv2.LINE_AA)
        x = text(band, "goal's path", (x + 20, rows[0]), scale) + 12
        cv2.line(band, (x, rows[0] - 3), (x + 16, rows[0] - 3), (200, 200, 200), 1)
        x = text(band, "LOS", (x + 20, rows[0]), scale) + 12
        dashed_line(band, (x, rows[0] - 3), (x + 18, rows[0] - 3), ESTIMATE, 2, 5.0)
        x = text(band, "estimated LOS", (x + 22, rows[0]), scale) + 12
        x = 8
        cv2.rectangle(band, (x, rows[1] - 7), (x + 12, rows[1] + 1), FOV, -1)
        x = text(band, "camera view", (x + 16, rows[1]), scale) + 12
        swatch = self._shapes[0][1] if self._obstacles else OBSTACLE
        cv2.circle(band, (x + 5, rows[1] - 3), 5, swatch, -1, cv2.LINE_AA)
        x = text(band, "obstacle", (x + 14, rows[1]), scale) + 12
        if self._fits:
            cv2.circle(band, (x + 5, rows[1] - 3), 5, FITTED, 1, cv2.LINE_AA)
            x = text(band, "lidar fit", (x + 14, rows[1]), scale) + 12
        if self._believes:
            cv2.rectangle(band, (x, rows[1] - 8), (x + 12, rows[1] + 1), ROBOT, 2)
            x = text(band, "believed pose", (x + 16, rows[1]), scale) + 12
        if self._has_decoys:
            cv2.circle(band, (x + 5, rows[1] - 3), 5, self._decoy_color, -1, cv2.LINE_AA)
            cv2.circle(band, (x + 5, rows[1] - 3), 6, DECOY, 1, cv2.LINE_AA)
            x = text(band, "decoy", (x + 14, rows[1]), scale) + 12
        pieces = [("robot's path by mode:", WHITE)]
        pieces += [(f"  {mode}", style.mode_rgb(mode, light=True)) for mode in style.MODE_COLORS]
        spans(band, pieces, (8, rows[2]), scale)
