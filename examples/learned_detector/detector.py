"""The learned detector, plugged into pbtrack by the detector contract: its classifier
(trained by ``train.py``) judges each pixel of roughly the goal's colour, and each connected
piece of those it takes for the goal's is a detection, with its pixels as its mask.

    PYTHONPATH=examples pbtrack run chase_vision \
        --set perception.detector=learned_detector.detector:make
"""

from __future__ import annotations

import math
import pickle
from pathlib import Path

import cv2
import numpy as np
from threadpoolctl import threadpool_limits

import pbtrack
from learned_detector.features import goal_hue, pixel_features

MODEL = Path(__file__).with_name("model.pkl")
"""Where ``train.py`` writes the model by default."""


class LearnedDetector:
    def __init__(
        self, model: str | Path = MODEL, threshold: float = 0.5, min_area: int = 4
    ) -> None:
        path = Path(model)
        if not path.is_file():
            raise FileNotFoundError(
                f"{path}: no model; train one first: python examples/learned_detector/train.py"
            )
        with path.open("rb") as f:
            saved = pickle.load(f)
        # one thread: a frame's few hundred pixels are too few to share out, and OpenMP's
        # threads spinning beside pbtrack eval's other workers made each run 10× slower
        threadpool_limits(1)
        self._classifier = saved["classifier"]
        self._hue = goal_hue(tuple(saved["goal_color"]))
        self._threshold = threshold
        self._min_area = min_area

    def detect(self, image: np.ndarray, depth: np.ndarray | None) -> list[pbtrack.Detection]:
        rows, cols, features = pixel_features(image, depth, self._hue)
        if not rows.size:
            return []
        probability = self._classifier.predict_proba(features)[:, 1]
        goal = np.zeros(image.shape[:2], np.uint8)
        taken = probability >= self._threshold
        goal[rows[taken], cols[taken]] = 1
        chance = np.zeros(image.shape[:2], np.float32)
        chance[rows, cols] = probability
        count, labels, stats, centroids = cv2.connectedComponentsWithStats(goal, connectivity=8)
        found = []
        for label in range(1, count):
            area = int(stats[label, cv2.CC_STAT_AREA])
            if area < self._min_area:
                continue
            piece = labels == label
            u, v = centroids[label]
            score = float(chance[piece].mean()) * math.sqrt(area)
            found.append(
                pbtrack.Detection(float(u), float(v), math.sqrt(area / math.pi), score, piece)
            )
        return found


def make(model: str = str(MODEL), threshold: float = 0.5, min_area: int = 4) -> LearnedDetector:
    return LearnedDetector(model, threshold, min_area)
