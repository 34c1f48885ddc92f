"""Obstacles as the paper models them: enclosing circles B_i, grown by the robot's radius
into C_i, seen from the robot as a range, a LOS angle and two tangent angles. Pure."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from pbtrack.config.schema import BoxObstacle, CylinderObstacle


@dataclass(frozen=True, slots=True)
class Circle:
    x: float  # centre [m]
    y: float
    radius: float  # [m]

    def grown(self, amount: float) -> Circle:
        return Circle(self.x, self.y, self.radius + amount)


@dataclass(frozen=True, slots=True)
class ObstacleView:
    """A circle C_i seen from the robot (section VII)."""

    range: float  # r_i, robot to centre [m]
    los: float  # σ_i [rad]
    radius: float  # ρ_i [m]
    beta1: float  # β_i1 = σ_i − asin(ρ_i / r_i) [rad]
    beta2: float  # β_i2 = σ_i + asin(ρ_i / r_i) [rad]
    circle: Circle

    @property
    def half_width(self) -> float:
        return 0.5 * (self.beta2 - self.beta1)


def view_of(circle: Circle, x: float, y: float) -> ObstacleView:
    """The tangent angles of a circle from (x, y); inside it, the half-plane ahead of σ_i."""
    dx, dy = circle.x - x, circle.y - y
    r = math.hypot(dx, dy)
    los = math.atan2(dy, dx)
    half = math.asin(circle.radius / r) if r > circle.radius else math.pi / 2
    return ObstacleView(r, los, circle.radius, los - half, los + half, circle)


def circles_from_geometry(
    obstacles: Sequence[CylinderObstacle | BoxObstacle],
) -> list[Circle]:
    """Circles B_i from the true obstacles (oracle mode).

    A cylinder is its own circle. A box is covered by circles along its longer side, as few
    as keep each circle's radius within the box's half-width times √2, so that a wall is
    not modelled as one huge circle.
    """
    circles = []
    for o in obstacles:
        if isinstance(o, CylinderObstacle):
            circles.append(Circle(o.x, o.y, o.radius))
            continue
        length, width = max(o.size[:2]), min(o.size[:2])
        along = o.yaw if o.size[0] >= o.size[1] else o.yaw + math.pi / 2
        count = max(1, math.ceil(length / width))
        step = length / count
        radius = math.hypot(step / 2, width / 2)
        for k in range(count):
            offset = -length / 2 + step * (k + 0.5)
            circles.append(
                Circle(o.x + offset * math.cos(along), o.y + offset * math.sin(along), radius)
            )
    return circles


def fit_circle(points: np.ndarray) -> tuple[float, float, float, float]:
    """Least-squares circle through points (n × 2): centre, radius, RMS residual [m].

    The algebraic (Kåsa) fit starts a geometric fit, which minimises the points' distances
    to the circle: the algebraic one alone shrinks circles seen over a short arc, as a lidar
    sees them. The geometric fit is MINPACK's Levenberg–Marquardt with the analytic
    Jacobian, through ``leastsq``: a quarter of ``least_squares``' cost for this small problem.
    """
    from scipy.optimize import leastsq  # here: SciPy's optimisers take 0.3 s to import

    x, y = points[:, 0], points[:, 1]
    a = np.column_stack([x, y, np.ones(len(x))])
    b = x**2 + y**2
    (p, q, s), *_ = np.linalg.lstsq(a, b, rcond=None)
    start = np.array([p / 2, q / 2, math.sqrt(max(s + (p / 2) ** 2 + (q / 2) ** 2, 1e-6))])

    def residuals(params: np.ndarray) -> np.ndarray:
        return np.hypot(x - params[0], y - params[1]) - params[2]

    def jacobian(params: np.ndarray) -> np.ndarray:
        distance = np.maximum(np.hypot(x - params[0], y - params[1]), 1e-12)
        return np.column_stack(
            [(params[0] - x) / distance, (params[1] - y) / distance, np.full(len(x), -1.0)]
        )

    cx, cy, radius = start
    if len(points) > 3:
        solution, status = leastsq(residuals, start, Dfun=jacobian)
        if status in (1, 2, 3, 4):  # MINPACK's success codes
            cx, cy, radius = solution
    residual = float(np.sqrt(np.mean(residuals(np.array([cx, cy, radius])) ** 2)))
    return float(cx), float(cy), abs(float(radius)), residual


def circles_from_points(
    points: np.ndarray,
    sensor: tuple[float, float],
    gap: float = 0.3,
    max_fit_radius: float = 2.0,
    max_segment: float = 0.5,
) -> list[Circle]:
    """Circles B_i from lidar hit points in scan order (vision mode).

    Points are split into clusters where consecutive hits are more than ``gap`` apart
    (and the scan's wrap-around is joined). Each cluster gets a least-squares circle when
    the fit is good, has a plausible radius and its centre lies beyond the points (a convex
    obstacle seen from outside); otherwise its points are cut into pieces no longer than
    ``max_segment`` and each piece gets its minimum enclosing circle (walls, box faces).
    """
    if len(points) == 0:
        return []
    jumps = np.hypot(*np.diff(points, axis=0).T) > gap
    clusters = np.split(points, np.nonzero(jumps)[0] + 1)
    if len(clusters) > 1 and math.hypot(*(clusters[0][0] - clusters[-1][-1])) <= gap:
        clusters[0] = np.vstack([clusters.pop(), clusters[0]])
    circles = []
    for cluster in clusters:
        if len(cluster) >= 5:
            cx, cy, radius, residual = fit_circle(cluster)
            nearest = float(np.min(np.hypot(cluster[:, 0] - sensor[0], cluster[:, 1] - sensor[1])))
            beyond = math.hypot(cx - sensor[0], cy - sensor[1]) > nearest
            if radius <= max_fit_radius and residual < 0.05 and beyond:
                # enclose every return: a box's corner can pass for an arc
                reach = float(np.max(np.hypot(cluster[:, 0] - cx, cluster[:, 1] - cy)))
                circles.append(Circle(cx, cy, max(radius, reach)))
                continue
        circles.extend(_enclosing_pieces(cluster, max_segment))
    return circles


def _enclosing_pieces(cluster: np.ndarray, max_segment: float) -> list[Circle]:
    steps = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(cluster, axis=0).T))])
    pieces = max(1, math.ceil(steps[-1] / max_segment))
    circles = []
    for k in range(pieces):
        part = cluster[(steps >= k * steps[-1] / pieces) & (steps <= (k + 1) * steps[-1] / pieces)]
        if len(part) == 0:
            continue
        (cx, cy), radius = cv2.minEnclosingCircle(part.astype(np.float32))
        circles.append(Circle(float(cx), float(cy), max(float(radius), 0.05)))
    return circles


def without_goal(
    circles: Sequence[Circle], goal: tuple[float, float] | None, goal_radius: float
) -> list[Circle]:
    """Drop circles that are the tracked goal's own returns."""
    if goal is None:
        return list(circles)
    return [
        c
        for c in circles
        if math.hypot(c.x - goal[0], c.y - goal[1]) > goal_radius + c.radius + 0.3
    ]
