"""Run metrics from the recorded trajectory."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np


def _finite_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def compute_metrics(
    trajectory: dict[str, np.ndarray],
    *,
    end_reason: str,
    collisions: int,
    wall_time: float,
    pn_start_time: float | None,
    c_at_pn_start: float | None,
    frames: dict[str, np.ndarray] | None = None,
) -> dict[str, Any]:
    """The metrics of ``metrics.json``. Angles in radians unless the key says ``_deg``."""
    t = trajectory["t"]
    sim_time = float(t[-1]) if len(t) else 0.0
    dx = np.diff(trajectory["robot_x"])
    dy = np.diff(trajectory["robot_y"])
    captured = end_reason == "captured"
    perception = _oracle_perception() if frames is None else vision_metrics(trajectory, frames)
    if "odom_x" in trajectory:  # robot.odometry_noise
        perception |= odometry_metrics(trajectory, frames)
    return {
        "captured": captured,
        "end_reason": end_reason,
        "capture_time": sim_time if captured else None,
        "sim_time": sim_time,
        "ticks": len(t),
        "min_range": float(np.min(trajectory["range_true"])),
        "final_range": float(trajectory["range_true"][-1]),
        "path_length": float(np.sum(np.hypot(dx, dy))),
        "collisions": collisions,
        "min_clearance": _finite_or_none(float(np.min(trajectory["min_clearance"]))),
        **perception,
        **search_metrics(trajectory),
        "final_los": float(trajectory["los_true"][-1]),
        "final_los_deg": math.degrees(float(trajectory["los_true"][-1])),
        "pn_start_time": pn_start_time,
        "c_at_pn_start": c_at_pn_start,
        "wall_time_s": wall_time,
        "realtime_factor": sim_time / wall_time if wall_time > 0 else None,
    }


def search_metrics(trajectory: dict[str, np.ndarray]) -> dict[str, Any]:
    """How often the goal was lost and looked for: ``searches`` (entries into the search
    mode), ``reacquisitions`` (searches that ended with the goal found again, before the
    episode ended) and ``time_in_search`` [s]."""
    searching = np.asarray(trajectory["mode"]) == "search"
    if len(searching) < 2:
        return {"searches": 0, "reacquisitions": 0, "time_in_search": 0.0}
    edges = np.diff(searching.astype(np.int8))
    dt = float(trajectory["t"][1] - trajectory["t"][0])
    return {
        "searches": int(np.sum(edges == 1) + searching[0]),
        "reacquisitions": int(np.sum(edges == -1)),
        "time_in_search": float(np.sum(searching[1:])) * dt,
    }


def _oracle_perception() -> dict[str, Any]:
    return {
        "los_rmse_all_deg": 0.0,
        "los_rmse_in_view_deg": 0.0,
        "detection_rate": 1.0,
        "tracking_rate": 1.0,
        "wrong_target_fraction": 0.0,
    }


VISION_MIN_RANGE = 2.0
"""LOS accuracy and detection rate are measured while the goal is farther than this [m]."""


def vision_metrics(
    trajectory: dict[str, np.ndarray], frames: dict[str, np.ndarray]
) -> dict[str, Any]:
    """How well vision saw the goal, against ground truth.

    - ``los_rmse_all_deg``: the LOS estimate's error at every control tick from the first
      sighting to the end, the goal in view or not (a tracker locked on a look-alike, or
      lost, pays for it), while the goal is farther than :data:`VISION_MIN_RANGE`.
    - ``los_rmse_in_view_deg``, ``los_p95_deg``, the LOS-rate and range errors and
      ``detection_rate``: over the camera frames in which the goal was visible (in the image
      and not hidden) and farther than :data:`VISION_MIN_RANGE`.
    - ``tracking_rate``: the share of all frames with the goal visible and the accepted
      detection on it (EVT-Bench's TR); ``wrong_target_fraction``: the share of accepted
      detections not on the goal; ``false_detections``: their count.
    - The longest time without a detection on the goal, and the mean share of the image
      rendered for detection per frame (``camera.render_window``).
    """
    rows, visible, far, judged, los_error = _judged_frames(trajectory, frames)
    n = len(rows)
    good = frames["accepted"][:n] > 0.5
    false = frames["false_detection"][:n] > 0.5
    on_goal = good & ~false
    rate_error = (trajectory["los_rate_est"] - trajectory["los_rate_true"])[rows]
    range_error = (trajectory["range_est"] - trajectory["range_true"])[rows]

    def rms(values: np.ndarray) -> float | None:
        return float(np.sqrt(np.mean(values**2))) if len(values) else None

    def share(part: np.ndarray, whole: np.ndarray) -> float | None:
        return float(np.sum(part & whole) / np.sum(whole)) if whole.any() else None

    gaps = np.diff(np.concatenate([[0.0], frames["t"][:n][on_goal], [trajectory["t"][-1]]]))
    los_rmse = rms(los_error[judged])
    los_rmse_all = rms(_every_tick_los_error(trajectory))
    return {
        "los_rmse_all_deg": None if los_rmse_all is None else math.degrees(los_rmse_all),
        "los_rmse_in_view_deg": None if los_rmse is None else math.degrees(los_rmse),
        "los_p95_deg": math.degrees(float(np.percentile(los_error[judged], 95)))
        if judged.any()
        else None,
        "los_rate_rmse_deg_s": None
        if not judged.any()
        else math.degrees(rms(rate_error[judged]) or 0.0),
        "range_rmse": rms(range_error[judged]),
        "detection_rate": share(on_goal, visible & far),
        "tracking_rate": share(on_goal & visible, np.ones(n, bool)),
        "wrong_target_fraction": share(false, good),
        "false_detections": int(np.sum(false)),
        "frames": n,
        "frames_visible": int(np.sum(visible)),
        "longest_loss_s": float(np.max(gaps)) if len(gaps) else None,
        "render_fraction": float(np.mean(frames["rendered"][:n])) if n else None,
    }


def odometry_metrics(
    trajectory: dict[str, np.ndarray], frames: dict[str, np.ndarray] | None
) -> dict[str, Any]:
    """How far the odometry drifted from the truth: its position error [m] and yaw error [°],
    RMS over the run and at its end; and, under vision, ``bearing_rmse_deg``: the LOS error
    relative to the robot's heading (the estimate against the odometry's yaw, the truth
    against the true yaw) over the frames that ``los_rmse_in_view_deg`` judges. The LOS
    errors compare the estimate, made in the odometry's world, to the true LOS: they hold the
    odometry's heading error too; the bearing error is perception's alone."""
    position = np.hypot(
        trajectory["odom_x"] - trajectory["robot_x"], trajectory["odom_y"] - trajectory["robot_y"]
    )
    yaw = trajectory["odom_yaw"] - trajectory["robot_yaw"]
    out: dict[str, Any] = {
        "odometry_position_rmse": float(np.sqrt(np.mean(position**2))),
        "odometry_final_position_error": float(position[-1]),
        "odometry_yaw_rmse_deg": math.degrees(float(np.sqrt(np.mean(yaw**2)))),
        "odometry_final_yaw_error_deg": math.degrees(float(yaw[-1])),
    }
    if frames is not None:
        rows, _, _, judged, _ = _judged_frames(trajectory, frames)
        bearing = (trajectory["los_est"] - trajectory["odom_yaw"]) - (
            trajectory["los_true"] - trajectory["robot_yaw"]
        )
        error = np.angle(np.exp(1j * bearing[rows][judged]))
        out["bearing_rmse_deg"] = (
            math.degrees(float(np.sqrt(np.mean(error**2)))) if len(error) else None
        )
    return out


def _every_tick_los_error(trajectory: dict[str, np.ndarray]) -> np.ndarray:
    """|LOS error| [rad] at every control tick from the first with an estimate on, while the
    goal is more than :data:`VISION_MIN_RANGE` away: the error PN flies on, between frames
    and out of view too."""
    estimate = trajectory["los_est"]
    seen = np.isfinite(estimate)
    if not seen.any():
        return np.empty(0)
    judged = (np.arange(len(estimate)) >= np.argmax(seen)) & (
        trajectory["range_true"] > VISION_MIN_RANGE
    )
    error = np.abs(np.angle(np.exp(1j * (estimate - trajectory["los_true"])[judged])))
    return np.where(np.isfinite(error), error, math.pi)  # no estimate any more: the worst


def _judged_frames(
    trajectory: dict[str, np.ndarray], frames: dict[str, np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The frames' trajectory rows; the visible, far and judged masks; |LOS error| [rad]."""
    tick_of = {t: i for i, t in enumerate(trajectory["t"].tolist())}
    rows = np.array([tick_of[t] for t in frames["t"].tolist() if t in tick_of], dtype=int)
    n = len(rows)
    visible = frames["visible"][:n] > 0.5
    far = trajectory["range_true"][rows] > VISION_MIN_RANGE
    judged = visible & far & np.isfinite(trajectory["los_est"][rows])
    los_error = np.abs(
        np.angle(np.exp(1j * (trajectory["los_est"] - trajectory["los_true"])[rows]))
    )
    return rows, visible, far, judged, los_error


def los_error_by_range(
    trajectory: dict[str, np.ndarray], frames: dict[str, np.ndarray], edges: list[float]
) -> list[float | None]:
    """LOS RMSE [°] of the judged frames (as in :func:`vision_metrics`) in each range bin
    [edges[k], edges[k+1]) [m]; None for a bin without frames."""
    rows, _, _, judged, los_error = _judged_frames(trajectory, frames)
    ranges = trajectory["range_true"][rows][judged]
    errors = los_error[judged]
    out: list[float | None] = []
    for low, high in itertools.pairwise(edges):
        inside = (ranges >= low) & (ranges < high)
        out.append(
            math.degrees(float(np.sqrt(np.mean(errors[inside] ** 2)))) if inside.any() else None
        )
    return out


def passing_frames(
    trajectory: dict[str, np.ndarray],
    frames: dict[str, np.ndarray],
    where: tuple[float, float, float],
    goal_radius: float,
) -> tuple[int, int, float | None]:
    """The goal passing an upright body at ``where`` (x, y, radius) [m]: the camera frames
    in which their bearings from the robot differ by less than their angular radii (the
    goal's image on the body's), how many of them had the goal detected (accepted, and on
    it), and the LOS error over them [°, RMS; None when there are none]."""
    x, y, radius = where
    rows = np.searchsorted(trajectory["t"], frames["t"] - 1e-9)
    rx, ry = trajectory["robot_x"][rows], trajectory["robot_y"][rows]
    gx, gy = trajectory["goal_x"][rows], trajectory["goal_y"][rows]
    apart = np.abs(
        np.angle(np.exp(1j * (np.arctan2(gy - ry, gx - rx) - np.arctan2(y - ry, x - rx))))
    )
    reach = np.arcsin(np.minimum(1.0, goal_radius / np.hypot(gx - rx, gy - ry)))
    reach += np.arcsin(np.minimum(1.0, radius / np.hypot(x - rx, y - ry)))
    on = apart < reach
    seen = (frames["accepted"] > 0.5) & (frames["false_detection"] < 0.5)
    error = np.angle(np.exp(1j * (trajectory["los_est"] - trajectory["los_true"])[rows][on]))
    rms = math.degrees(float(np.sqrt(np.mean(error**2)))) if on.any() else None
    return int(on.sum()), int((on & seen).sum()), rms
