"""The robot's footprint, in one place: the Husky-like model of ``urdf/husky.urdf`` is
0.99 m long (its chassis) and 0.67 m wide (its wheels' outer faces); a test measures both
on the model as PyBullet builds it."""

from __future__ import annotations

import math

LENGTH = 0.99
"""Along the heading [m]."""
WIDTH = 0.67
"""Across the heading [m]."""
RADIUS = math.hypot(LENGTH / 2, WIDTH / 2)
"""Of the circle that encloses the footprint [m]."""
