"""The 95 % interval of a success rate, as the reports and the leaderboard give it."""

from __future__ import annotations


def wilson(successes: int, n: int) -> tuple[float, float]:
    """The Wilson score 95 % interval (low, high) of ``successes`` in ``n`` ≥ 1 trials,
    by SciPy (imported here, when a report is written: it takes over half a second)."""
    from scipy.stats import binomtest

    interval = binomtest(successes, n).proportion_ci(confidence_level=0.95, method="wilson")
    return float(interval.low), float(interval.high)
