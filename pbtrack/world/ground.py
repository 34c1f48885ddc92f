"""The ground's textures, made procedurally, and the model that carries one.

TinyRenderer maps a texture once over the whole 400 m box of ``urdf/plane.urdf`` (its UVs
come from the box's corners), so a textured ground is a flat mesh of the same size whose UVs
repeat the texture every period: TinyRenderer wraps them, and interpolates them in
perspective. Pure: numpy and the file system, no PyBullet.
"""

from __future__ import annotations

import functools
from pathlib import Path

import cv2
import numpy as np

GROUND_HALF_SIZE = 200.0
"""Half the side of the ground's square [m], as ``urdf/plane.urdf`` draws it."""
CHECKER_DARK = 0.7
"""The dark squares' intensity (the light ones' is 1), as a factor of the ground's colour."""
NOISE_RANGE = (0.7, 1.0)
"""The noise texture's intensities, as factors of the ground's colour."""
NOISE_SEED = 14
"""Seeds the noise texture (the same in every process and run)."""
TILES = {"checker": 2, "noise": 16}
"""Tiles (checker squares, noise cells) along each side of one texture image."""
_PIXELS_PER_TILE = {"checker": 8, "noise": 16}


def texture_image(kind: str) -> np.ndarray:
    """The ``kind`` texture (``checker`` or ``noise``): a square, tileable, grey uint8 image
    of :data:`TILES` tiles a side."""
    side = TILES[kind] * _PIXELS_PER_TILE[kind]
    if kind == "checker":
        rows, cols = np.mgrid[0:side, 0:side] // _PIXELS_PER_TILE[kind]
        intensity = np.where((rows + cols) % 2 == 0, 1.0, CHECKER_DARK)
    else:
        intensity = _value_noise(side, _PIXELS_PER_TILE[kind], np.random.default_rng(NOISE_SEED))
    return np.round(255.0 * intensity).astype(np.uint8)


def _value_noise(side: int, cell: int, rng: np.random.Generator) -> np.ndarray:
    """Smooth periodic noise in :data:`NOISE_RANGE`: white noise low-passed to features of
    about ``cell`` pixels (a Gaussian filter in the frequency domain, so it tiles), with a
    finer octave at a third of the weight."""
    frequencies = np.fft.fftfreq(side)
    radius2 = frequencies[:, None] ** 2 + frequencies[None, :] ** 2
    noise = np.zeros((side, side))
    for size, weight in ((cell, 1.0), (cell / 4.0, 1.0 / 3.0)):
        spectrum = np.fft.fft2(rng.standard_normal((side, side)))
        smooth = np.fft.ifft2(spectrum * np.exp(-2.0 * (np.pi * size / 2.0) ** 2 * radius2)).real
        noise += weight * smooth / smooth.std()
    low, high = NOISE_RANGE
    return low + (high - low) * (noise - noise.min()) / (noise.max() - noise.min())


def write_texture(path: Path, kind: str) -> Path:
    """Write the ``kind`` texture as a PNG at ``path`` (unless it is there) and return it."""
    if not path.exists():
        path.write_bytes(_texture_png(kind))
    return path


@functools.lru_cache(maxsize=4)
def _texture_png(kind: str) -> bytes:
    """The ``kind`` texture encoded once a process (a build writes it into its model
    folder each time: the noise texture takes 12 ms to make)."""
    ok, data = cv2.imencode(".png", texture_image(kind))
    assert ok
    return data.tobytes()


def write_ground_model(folder: Path, kind: str, scale: float) -> Path:
    """A flat square mesh as large as the default ground, its top face at z = 0 with normal
    +z, whose UVs repeat the ``kind`` texture every ``TILES[kind] · scale`` metres; and a
    URDF that draws it over the same collision plane as ``urdf/plane.urdf``. Rewritten under
    the same names at each call (one file per build, as the obstacles' models)."""
    period = TILES[kind] * scale  # [m]
    half = GROUND_HALF_SIZE
    top = 2.0 * half / period  # UVs run from 0 (TinyRenderer wraps positive UVs only)
    mesh = folder / "ground.obj"
    mesh.write_text(
        f"v {-half} {-half} 0\nv {half} {-half} 0\nv {half} {half} 0\nv {-half} {half} 0\n"
        f"vt 0 0\nvt {top!r} 0\nvt {top!r} {top!r}\nvt 0 {top!r}\nvn 0 0 1\n"
        "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n"
    )
    model = folder / "ground_textured.urdf"
    model.write_text(
        '<?xml version="1.0"?>\n<robot name="ground"><link name="ground_link">'
        '<inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" '
        'izz="0"/></inertial>'
        f'<visual><geometry><mesh filename="{mesh}"/></geometry></visual>'
        '<collision><geometry><plane normal="0 0 1"/></geometry></collision>'
        "</link></robot>\n"
    )
    return model
