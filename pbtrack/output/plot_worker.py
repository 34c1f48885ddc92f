"""A run's figures drawn on another core: a child forked when ``pbtrack run`` starts imports
matplotlib (half a second) while the run itself loads and simulates, then draws the figures
it is sent.

The jobs reach it as plain data (:func:`plain`: a scenario's sections, obstacles and the
avoidance's records as attribute namespaces), so that the child never imports the schema
and pydantic (a third of a second more on its path). Where a child cannot be forked (no
``os.fork``, one core) or fails, the figures are drawn in this process instead: the files
are the same either way. The child ignores Ctrl-C (the parent's to handle: it ends the
child before it cleans up) and ends by itself when the parent goes (its pipe closes).
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import pickle
import signal
import sys
from collections.abc import Sequence
from types import SimpleNamespace
from typing import Any

from pbtrack.closing import Closing

Job = tuple[str, tuple[Any, ...], dict[str, Any]]
"""A figure to draw: the name of a function of :mod:`pbtrack.output.plots`, its arguments."""


def draw(jobs: Sequence[Job]) -> None:
    """Draw ``jobs`` here, in this process."""
    from pbtrack.output import plots

    for name, args, kwargs in jobs:
        getattr(plots, name)(*args, **kwargs)


class Plain(SimpleNamespace):
    """A model's or a dataclass's fields as attributes, for the child (see :func:`plain`)."""


def plain(value: Any) -> Any:
    """``value`` with every pydantic model and dataclass in it (in lists, tuples and dicts)
    replaced by a :class:`Plain` of its fields (and a dataclass's properties, evaluated):
    what the figures read of them, unpickled without importing the modules that define
    them."""
    if hasattr(type(value), "model_fields"):  # a pydantic model
        return Plain(**{name: plain(getattr(value, name)) for name in type(value).model_fields})
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        names = [f.name for f in dataclasses.fields(value)]
        names += [n for n, a in vars(type(value)).items() if isinstance(a, property)]
        return Plain(**{name: plain(getattr(value, name)) for name in names})
    if type(value) in (list, tuple):  # exactly: a named tuple, say, goes as it is
        return type(value)(plain(item) for item in value)
    if type(value) is dict:
        return {key: plain(item) for key, item in value.items()}
    return value  # anything else as it is: the child imports what it needs to unpickle it


class PlotWorker(Closing):
    """``with PlotWorker() as plots: ... plots.start(jobs); ...; plots.finish()``: the
    jobs drawn by the child (or here, where there is none)."""

    def __init__(self) -> None:
        self._pid: int | None = None
        self._send = self._receive = -1
        self._jobs: list[Job] = []
        if not hasattr(os, "fork") or (os.cpu_count() or 1) < 2:
            return
        jobs_r, jobs_w = os.pipe()
        done_r, done_w = os.pipe()
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the child: never returns
            os.close(jobs_w)
            os.close(done_r)
            _child(jobs_r, done_w)
        os.close(jobs_r)
        os.close(done_w)
        self._pid, self._send, self._receive = pid, jobs_w, done_r

    @classmethod
    def here(cls) -> PlotWorker:
        """One that draws in this process (no child)."""
        worker = cls.__new__(cls)
        worker._pid, worker._send, worker._receive, worker._jobs = None, -1, -1, []
        return worker

    def start(self, jobs: Sequence[Job]) -> None:
        """Hand ``jobs`` (each writes its own file) to the child, which draws them while
        this process goes on; :meth:`finish` waits for them."""
        self._jobs = list(jobs)
        if self._pid is None:
            return
        try:
            with open(self._send, "wb", closefd=True) as pipe:
                self._send = -1
                pickle.dump(plain(self._jobs), pipe, protocol=pickle.HIGHEST_PROTOCOL)
        except (OSError, pickle.PicklingError):
            self.close()

    def finish(self) -> None:
        """Wait for the child to draw the jobs; draw them here where it could not (it
        failed, or is gone), or where there is no child."""
        reply = b""
        if self._pid is not None and self._receive >= 0:
            with contextlib.suppress(OSError), open(self._receive, "rb", closefd=True) as pipe:
                self._receive = -1
                reply = pipe.read()
        self.close()
        if reply != b"ok":
            draw(self._jobs)

    def close(self) -> None:
        """End the child, if it is still there (an interrupted run: before the folder it
        writes into is removed)."""
        for fd in (self._send, self._receive):
            if fd >= 0:
                os.close(fd)
        self._send = self._receive = -1
        if self._pid is not None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(self._pid, signal.SIGKILL)
            self._reap()

    def _reap(self) -> None:
        if self._pid is not None:
            with contextlib.suppress(ChildProcessError):
                os.waitpid(self._pid, 0)
            self._pid = None


def _child(jobs_r: int, done_w: int) -> None:
    """Import what drawing needs, wait for the jobs, draw them, say ``ok``; end at once."""
    status = 1
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        from pbtrack.output import plots  # noqa: F401  (matplotlib: the slow part)

        with open(jobs_r, "rb") as pipe:
            data = pipe.read()
        if data:  # nothing: the parent went without asking for figures
            draw(pickle.loads(data))
            os.write(done_w, b"ok")
        status = 0
    except BaseException as exc:  # the parent draws them itself: say why, in one line
        with contextlib.suppress(Exception):
            why = f"{type(exc).__name__}: {exc}".splitlines()[0]
            sys.stderr.write(f"pbtrack: the plot worker failed ({why}); drawing here\n")
    finally:
        os._exit(status)
