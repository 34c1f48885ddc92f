"""What a ``with`` block closes: the base of pbtrack's objects that hold a resource (a
PyBullet client, an episode, a run with its observers)."""

from __future__ import annotations

from contextlib import AbstractContextManager
from types import TracebackType


class Closing(AbstractContextManager["Closing"]):
    """``with obj:`` gives ``obj`` and calls ``obj.close()`` on leaving, however it leaves."""

    def close(self) -> None:
        raise NotImplementedError

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
