import math

import pytest

from pbtrack.guidance.laws import (
    c_from_initial_state,
    pn_heading,
    pn_yaw_rate,
    relative_rates,
    smooth_switch_c,
)


def test_relative_rates_match_finite_differences_of_range_and_los():
    # Robot at the origin heading 10° at 1 m/s; goal at (20, 20) heading 120° at 0.5 m/s. (20)
    vr, tr, vg, tg = 1.0, math.radians(10), 0.5, math.radians(120)

    def geometry(t):
        rx, ry = vr * t * math.cos(tr), vr * t * math.sin(tr)
        gx, gy = 20 + vg * t * math.cos(tg), 20 + vg * t * math.sin(tg)
        return math.hypot(gx - rx, gy - ry), math.atan2(gy - ry, gx - rx)

    h = 1e-6
    (r_minus, s_minus), (r0, s0), (r_plus, s_plus) = geometry(-h), geometry(0), geometry(h)
    range_rate, los_rate = relative_rates(r0, s0, vg, tg, vr, tr)
    assert range_rate == pytest.approx((r_plus - r_minus) / (2 * h), rel=1e-6)
    assert los_rate == pytest.approx((s_plus - s_minus) / (2 * h), rel=1e-6)


def test_relative_rates_reject_zero_range():
    with pytest.raises(ValueError):
        relative_rates(0.0, 0.0, 0.0, 0.0, 1.0, 0.0)


def test_pn_forms():
    assert pn_heading(3.0, math.radians(45), 0.0) == pytest.approx(math.radians(135))  # (24)
    assert pn_yaw_rate(4.0, 0.05) == pytest.approx(0.2)  # (21)
    # (23): the c that makes the initial heading satisfy (24)
    c = c_from_initial_state(math.radians(100), 3.0, math.radians(45))
    assert pn_heading(3.0, math.radians(45), c) == pytest.approx(math.radians(100))


@pytest.mark.parametrize(
    ("los_deg", "n_new", "c_new_deg"),
    [
        (30.486, 1.5, 45.729),  # Ex. 6 case 1, left detour
        (30.486, 6.0, -91.459),  # Ex. 6 case 1, right detour
        (28.551, 1.5, 42.826),  # Ex. 6 case 2, left detour
        (28.551, 6.0, -85.652),  # Ex. 6 case 2, right detour
    ],
)
def test_smooth_switch_gives_the_papers_ex6_constants(los_deg, n_new, c_new_deg):
    # (42) from N1 = 3, c1 = 0; the paper prints three decimals, so agree to ±0.002°.
    c_new = smooth_switch_c(3.0, 0.0, n_new, math.radians(los_deg))
    assert math.degrees(c_new) == pytest.approx(c_new_deg, abs=2e-3)
    # and the heading is continuous across the switch
    los = math.radians(los_deg)
    assert pn_heading(n_new, los, c_new) == pytest.approx(pn_heading(3.0, los, 0.0))
