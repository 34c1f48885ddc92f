"""``pbtrack dataset``: camera frames with the goal's true box, for training a detector.

For each camera frame of each episode: the image as the camera gives it with nothing drawn
on it (``images/EPISODE/NNNNNN.png``), its depth in millimetres
(``depth/EPISODE/NNNNNN.png``, 16-bit; 0 where no body is in view, the sky beyond
``camera.far``), and, where the goal shows, its box, its mask (uncompressed RLE) and its
true centre in ``annotations.json`` (COCO). The box and the mask come from the renderer's
own segmentation (what hides the goal is left out); the centre is the goal centre's
projection (``frames.csv``'s ``u_true``, ``v_true``). Each decoy in view (``world.decoys``)
has an annotation of its own, category ``decoy``, without a centre. COCO's pixel convention
is kept: (0, 0) is the top-left corner of the top-left pixel, so the centre is OpenCV's
pixel + 0.5.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from pbtrack.output.files import atomic_open
from pbtrack.output.folders import safe_name

if TYPE_CHECKING:
    from pbtrack.env.episode import Episode
    from pbtrack.sim.tick import Tick

CATEGORY = {"id": 1, "name": "goal", "supercategory": "target"}
DECOY_CATEGORY = {"id": 2, "name": "decoy", "supercategory": "look-alike"}
"""A decoy's annotation (``world.decoys``): one per decoy in view, listed where any run has
decoys."""
DEPTH_SCALE = 1000.0
"""Depth PNG units per metre (millimetres)."""


def run_lengths(mask: np.ndarray) -> dict[str, Any]:
    """COCO's uncompressed RLE of a mask: the lengths of alternate runs of 0 and 1 down the
    columns (column-major), starting with 0s; the pixels exactly, however thin."""
    flat = np.asfortranarray(mask).ravel(order="F").astype(np.int8)
    changes = np.flatnonzero(np.diff(flat)) + 1
    edges = np.concatenate([[0], changes, [flat.size]])
    counts = np.diff(edges).tolist()
    if flat[0]:  # the first run counts 0s
        counts.insert(0, 0)
    return {"size": [int(mask.shape[0]), int(mask.shape[1])], "counts": counts}


class Coco:
    """The COCO file's images, annotations and categories, gathered over the episodes."""

    def __init__(self, description: str) -> None:
        self.data: dict[str, Any] = {
            "info": {"description": description, "version": "1.0"},
            "images": [],
            "annotations": [],
            "categories": [CATEGORY],
        }

    def add_image(self, file_name: str, width: int, height: int, **extra: Any) -> int:
        image_id = len(self.data["images"]) + 1
        self.data["images"].append(
            {"id": image_id, "file_name": file_name, "width": width, "height": height, **extra}
        )
        return image_id

    def add_goal(
        self,
        image_id: int,
        mask: np.ndarray,
        centre: tuple[float, float] | None,
        category: dict[str, Any] = CATEGORY,
    ) -> None:
        """An annotation of ``mask``'s pixels; ``centre``: the true centre's projection [px],
        kept as the goal's ``centre`` (None: none kept)."""
        if category not in self.data["categories"]:
            self.data["categories"].append(category)
        rows, cols = np.nonzero(mask)
        top, left = int(rows.min()), int(cols.min())
        height, width = int(rows.max()) - top + 1, int(cols.max()) - left + 1
        annotation = {
            "id": len(self.data["annotations"]) + 1,
            "image_id": image_id,
            "category_id": category["id"],
            "bbox": [left, top, width, height],
            "area": int(mask.sum()),
            "segmentation": run_lengths(mask),
            "iscrowd": 0,
        }
        if centre is not None:
            annotation["centre"] = [centre[0] + 0.5, centre[1] + 0.5]
        self.data["annotations"].append(annotation)

    def write(self, path: Path) -> None:
        import json

        with atomic_open(path) as f:
            json.dump(self.data, f)


class DatasetLog:
    """Writes each camera frame of one run into the dataset (a run's observer).

    Args:
        root: the dataset's folder.
        label: the episode's name, and its frames' folder.
        coco: where the annotations go.
        episode: the run's episode, reset.
    """

    whole_frames = True
    """The run keeps each frame's whole image, as for a video."""

    def __init__(self, root: Path, label: str, coco: Coco, episode: Episode) -> None:
        assert episode.camera is not None
        self._root, self._coco = root, coco
        self._episode = episode
        self._folder = safe_name(label)
        self._label = label
        for kind in ("images", "depth"):
            (root / kind / self._folder).mkdir(parents=True, exist_ok=True)
        self.frames = 0

    def on_tick(self, tick: Tick) -> None:
        camera, view = self._episode.camera, tick.camera
        assert camera is not None
        if view is None or view.image is None:
            return
        image, frame = view.image, view.record
        name = f"{self.frames:06d}.png"
        rgb_path = self._root / "images" / self._folder / name
        bodies = camera.segmentation()
        depth = np.where(bodies >= 0, image.depth * DEPTH_SCALE, 0.0)  # 0: nothing there
        millimetres = np.clip(np.rint(depth), 0, 65535).astype(np.uint16)
        for path, pixels in (
            (rgb_path, image.rgb[:, :, ::-1]),
            (self._root / "depth" / self._folder / name, millimetres),
        ):
            ok, encoded = cv2.imencode(".png", np.ascontiguousarray(pixels))
            assert ok
            with atomic_open(path, "wb") as f:
                f.write(encoded.tobytes())
        height, width = image.rgb.shape[:2]
        image_id = self._coco.add_image(
            f"images/{self._folder}/{name}",
            width,
            height,
            depth_file=f"depth/{self._folder}/{name}",
            episode=self._label,
            t=frame.t,
        )
        mask = bodies == self._episode.world.goal_id
        if mask.any() and math.isfinite(frame.u_true):
            self._coco.add_goal(image_id, mask, (frame.u_true, frame.v_true))
        for decoy in self._episode.world.decoy_ids:
            mask = bodies == decoy
            if mask.any():
                self._coco.add_goal(image_id, mask, None, DECOY_CATEGORY)
        self.frames += 1

    def close(self) -> None:
        pass
