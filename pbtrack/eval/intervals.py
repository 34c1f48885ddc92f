"""The 95 % interval of a success rate, as the reports and the leaderboard give it."""

from __future__ import annotations

import math


def wilson(successes: int, n: int) -> tuple[float, float]:
    """The Wilson score 95 % interval (low, high) of ``successes`` in ``n`` ≥ 1 trials.

    SciPy's ``binomtest(successes, n).proportion_ci(method="wilson")``, computed as it
    computes it (Newcombe 1998, its ``_binom_wilson_conf_int``, without continuity
    correction) from its normal quantile: ``scipy.stats`` takes 0.7 s to import in every
    process that writes a report, ``scipy.special`` a third of that.
    ``tests/eval/test_report.py`` checks the two agree bit for bit.
    """
    from scipy.special import ndtri

    z = ndtri(0.975)
    p = successes / n
    denom = 2 * (n + z**2)
    center = (2 * n * p + z**2) / denom
    delta = z / denom * math.sqrt(4 * n * p * (1 - p) + z**2)
    low = 0.0 if successes == 0 else float(center - delta)
    high = 1.0 if successes == n else float(center + delta)
    return low, high
