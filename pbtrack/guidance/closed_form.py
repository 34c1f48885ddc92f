"""Closed forms of PN toward a stationary goal (section VI) and the through-point solver (33)."""

from __future__ import annotations

import math

import numpy as np

from pbtrack.angles import TWO_PI


def closed_form_range(
    los: float | np.ndarray, range0: float, los0: float, nav_constant: float, c: float
) -> float | np.ndarray:
    """Range [m] on the PN path to a stationary goal at LOS angle σ, for N > 1. (31)

    ``r = r0 · [sin(Kσ + c) / sin(Kσ0 + c)]^(1/K)`` with ``K = N − 1`` (27).
    """
    k = nav_constant - 1.0
    if k <= 0.0:
        raise ValueError("the closed form (31) needs N > 1")
    ratio = np.sin(k * np.asarray(los) + c) / math.sin(k * los0 + c)
    result = range0 * np.power(np.clip(ratio, 0.0, None), 1.0 / k)
    return float(result) if np.ndim(result) == 0 else result


def stable_equilibrium_los(los0: float, nav_constant: float, c: float) -> float:
    """The LOS angle [rad, unwrapped from σ0] where PN to a stationary goal ends.

    From (28), ``φ = Kσ + c`` obeys ``φ̇ = −K vR sin φ / r``: it falls to the even multiple
    of π below φ0 when ``sin φ0 > 0`` and rises to the one above when ``sin φ0 < 0``. The
    stable equilibria are ``Kσ + c = 2mπ``. For pure pursuit (N = 1, c = 0) σ stays at σ0.
    """
    k = nav_constant - 1.0
    if k == 0.0:
        if math.sin(c) != 0.0:
            raise ValueError("N = 1 with c ≠ 0 (deviated pursuit) has no stable LOS angle")
        return los0
    phi0 = k * los0 + c
    if math.sin(phi0) > 0.0:
        target = TWO_PI * math.floor(phi0 / TWO_PI)
    elif math.sin(phi0) < 0.0:
        target = TWO_PI * math.ceil(phi0 / TWO_PI)
    else:
        target = phi0
    return (target - c) / k


def los_at_capture_radius(
    los0: float, range0: float, nav_constant: float, c: float, radius: float
) -> float:
    """The LOS angle [rad] at which PN to a stationary goal reaches the range ``radius``, by
    (31), for N > 1: where a run that is caught at that radius ends, short of the stable
    equilibrium when the LOS converges slowly (small K).

    Along the path ``sin φ`` keeps its sign and shrinks as ``r^K``, so with ``φ* = Kσ* + c``
    the equilibrium, ``φ = φ* + asin(sin φ0 · (radius / r0)^K)``.
    """
    k = nav_constant - 1.0
    if k <= 0.0:
        raise ValueError("the closed form (31) needs N > 1")
    phi_end = k * stable_equilibrium_los(los0, nav_constant, c) + c
    shrunk = math.sin(k * los0 + c) * (radius / range0) ** k
    return (phi_end + math.asin(shrunk) - c) / k


def through_point_residual(
    nav_constant: float, range0: float, los0: float, range_a: float, los_a: float, c: float
) -> float:
    """Residual of (33): ``log(rA/r0) − (1/K) log(sin(KσA + c) / sin(Kσ0 + c))``.

    NaN where the sine ratio is not positive (the point is not on any branch of (31)).
    """
    k = nav_constant - 1.0
    ratio = math.sin(k * los_a + c) / math.sin(k * los0 + c)
    if ratio <= 0.0:
        return math.nan
    return math.log(range_a / range0) - math.log(ratio) / k


def _between(value: float, a: float, b: float) -> bool:
    return min(a, b) <= value <= max(a, b)


def through_point_n(
    range0: float, los0: float, point: tuple[float, float], goal: tuple[float, float], c: float
) -> float | None:
    """The smallest N that takes PN through ``point`` [m] on its way to a stationary goal at
    ``goal`` [m], from the start's range r0 [m] and LOS angle σ0 [rad], by (33); None when
    no N ≥ 1 does."""
    range_a = math.hypot(goal[0] - point[0], goal[1] - point[1])
    los_a = math.atan2(goal[1] - point[1], goal[0] - point[0])
    roots = solve_through_point(range0, los0, range_a, los_a, c)
    return roots[0] if roots else None


def solve_through_point(
    range0: float,
    los0: float,
    range_a: float,
    los_a: float,
    c: float,
    n_min: float = 1.01,
    n_max: float = 12.0,
    samples: int = 4000,
) -> list[float]:
    """Navigation constants N that take PN through point A on its way to a stationary goal. (33)

    ``(range0, los0)`` is the robot's start and ``(range_a, los_a)`` point A, both as range and
    LOS angle to the goal. Roots are bracketed on a grid of N and refined with Brent's method.
    Only roots for which σA lies between σ0 and that N's stable equilibrium are kept (the
    paper's validity condition). Returns them in increasing order; empty when none exists.
    """
    from scipy.optimize import brentq  # here: SciPy's optimisers take 0.3 s to import

    if range_a >= range0:
        raise ValueError("point A must be nearer the goal than the start")
    grid = np.linspace(n_min, n_max, samples)
    values = [through_point_residual(n, range0, los0, range_a, los_a, c) for n in grid]
    roots: list[float] = []
    for i in range(samples - 1):
        f0, f1 = values[i], values[i + 1]
        if math.isnan(f0) or math.isnan(f1) or f0 * f1 > 0.0:
            continue
        root = brentq(
            through_point_residual, grid[i], grid[i + 1], args=(range0, los0, range_a, los_a, c)
        )
        if _between(los_a, los0, stable_equilibrium_los(los0, root, c)):
            roots.append(float(root))
    return roots
