"""Where a run's wall time goes, stage by stage (cheap enough to leave on)."""

from __future__ import annotations

import time


class Stopwatch:
    """Attributes the time since the previous lap to the named stage."""

    def __init__(self) -> None:
        self.totals: dict[str, float] = {}
        self._last = time.perf_counter()

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.totals[stage] = self.totals.get(stage, 0.0) + (now - self._last)
        self._last = now
