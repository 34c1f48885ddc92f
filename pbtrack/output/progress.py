"""``pbtrack run``'s progress on a terminal: simulated time against the duration, the mode
and the range, on one line that tqdm redraws at most ten times a second."""

from __future__ import annotations

import shutil
from typing import IO, TYPE_CHECKING

from tqdm import tqdm

if TYPE_CHECKING:
    from pbtrack.env.episode import Episode
    from pbtrack.env.types import Command, Observation
    from pbtrack.sim.evaluation import FrameRecord
    from pbtrack.tracker.tracker import Tracker

SHOW_EVERY = 15
"""Ticks between updates of the mode and range shown (a quarter second at 60 Hz)."""


class RunProgress:
    """A :class:`~pbtrack.sim.runner.RunLogger` that reads the run and writes nothing but
    the bar: the run is the same, byte for byte, with it or without it."""

    def __init__(self, episode: Episode, tracker: Tracker, stream: IO[str]) -> None:
        self._episode, self._tracker = episode, tracker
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

    def tick(self, observation: Observation, command: Command, frame: FrameRecord | None) -> None:
        if self._ticks % SHOW_EVERY == 0:
            self._show_state()
        self._ticks += 1
        self._bar.update(observation.t - self._bar.n)

    def _show_state(self) -> None:
        decision = self._tracker.last
        mode = decision.mode.value if decision is not None else "?"
        distance = self._episode.truth().target.range
        self._bar.postfix = f"{mode}, r = {distance:.2f} m"  # tqdm puts ", " before it

    def close(self) -> None:
        self._show_state()  # as the run ended
        self._bar.refresh()
        self._bar.close()
