"""The robot's footprint, in one place: the Husky-like model of ``urdf/husky.urdf`` is
0.99 m long (its chassis), 0.67 m wide (its wheels' outer faces) and its chassis's top is
0.35 m above the ground; a test measures all three on the model as PyBullet builds it."""

from __future__ import annotations

import math

LENGTH = 0.99
"""Along the heading [m]."""
WIDTH = 0.67
"""Across the heading [m]."""
DECK_HEIGHT = 0.35
"""The chassis's top above the ground [m] (the mast, the pan head and the lidar stand above
it, out of the camera's view)."""
RADIUS = math.hypot(LENGTH / 2, WIDTH / 2)
"""Of the circle that encloses the footprint [m]."""
