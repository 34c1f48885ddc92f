"""Train the learned detector on a ``pbtrack dataset`` folder, on the CPU.

    pbtrack dataset examples/learned_detector/dataset.yaml --out data/learned
    python examples/learned_detector/train.py data/learned          # writes model.pkl here

Every pixel of roughly the goal's colour in every frame is an example: the goal's if the
COCO mask has it, a look-alike's (not the goal's) otherwise; a decoy's pixels are left out,
as they look the goal's own and only the tracker can tell them apart. One frame in five is
held out, and the classifier's precision and recall on the goal's pixels there are printed.
Needs scikit-learn (``pip install -e '.[learn]'``).
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # examples/ on the path
from learned_detector.detector import MODEL
from learned_detector.features import goal_hue, pixel_features

HOLD_OUT_EVERY = 5
"""One frame in this many is held out to score the classifier."""
MOST_EXAMPLES = 400_000
"""Training pixels drawn at most (half the goal's, where there are more)."""


def decode_rle(segmentation: dict) -> np.ndarray:
    """A COCO uncompressed RLE (column-major runs, 0s first) as a boolean mask."""
    height, width = segmentation["size"]
    flat = np.zeros(height * width, bool)
    position, value = 0, False
    for count in segmentation["counts"]:
        flat[position : position + count] = value
        position, value = position + count, not value
    return flat.reshape((width, height)).T


def examples(root: Path, hue: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Features, labels (1: the goal's pixel) and whether each is held out."""
    coco = json.loads((root / "annotations.json").read_text())
    masks: dict[int, dict[int, np.ndarray]] = {}
    for a in coco["annotations"]:
        per = masks.setdefault(a["image_id"], {})
        mask = decode_rle(a["segmentation"])
        per[a["category_id"]] = per.get(a["category_id"], False) | mask
    features, labels, held = [], [], []
    for k, image in enumerate(coco["images"]):
        rgb = cv2.cvtColor(cv2.imread(str(root / image["file_name"])), cv2.COLOR_BGR2RGB)
        depth_mm = cv2.imread(str(root / image["depth_file"]), cv2.IMREAD_UNCHANGED)
        depth = np.where(depth_mm > 0, depth_mm / 1000.0, np.inf).astype(np.float32)
        rows, cols, x = pixel_features(rgb, depth, hue)
        per = masks.get(image["id"], {})
        goal = per.get(1, np.zeros(rgb.shape[:2], bool))[rows, cols]
        decoy = per.get(2, np.zeros(rgb.shape[:2], bool))[rows, cols]
        keep = ~decoy
        features.append(x[keep])
        labels.append(goal[keep])
        held.append(np.full(int(keep.sum()), k % HOLD_OUT_EVERY == 0))
    return np.concatenate(features), np.concatenate(labels), np.concatenate(held)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset", type=Path, help="a folder `pbtrack dataset` wrote")
    parser.add_argument("--out", type=Path, default=MODEL, help=f"the model (default {MODEL})")
    parser.add_argument(
        "--color", type=float, nargs=3, default=(1.0, 0.0, 0.0), metavar=("R", "G", "B"),
        help="the goal's colour (default red)",
    )  # fmt: skip
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    try:
        from sklearn.ensemble import HistGradientBoostingClassifier
    except ImportError:
        print("train.py: needs scikit-learn: pip install -e '.[learn]'", file=sys.stderr)
        return 2
    if not (args.dataset / "annotations.json").is_file():
        print(f"train.py: {args.dataset}: no annotations.json (not a dataset)", file=sys.stderr)
        return 2
    started = time.perf_counter()
    x, y, held = examples(args.dataset, goal_hue(tuple(args.color)))
    read = time.perf_counter() - started
    rng = np.random.default_rng(args.seed)
    train = np.flatnonzero(~held)
    if train.size > MOST_EXAMPLES:  # as many of the goal's as of the others', at most
        goal, other = train[y[train]], train[~y[train]]
        half = MOST_EXAMPLES // 2
        goal = rng.choice(goal, min(half, goal.size), replace=False)
        other = rng.choice(other, min(MOST_EXAMPLES - goal.size, other.size), replace=False)
        train = np.concatenate([goal, other])
    classifier = HistGradientBoostingClassifier(
        max_iter=200, learning_rate=0.1, class_weight="balanced", random_state=args.seed
    )
    classifier.fit(x[train], y[train])
    fitted = time.perf_counter() - started - read
    test = np.flatnonzero(held)
    predicted = classifier.predict(x[test]).astype(bool)
    truth = y[test]
    precision = (predicted & truth).sum() / max(1, predicted.sum())
    recall = (predicted & truth).sum() / max(1, truth.sum())
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=args.out.parent, delete=False, suffix=".tmp") as f:
        pickle.dump({"classifier": classifier, "goal_color": list(args.color)}, f)
    os.replace(f.name, args.out)  # whole, or not there
    print(
        f"{y.size} pixels ({int(y.sum())} the goal's) from {args.dataset}: read in {read:.0f} s, "
        f"trained on {train.size} in {fitted:.0f} s; held-out frames: precision "
        f"{precision:.3f}, recall {recall:.3f} on the goal's pixels -> {args.out}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
