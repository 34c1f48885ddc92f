"""Checks of simulated runs against the paper's closed forms."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from pbtrack.guidance.closed_form import los_at_capture_radius, stable_equilibrium_los


def pn_phase(trajectory: dict[str, np.ndarray]) -> np.ndarray:
    """Boolean mask of the ticks under PN (after any heading regulation)."""
    return trajectory["mode"] == "navigate"


def closed_form_curve(
    goal_x: float, goal_y: float, range0: float, los0: float, nav_constant: float, c: float
) -> np.ndarray:
    """Points [m] of the PN path to a stationary goal predicted by (31), start to goal.

    ``φ = Kσ + c`` runs from φ0 to the stable equilibrium; it is sampled densely near the
    equilibrium, where r(σ) is steep (r ∝ |φ − 2mπ|^(1/K)).
    """
    k = nav_constant - 1.0
    los_end = stable_equilibrium_los(los0, nav_constant, c)
    fraction = np.unique(
        np.concatenate([np.linspace(0.0, 1.0, 20_001), np.geomspace(1e-80, 1.0, 40_001)])
    )[::-1]  # 1 (the start) down to 0 (the goal)
    if k == 0.0:  # pure pursuit: the straight line to the goal
        los, ranges = np.full_like(fraction, los0), range0 * fraction
    else:
        # (31) in φ = Kσ + c, measured from the equilibrium (δ = φ − 2mπ), so that the
        # samples stay exact however close they come to it.
        delta0 = k * (los0 - los_end)
        delta = delta0 * fraction
        los = los_end + delta / k
        ranges = range0 * np.power(np.sin(delta) / math.sin(delta0), 1.0 / k)
    return np.column_stack([goal_x - ranges * np.cos(los), goal_y - ranges * np.sin(los)])


def closed_form_deviation(trajectory: dict[str, np.ndarray]) -> float:
    """Largest distance from the simulated path to the path of (31), as a fraction of r0.

    For a stationary goal and N > 1, over the PN phase; r0, σ0 and c are taken where PN
    starts. The distance is measured in the plane (nearest point of the predicted curve),
    not as |r − r(σ)| at equal σ: near the stable equilibrium r(σ) is so steep that a LOS
    error of 1e-9 rad would read as metres of range there.
    """
    mask = pn_phase(trajectory)
    if not mask.any():
        raise ValueError("the run has no PN phase")
    first = int(np.argmax(mask))
    goal_x, goal_y = float(trajectory["goal_x"][first]), float(trajectory["goal_y"][first])
    range0 = float(trajectory["range_true"][first])
    curve = closed_form_curve(
        goal_x,
        goal_y,
        range0,
        float(trajectory["los_true"][first]),
        float(trajectory["N"][first]),
        float(trajectory["c"][first]),
    )
    points = np.column_stack([trajectory["robot_x"][mask], trajectory["robot_y"][mask]])
    return float(np.max(distance_to_polyline(points, curve)) / range0)


def distance_to_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance [m] from each point (n × 2) to a densely sampled polyline (m × 2).

    The nearest vertex is found with a k-d tree; the distance is then taken to the two
    segments that meet there, so sparse sampling does not inflate it.
    """
    _, nearest = cKDTree(polyline).query(points)
    best = np.full(len(points), np.inf)
    for offset in (-1, 0):
        start = np.clip(nearest + offset, 0, len(polyline) - 2)
        a, b = polyline[start], polyline[start + 1]
        seg = b - a
        length2 = np.einsum("ij,ij->i", seg, seg)
        u = np.einsum("ij,ij->i", points - a, seg) / np.where(length2 > 0, length2, 1.0)
        foot = a + np.clip(u, 0.0, 1.0)[:, None] * seg
        best = np.minimum(best, np.hypot(*(points - foot).T))
    return best


def pn_start(trajectory: dict[str, np.ndarray]) -> tuple[float, float, float, float]:
    """(σ0 [rad], r0 [m], N, c) at the first tick of the PN phase."""
    mask = pn_phase(trajectory)
    if not mask.any():
        raise ValueError("the run has no PN phase")
    first = int(np.argmax(mask))
    return tuple(float(trajectory[k][first]) for k in ("los_true", "range_true", "N", "c"))


def predicted_final_los(trajectory: dict[str, np.ndarray]) -> float:
    """The stable equilibrium LOS angle [rad] predicted from the start of the PN phase."""
    los0, _, nav_constant, c = pn_start(trajectory)
    return stable_equilibrium_los(los0, nav_constant, c)


def predicted_los_at_capture(trajectory: dict[str, np.ndarray], radius: float) -> float:
    """The LOS angle [rad] at which (31), from the start of the PN phase, reaches ``radius``."""
    los0, range0, nav_constant, c = pn_start(trajectory)
    return los_at_capture_radius(los0, range0, nav_constant, c, radius)


def distance_to_path(trajectory: dict[str, np.ndarray], px: float, py: float) -> float:
    """Shortest distance [m] from point (px, py) to the robot's path (as line segments)."""
    path = np.column_stack([trajectory["robot_x"], trajectory["robot_y"]])
    if len(path) == 1:
        return float(np.hypot(*(path[0] - (px, py))))
    return float(distance_to_polyline(np.array([[px, py]]), path)[0])


def arc_length(trajectory: dict[str, np.ndarray]) -> np.ndarray:
    """Distance travelled by the robot up to each tick [m]."""
    steps = np.hypot(np.diff(trajectory["robot_x"]), np.diff(trajectory["robot_y"]))
    return np.concatenate([[0.0], np.cumsum(steps)])


def path_deviation(
    a: dict[str, np.ndarray], b: dict[str, np.ndarray], samples: int = 2000
) -> float:
    """Largest distance [m] between two robot paths at equal arc length.

    Both paths are resampled at the same distances travelled, over the length they share.
    """
    s_a, s_b = arc_length(a), arc_length(b)
    s = np.linspace(0.0, min(s_a[-1], s_b[-1]), samples)
    gap = np.hypot(
        np.interp(s, s_a, a["robot_x"]) - np.interp(s, s_b, b["robot_x"]),
        np.interp(s, s_a, a["robot_y"]) - np.interp(s, s_b, b["robot_y"]),
    )
    return float(np.max(gap))
