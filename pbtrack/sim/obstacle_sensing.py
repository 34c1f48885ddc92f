"""Obstacle sensing for one run: circles C_i and their views, rebuilt at every lidar scan.

``oracle`` takes the circles from the true geometry; ``vision`` fits them to lidar returns
and drops the tracked goal's own returns. Either way the polar histogram (38)/(39) is
rebuilt from them at each scan.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
from pbtrack.guidance.histogram import polar_histogram
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.obstacles import (
    Circle,
    ObstacleView,
    circles_from_geometry,
    circles_from_points,
    view_of,
    without_goal,
)
from pbtrack.sensors.lidar import Lidar
from pbtrack.sim.stopwatch import Stopwatch
from pbtrack.world import World

ROBOT_RADIUS = math.hypot(0.99 / 2, 0.67 / 2)
"""Radius of the circle that encloses the robot's footprint [m]: C_i grow B_i by it."""


class ObstacleSensing:
    def __init__(
        self,
        world: World,
        scenario: Scenario,
        obstacles: Sequence[CylinderObstacle | BoxObstacle],
        rng: np.random.Generator,
        stopwatch: Stopwatch | None = None,
    ) -> None:
        self._watch = stopwatch or Stopwatch()
        self._scenario = scenario
        self._vision = scenario.perception.mode == "vision"
        self._every = scenario.world.control_hz // scenario.lidar.rate_hz
        self._inflate = ROBOT_RADIUS + scenario.avoidance.margin
        self._true = obstacles
        self._lidar = Lidar(world, scenario.lidar, rng) if self._vision else None
        self._oracle_circles = circles_from_geometry(obstacles)
        self.circles: list[Circle] = []  # B_i
        self.views: list[ObstacleView] = []  # C_i seen from the robot
        self.gammas, self.histogram = polar_histogram([], 1.0, scenario.avoidance.resolution)
        self.fit_errors: list[tuple[float, float]] = []  # (centre, radius) error per fit [m]
        self.scans = 0

    def update(self, tick: int, x: float, y: float, estimate: LosEstimate | None) -> bool:
        """Rebuild at a scan tick; True when it did."""
        if tick % self._every:
            return False
        self.scans += 1
        self._watch.lap("guidance")  # what ran before this scan
        if self._lidar is None:
            self.circles = self._oracle_circles
        else:
            scan = self._lidar.scan()
            self._watch.lap("lidar")
            goal = None
            if estimate is not None:
                goal = (
                    x + estimate.range * math.cos(estimate.los),
                    y + estimate.range * math.sin(estimate.los),
                )
            points = scan.points()
            self.circles = without_goal(
                circles_from_points(points, (float(scan.origin[0]), float(scan.origin[1]))),
                goal,
                self._scenario.goal.radius,
            )
            self._watch.lap("obstacles")
            self._record_fit_errors(x, y)
            self._watch.lap("evaluation")
        view_range = self._scenario.lidar.range
        self.views = [
            view_of(c.grown(self._inflate), x, y)
            for c in self.circles
            if math.hypot(c.x - x, c.y - y) - c.radius <= view_range
        ]
        self.gammas, self.histogram = polar_histogram(
            self.views, view_range, self._scenario.avoidance.resolution
        )
        self._watch.lap("obstacles")
        return True

    def _record_fit_errors(self, x: float, y: float) -> None:
        """Fitted circles against the true cylinders they stand for (within 6 m)."""
        for o in self._true:
            if not isinstance(o, CylinderObstacle) or math.hypot(o.x - x, o.y - y) > 6.0:
                continue
            fits = [c for c in self.circles if math.hypot(c.x - o.x, c.y - o.y) < o.radius + 0.5]
            if fits:
                best = min(fits, key=lambda c: math.hypot(c.x - o.x, c.y - o.y))
                self.fit_errors.append(
                    (math.hypot(best.x - o.x, best.y - o.y), best.radius - o.radius)
                )

    def fit_metrics(self) -> dict[str, float | None]:
        if not self.fit_errors:
            return {"circle_fit_centre_rmse": None, "circle_fit_radius_rmse": None}
        errors = np.array(self.fit_errors)
        return {
            "circle_fit_centre_rmse": float(np.sqrt(np.mean(errors[:, 0] ** 2))),
            "circle_fit_radius_rmse": float(np.sqrt(np.mean(errors[:, 1] ** 2))),
        }
