"""A Ctrl-C (or SIGTERM, SIGHUP) that the command line received, remembered.

Python raises ``KeyboardInterrupt`` where the main thread happens to be when the signal
comes; where that is a callback run from C (a weakref's, a ``__del__``), Python prints
"Exception ignored" and the program goes on as if nothing had come. So the command line's
handlers also set a flag here, and what must not outlive a Ctrl-C looks at it: a run stops
at its next tick, an output folder is not published.
"""

from __future__ import annotations

_requested = False


def request() -> None:
    """Remember that the command was told to stop."""
    global _requested
    _requested = True


def requested() -> bool:
    """Whether the command was told to stop (since :func:`clear`)."""
    return _requested


def clear() -> None:
    global _requested
    _requested = False


def check() -> None:
    """Raise ``KeyboardInterrupt`` if the command was told to stop."""
    if _requested:
        raise KeyboardInterrupt
