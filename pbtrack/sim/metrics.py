"""Run metrics from the recorded trajectory."""

from __future__ import annotations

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
) -> dict[str, Any]:
    """The metrics of ``metrics.json``. Angles in radians unless the key says ``_deg``."""
    t = trajectory["t"]
    sim_time = float(t[-1]) if len(t) else 0.0
    dx = np.diff(trajectory["robot_x"])
    dy = np.diff(trajectory["robot_y"])
    detected = trajectory["detected"] > 0.5
    los_error = np.angle(np.exp(1j * (trajectory["los_est"] - trajectory["los_true"])))
    los_rmse = float(np.sqrt(np.mean(los_error[detected] ** 2))) if detected.any() else math.nan
    captured = end_reason == "captured"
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
        "los_rmse_deg": _finite_or_none(math.degrees(los_rmse)),
        "detection_rate": float(np.mean(detected)),
        "final_los": float(trajectory["los_true"][-1]),
        "final_los_deg": math.degrees(float(trajectory["los_true"][-1])),
        "pn_start_time": pn_start_time,
        "c_at_pn_start": c_at_pn_start,
        "wall_time_s": wall_time,
        "realtime_factor": sim_time / wall_time if wall_time > 0 else None,
    }
