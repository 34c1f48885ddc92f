"""The obstacle model of a tracker: circles C_i and their views, rebuilt at every lidar scan.

``oracle`` takes the circles from the true geometry; ``vision`` fits them to lidar returns
and drops the tracked goal's own returns (not those of an object seen standing still, with
``perception.association``). Either way the polar histogram (38)/(39) is
rebuilt from them at each scan.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from pbtrack import footprint
from pbtrack.config.schema import BoxObstacle, CylinderObstacle, Scenario
from pbtrack.env.types import Observation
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
from pbtrack.sensors.lidar import Scan
from pbtrack.stopwatch import Stopwatch
from pbtrack.tracker.identity import StaticObjects

ROBOT_RADIUS = footprint.RADIUS
"""Radius of the circle that encloses the robot's footprint [m]: C_i grow B_i by it."""


class ObstacleModel:
    """The tracker's model of the obstacles: circles B_i, their views C_i from the robot, and
    the polar histogram H(γ), rebuilt at each lidar scan."""

    def __init__(
        self,
        scenario: Scenario,
        stopwatch: Stopwatch | None = None,
        static: StaticObjects | None = None,
    ) -> None:
        self._watch = stopwatch or Stopwatch()
        self._static = static
        self._scenario = scenario
        self._inflate = ROBOT_RADIUS + scenario.avoidance.margin
        self._oracle: tuple[Sequence[CylinderObstacle | BoxObstacle], list[Circle]] | None = None
        self.circles: list[Circle] = []  # B_i
        self.views: list[ObstacleView] = []  # C_i seen from the robot
        self.gammas, self.histogram = polar_histogram([], 1.0, scenario.avoidance.resolution)
        self.scans = 0
        self.last_scan: Scan | None = None
        """The last lidar scan (vision mode; None under the oracle or before the first)."""
        self.fitted = False
        """Whether the last update fitted circles to a lidar scan (for their evaluation)."""

    def update(self, observation: Observation, estimate: LosEstimate | None) -> bool:
        """Rebuild at a scan tick; True when it did."""
        self.fitted = False
        if not observation.scan_due:
            return False
        self.scans += 1
        self._watch.lap("guidance")  # what ran before this scan
        x, y = observation.odometry.x, observation.odometry.y
        if observation.oracle is not None:
            self.circles = self._oracle_circles(observation.oracle.obstacles)
        else:
            assert observation.lidar is not None
            scan = self.last_scan = observation.lidar.scan()
            self._watch.lap("lidar")
            goal = None
            if estimate is not None:
                goal = (
                    x + estimate.range * math.cos(estimate.los),
                    y + estimate.range * math.sin(estimate.los),
                )
            points = scan.points()
            fitted = circles_from_points(points, (float(scan.origin[0]), float(scan.origin[1])))
            self.circles = without_goal(fitted, goal, self._scenario.goal.radius)
            static = self._static
            if static is not None and goal is not None:
                static.observe(observation.t, fitted, goal)
            if static is not None and len(self.circles) < len(fitted):
                # what stood still is no goal, wherever the estimate is: still an obstacle
                self.circles += [
                    c for c in fitted if c not in self.circles and static.holds(c.x, c.y)
                ]
            self.fitted = True
            self._watch.lap("obstacles")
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

    def _oracle_circles(self, obstacles: Sequence[CylinderObstacle | BoxObstacle]) -> list[Circle]:
        """The true geometry's circles, made once per episode."""
        if self._oracle is None or self._oracle[0] is not obstacles:
            self._oracle = (obstacles, circles_from_geometry(obstacles))
        return self._oracle[1]
