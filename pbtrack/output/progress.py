"""``pbtrack run``'s progress on a terminal: simulated time against the duration, the mode
and the range, on one line that tqdm redraws at most ten times a second."""

from __future__ import annotations

import shutil
from typing import IO, TYPE_CHECKING

from tqdm import tqdm

if TYPE_CHECKING:
    from pbtrack.env.episode import Episode
    from pbtrack.sim.tick import Tick

SHOW_EVERY = 15
"""Ticks between updates of the mode and range shown (a quarter second at 60 Hz)."""


class RunProgress:
    """An :class:`~pbtrack.sim.tick.Observer` that reads the run and writes nothing but the
    bar: the run is the same, byte for byte, with it or without it."""

    def __init__(self, episode: Episode, stream: IO[str]) -> None:
        self._episode = episode
        self._last: Tick | None = None
        scenario = episode.scenario
        size = shutil.get_terminal_size()  # 80 × 24 where the terminal gives none (tqdm: 0)
        self._bar = tqdm(
            total=scenario.world.duration,
            desc=scenario.name,
            unit="s",
            bar_format="{desc} {percentage:3.0f}%|{bar}| t = {n:.1f} of {total:.0f} s{postfix} "
            "[{elapsed}<{remaining}]",
            file=stream,
            ncols=size.columns,
            nrows=size.lines,
            leave=True,
        )
        self._ticks = 0

    def on_tick(self, tick: Tick) -> None:
        self._last = tick
        if self._ticks % SHOW_EVERY == 0:
            self._show_state()
        self._ticks += 1
        self._bar.update(tick.t - self._bar.n)

    def _show_state(self) -> None:
        tick = self._last
        decision = tick.decision if tick is not None else None
        mode = decision.mode.value if decision is not None else "?"
        distance = (tick.truth if tick is not None else self._episode.truth()).target.range
        self._bar.postfix = f"{mode}, r = {distance:.2f} m"  # tqdm puts ", " before it

    def close(self) -> None:
        self._show_state()  # as the run ended
        self._bar.refresh()
        self._bar.close()
