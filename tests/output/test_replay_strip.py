"""The replay's strip: σ drawn continuous through ±180°, σ̂ beside it, gaps while searching."""

import math

import numpy as np

from pbtrack.output.video import Strip


def test_the_strip_unwraps_sigma_and_keeps_sigma_hat_beside_it():
    strip = Strip(600, 190)
    angles = np.radians(np.arange(170.0, 200.0, 2.0))  # through 180°
    for k, a in enumerate(angles):
        wrapped = math.atan2(math.sin(a), math.cos(a))
        estimate = math.nan if k == 5 else wrapped + math.radians(0.5)
        strip.add(0.1 * k, wrapped, estimate, 5.0, 5.1)
    _, sigma, sigma_hat, *_ = strip._rows[: strip._count].T
    assert np.allclose(sigma, np.degrees(angles))  # 170° … 198°, no jump to −162°
    finite = np.isfinite(sigma_hat)
    assert finite.sum() == len(angles) - 1 and not finite[5]
    assert np.allclose(sigma_hat[finite] - sigma[finite], 0.5)
    image = strip.draw()
    assert image.shape == (190, 600, 3)
    for _ in range(300):  # past its first capacity
        strip.add(2.0, 0.0, 0.0, 1.0, 1.0)
    assert strip._count == len(angles) + 300
