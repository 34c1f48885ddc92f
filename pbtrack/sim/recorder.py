"""Per-tick records of a run, kept as columns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

COLUMNS = (
    "t",  # [s]
    "mode",
    "robot_x",  # [m]
    "robot_y",  # [m]
    "robot_yaw",  # [rad], unwrapped
    "robot_speed",  # measured forward speed [m/s]
    "robot_yaw_rate",  # measured yaw rate [rad/s]
    "speed_cmd",  # commanded vR [m/s]
    "yaw_rate_cmd",  # commanded ωR, after the yaw-rate limit [rad/s]
    "goal_x",  # [m]
    "goal_y",  # [m]
    "goal_heading",  # θG [rad]
    "range_true",  # [m]
    "range_est",  # [m]
    "los_true",  # σ [rad], unwrapped
    "los_est",  # σ̂ [rad], unwrapped
    "los_rate_true",  # σ̇ [rad/s]
    "los_rate_est",  # σ̂̇ [rad/s]
    "heading_cmd",  # Nσ̂ + c [rad]
    "N",
    "c",  # [rad]
    "detected",  # 1 / 0: the goal was / was not found; empty (NaN) on ticks without a frame
    "min_clearance",  # to the nearest obstacle surface [m]; inf without obstacles
)
"""The columns of ``trajectory.csv``, in order. SI units, angles in radians. The robot's
pose and rates are the truth."""

ODOMETRY_COLUMNS = (
    "odom_x",  # [m]
    "odom_y",  # [m]
    "odom_yaw",  # [rad], unwrapped
)
"""The odometry's pose, after :data:`COLUMNS`, where it is not the truth
(``robot.odometry_noise``)."""


def decoy_columns(count: int) -> tuple[str, ...]:
    """Each decoy's position [m], after the others, where the world has decoys:
    ``decoy0_x``, ``decoy0_y``, ``decoy1_x``, ..."""
    return tuple(f"decoy{k}_{axis}" for k in range(count) for axis in "xy")


@dataclass
class Recorder:
    """Collects one row per control tick; cheap to append, turned into arrays at the end."""

    names: tuple[str, ...] = COLUMNS
    """The columns, in order (one value each per row)."""
    rows: list[tuple[object, ...]] = field(default_factory=list)

    def append(self, *values: object) -> None:
        self.rows.append(values)

    def columns(self) -> dict[str, np.ndarray]:
        """The records as one array per column (``mode`` as strings)."""
        if not self.rows:
            return {name: np.empty(0) for name in self.names}
        transposed = list(zip(*self.rows, strict=True))
        return {
            name: np.array(values, dtype=object if name == "mode" else float)
            for name, values in zip(self.names, transposed, strict=True)
        }
