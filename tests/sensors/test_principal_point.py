"""Where TinyRenderer puts the optical axis, measured by rendering a small sphere at known
points in the camera's frame with PyBullet alone, against pbtrack's intrinsics."""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb
import pytest

from pbtrack.config.schema import CameraConfig
from pbtrack.sensors.intrinsics import Intrinsics

SPHERE = 0.04  # [m]
POINTS = [(x, y, z) for z in (2.0, 3.0) for x in (-0.4, 0.0, 0.4) for y in (-0.3, 0.0, 0.3)]
"""Sphere centres in OpenCV's optical frame [m], symmetric about the axis: the outward shift
of an off-axis sphere's image cancels in the mean."""


def _pixel_errors(width: int, height: int) -> np.ndarray:
    """(u − u_true, v − v_true) [px] of the sphere's mask centroid at each of ``POINTS``,
    u_true and v_true projected through pbtrack's intrinsics."""
    k = Intrinsics.from_config(CameraConfig(width=width, height=height))
    client = pb.connect(pb.DIRECT)
    try:
        # the camera at (0, 0, 1) looking along +x, z up: optical x = −y, y = −z, z = x
        view = pb.computeViewMatrix((0, 0, 1), (1, 0, 1), (0, 0, 1), physicsClientId=client)
        projection = pb.computeProjectionMatrixFOV(
            math.degrees(k.vfov), width / height, 0.05, 50.0, physicsClientId=client
        )
        shape = pb.createVisualShape(
            pb.GEOM_SPHERE, radius=SPHERE, rgbaColor=(1, 0, 0, 1), physicsClientId=client
        )
        body = pb.createMultiBody(0, -1, shape, physicsClientId=client)
        errors = []
        for x, y, z in POINTS:
            pb.resetBasePositionAndOrientation(
                body, (z, -x, 1.0 - y), (0, 0, 0, 1), physicsClientId=client
            )
            rgba = pb.getCameraImage(
                width, height, view, projection, renderer=pb.ER_TINY_RENDERER,
                physicsClientId=client,
            )[2]  # fmt: skip
            image = np.asarray(rgba, np.uint8).reshape(height, width, 4)
            rows, cols = np.nonzero((image[..., 0] > 150) & (image[..., 1] < 80))
            assert rows.size > 0
            u_true, v_true = k.cx + k.fx * x / z, k.cy + k.fy * y / z
            errors.append((cols.mean() - u_true, rows.mean() - v_true))
        return np.array(errors)
    finally:
        pb.disconnect(client)


@pytest.mark.parametrize("size", [(320, 240), (160, 120), (321, 241)])
def test_the_principal_point_is_where_tinyrenderer_puts_the_axis(size):
    errors = _pixel_errors(*size)
    mean_u, mean_v = errors.mean(axis=0)
    assert abs(mean_u) <= 0.2 and abs(mean_v) <= 0.2, (mean_u, mean_v)
    assert np.abs(errors).max() <= 0.6  # no point far off: the spread is the rasteriser's
