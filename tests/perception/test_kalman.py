import math

import numpy as np
import pytest

from pbtrack.perception.kalman import ConstantRateKalman


def test_tracks_a_constant_rate_signal_and_its_rate():
    rng = np.random.default_rng(0)
    kf = ConstantRateKalman(accel_noise=0.01)
    kf.reset(0.0, 0.3, 0.01)
    for k in range(1, 200):
        t = k / 15
        kf.predict(t)
        kf.update(0.3 + 0.02 * t + rng.normal(0, 0.002), 0.002)
    assert kf.value == pytest.approx(0.3 + 0.02 * 199 / 15, abs=0.002)
    rate_std = math.sqrt(kf.p[1, 1])
    assert rate_std < 0.006
    assert kf.rate == pytest.approx(0.02, abs=3 * rate_std)


def test_coasts_through_a_gap_of_ten_frames_with_bounded_error():
    rng = np.random.default_rng(1)
    kf = ConstantRateKalman(accel_noise=0.2)
    rate, dt = math.radians(2.0), 1 / 15  # a LOS turning at 2°/s, seen at 15 frames/s
    kf.reset(0.0, 0.0, math.radians(0.1))
    for k in range(1, 60):
        kf.predict(k * dt)
        kf.update(rate * k * dt + rng.normal(0, math.radians(0.1)), math.radians(0.1))
    std_before = kf.value_std
    worst = 0.0
    for k in range(60, 70):  # ten frames without a detection: predict only
        kf.predict(k * dt)
        worst = max(worst, abs(kf.value - rate * k * dt))
        assert abs(kf.value - rate * k * dt) < 3 * kf.value_std + 1e-9  # within its own bound
    assert math.degrees(worst) < 2.0  # 10 frames = 0.67 s at 2°/s
    assert math.degrees(kf.value_std) < 5.0  # the 3σ bound stays useful for gating
    assert kf.value_std > std_before  # the uncertainty grows honestly while coasting
    kf.predict(70 * dt)
    assert kf.innovation_sigmas(rate * 70 * dt, math.radians(0.1)) < 3  # and it re-locks


def test_a_rate_limit_holds_the_rate_where_one_wild_measurement_would_throw_it():
    free, bounded = ConstantRateKalman(1.0), ConstantRateKalman(1.0, rate_limit=3.0)
    for kalman in (free, bounded):
        kalman.reset(0.0, 14.0, 0.5, 0.0, 1.0)
        for k in range(1, 10):  # a steady range at 1 m/s closing
            kalman.predict(k / 15)
            kalman.update(14.0 - k / 15, 0.5)
        kalman.predict(10 / 15)
        kalman.update(1.8, 0.5)  # a look-alike's depth, 12 m short
    assert free.rate < -5.0  # unbounded, the filter would coast in at over 5 m/s
    assert bounded.rate == -3.0
