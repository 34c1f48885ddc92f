import math

import numpy as np
import pytest

from pbtrack.guidance.closed_form import (
    closed_form_range,
    los_at_capture_radius,
    solve_through_point,
    stable_equilibrium_los,
    through_point_residual,
)

R0, SIGMA0 = math.sqrt(800.0), math.pi / 4  # Ex. 1: robot at the origin, goal at (20, 20)


@pytest.mark.parametrize(("n", "c"), [(2.0, 0.0), (3.0, 0.0), (6.0, 0.0), (3.0, math.pi / 3)])
def test_closed_form_solves_the_stationary_goal_kinematics(n, c):
    # (28) gives dr/dσ = r cot(Kσ + c); (31) must satisfy it.
    k = n - 1
    los = np.linspace(SIGMA0 - 0.02, SIGMA0 + 0.02, 5)
    h = 1e-7
    r = closed_form_range(los, R0, SIGMA0, n, c)
    dr = (
        closed_form_range(los + h, R0, SIGMA0, n, c) - closed_form_range(los - h, R0, SIGMA0, n, c)
    ) / (2 * h)
    np.testing.assert_allclose(dr, r / np.tan(k * los + c), rtol=1e-5, atol=1e-6)
    assert closed_form_range(SIGMA0, R0, SIGMA0, n, c) == pytest.approx(R0)


def test_closed_form_needs_n_above_one():
    with pytest.raises(ValueError):
        closed_form_range(0.5, R0, SIGMA0, 1.0, 0.0)


@pytest.mark.parametrize(
    ("n", "expected_deg"),
    [(2, 0.0), (3, 0.0), (4, 0.0), (5.5, 80.0), (6, 72.0), (7, 60.0)],
)
def test_stable_equilibria_of_ex1(n, expected_deg):
    # Ex. 1: N = 2, 3, 4 end at 0; N = 5.5, 6, 7 at 2π/(N − 1).
    assert math.degrees(stable_equilibrium_los(SIGMA0, n, 0.0)) == pytest.approx(expected_deg)


@pytest.mark.parametrize(
    ("c", "expected_deg"),
    [
        (math.pi / 3, -30.0),
        (math.pi / 4, -22.5),
        (math.pi / 5, -18.0),
        (5 * math.pi / 6, 105.0),
        (3 * math.pi / 4, 112.5),
        (2 * math.pi / 3, 120.0),
    ],
)
def test_stable_equilibria_of_ex2(c, expected_deg):
    los_final = stable_equilibrium_los(SIGMA0, 3.0, c)
    assert math.degrees(los_final) == pytest.approx(expected_deg)
    assert math.sin(2 * los_final + c) == pytest.approx(0.0, abs=1e-12)
    assert math.cos(2 * los_final + c) == pytest.approx(1.0)  # an even multiple of π: stable


def test_pure_pursuit_keeps_its_los():
    assert stable_equilibrium_los(0.3, 1.0, 0.0) == 0.3
    with pytest.raises(ValueError):
        stable_equilibrium_los(0.3, 1.0, 0.2)


def test_through_point_solver_recovers_the_n_that_made_the_point():
    # A point on the N = 2.7, c = 0 path of (31), half way in range; the solver finds N again.
    n_true, los_a = 2.7, math.radians(30)
    range_a = closed_form_range(los_a, R0, SIGMA0, n_true, 0.0)
    roots = solve_through_point(R0, SIGMA0, range_a, los_a, 0.0)
    assert roots == pytest.approx([n_true], abs=1e-9)
    assert through_point_residual(roots[0], R0, SIGMA0, range_a, los_a, 0.0) == pytest.approx(
        0.0, abs=1e-12
    )


def test_through_point_solver_rejects_a_point_farther_than_the_start():
    with pytest.raises(ValueError):
        solve_through_point(R0, SIGMA0, R0 + 1.0, 0.3, 0.0)


@pytest.mark.parametrize(("n", "c"), [(2.0, 0.0), (1.38, 0.0), (6.0, 0.0), (3.0, math.pi / 3)])
def test_the_los_at_the_capture_radius_is_where_31_reaches_it(n, c):
    """(31) at that LOS gives the capture radius, and the LOS lies between σ0 and the
    equilibrium; Ex. 1's N = 2 at 0.1 m: asin(0.1 · sin σ0 / r0) = 0.143°. (For N = 6 the
    LOS is within 1e-14 rad of the equilibrium, where r ∝ sin(Kσ)^(1/5) turns the last bit
    of σ into 2e-4 of r: hence 1e-3.)"""
    for radius in (0.1, 0.5, 2.0):
        los = los_at_capture_radius(SIGMA0, R0, n, c, radius)
        assert closed_form_range(los, R0, SIGMA0, n, c) == pytest.approx(radius, rel=1e-3)
        end = stable_equilibrium_los(SIGMA0, n, c)
        assert min(SIGMA0, end) <= los <= max(SIGMA0, end)
    if (n, c) == (2.0, 0.0):
        expected = math.asin(0.1 * math.sin(SIGMA0) / R0)
        assert los_at_capture_radius(SIGMA0, R0, n, c, 0.1) == pytest.approx(expected, rel=1e-12)
        assert math.degrees(expected) == pytest.approx(0.143, abs=5e-4)
