"""A user's detector for pbtrack: a plain RGB threshold, its centre moved ``bias`` pixels
right. Use it with ``--set perception.detector=red_threshold:make`` (this folder on
``PYTHONPATH``) and ``--set 'perception.detector_options={bias: 3}'``."""

import math

import numpy as np

import pbtrack


class RedThreshold:
    def __init__(self, bias: float = 0.0, min_red: int = 120) -> None:
        self.bias = bias  # added to u [px]
        self.min_red = min_red

    def detect(self, image, depth):
        red = image[..., 0].astype(int)
        other = image[..., 1:].astype(int).max(axis=-1)
        rows, cols = np.nonzero((red >= self.min_red) & (other < red // 2))
        if rows.size < 4:
            return []
        radius = math.sqrt(rows.size / math.pi)
        u, v = float(cols.mean()) + self.bias, float(rows.mean())
        return [pbtrack.Detection(u=u, v=v, radius=radius, score=1.0)]


def make(bias: float = 0.0, min_red: int = 120) -> RedThreshold:
    return RedThreshold(bias, min_red)
