"""The last line of defence against collisions, under every mode: a twist governor.

Guidance keeps the robot's centre outside each grown circle C_i, but a dynamic base lags its
heading command and cuts into the margin, and a robot that turns in place near an obstacle
swings its corners into it. So, for every obstacle circle B_i near the robot, the point of
the robot's rectangular footprint nearest to it is found, with its gap d to B_i. Within
``zone`` of contact, each part of the command that moves that point toward the obstacle —
the forward speed vR and the yaw rate ωR, taken apart — is scaled down so that together

    approach ≤ v_cruise · (d − floor) / (zone − floor),

which is nothing at ``floor`` from contact. A part that moves the point away is never
limited, so the robot can always back off or turn away. Near an obstacle, hard turns are
also made slower (vR·ωR at most ``LATERAL_ACCELERATION``): a skid-steer base slides
outward in them. If guidance keeps asking for what
the governor forbids (pinned against an obstacle, 1 s with no motion), the robot backs
away for a moment (:class:`TwistGovernor`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from pbtrack import footprint
from pbtrack.perception.obstacles import Circle

HALF_LENGTH = footprint.LENGTH / 2
"""Half the footprint's length along the heading [m]."""
HALF_WIDTH = footprint.WIDTH / 2
"""Half the footprint's width [m]."""
FLOOR = 0.05
"""The gap [m] at which motion toward an obstacle stops."""
LATERAL_ACCELERATION = 1.0
"""Within twice the zone of an obstacle, vR·ωR is held to this [m/s²] by slowing down."""
STUCK_AFTER = 1.0
"""Time with the command held to nothing after which the robot backs away [s]."""
BACK_OFF = (-0.3, 1.5)
"""Speed [m/s] and duration [s] of that backing away."""


def governed_twist(
    speed: float,
    yaw_rate: float,
    x: float,
    y: float,
    yaw: float,
    circles: Sequence[Circle],
    zone: float,
    cruise_speed: float,
) -> tuple[float, float]:
    """(vR [m/s], ωR [rad/s]) with the parts that would close on an obstacle scaled down
    (see the module docstring)."""
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    reach = math.hypot(HALF_LENGTH, HALF_WIDTH) + zone
    speed_scale = yaw_scale = 1.0
    for circle in circles:
        dx, dy = circle.x - x, circle.y - y
        if math.hypot(dx, dy) - circle.radius > reach + zone:
            continue
        # near an obstacle, no hard turn at speed: a skid-steer base slides outward
        if abs(speed * yaw_rate) > LATERAL_ACCELERATION:
            speed_scale = min(speed_scale, LATERAL_ACCELERATION / abs(speed * yaw_rate))
        if math.hypot(dx, dy) - circle.radius > reach:
            continue
        # the obstacle's centre in the robot's frame, and the footprint's nearest point
        cx, cy = cos_yaw * dx + sin_yaw * dy, -sin_yaw * dx + cos_yaw * dy
        px = max(-HALF_LENGTH, min(HALF_LENGTH, cx))
        py = max(-HALF_WIDTH, min(HALF_WIDTH, cy))
        nx, ny = cx - px, cy - py
        norm = math.hypot(nx, ny)
        if norm == 0.0:  # the centre inside the footprint: push straight out along x
            nx, ny, norm = math.copysign(1.0, cx), 0.0, 1.0
        gap = norm - circle.radius
        if gap >= zone:
            continue
        nx, ny = nx / norm, ny / norm
        allowed = cruise_speed * max(gap - FLOOR, 0.0) / (zone - FLOOR)  # [m/s] toward it
        # the point's velocity is (vR − ωR·py, ωR·px): split into the two commands' parts
        from_speed = max(0.0, speed * nx)
        from_yaw = max(0.0, yaw_rate * (-py * nx + px * ny))
        closing = from_speed + from_yaw
        if closing > allowed:
            scale = allowed / closing
            if from_speed > 0.0:
                speed_scale = min(speed_scale, scale)
            if from_yaw > 0.0:
                yaw_scale = min(yaw_scale, scale)
    return speed * speed_scale, yaw_rate * yaw_scale


class TwistGovernor:
    """:func:`governed_twist`, with the backing away of a robot pinned against an obstacle."""

    def __init__(self, zone: float, cruise_speed: float, control_dt: float) -> None:
        self._zone = max(zone, 2.0 * FLOOR)  # a zero margin still leaves room to slow down
        self._cruise, self._dt = cruise_speed, control_dt
        self._pinned = 0.0  # [s]
        self._backing = 0.0  # [s] left
        self.back_offs = 0
        """How many times the robot backed away."""

    def __call__(
        self,
        speed: float,
        yaw_rate: float,
        x: float,
        y: float,
        yaw: float,
        circles: Sequence[Circle],
    ) -> tuple[float, float]:
        if self._backing > 0.0:
            self._backing -= self._dt
            return governed_twist(BACK_OFF[0], 0.0, x, y, yaw, circles, self._zone, self._cruise)
        governed = governed_twist(speed, yaw_rate, x, y, yaw, circles, self._zone, self._cruise)
        wanted = abs(speed) > 0.05 or abs(yaw_rate) > 0.1
        pinned = wanted and abs(governed[0]) < 0.02 and abs(governed[1]) < 0.05
        self._pinned = self._pinned + self._dt if pinned else 0.0
        if self._pinned >= STUCK_AFTER:
            self._pinned, self._backing = 0.0, BACK_OFF[1]
            self.back_offs += 1
        return governed
