"""The PyBullet module, imported without the build banner it writes to stderr."""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator


def _import_quietly():
    """``import pybullet`` with file descriptor 2 pointed at /dev/null meanwhile.

    PyBullet's C code prints "pybullet build time: …" to stderr on import, which would
    break the CLI's promise of one line on stderr per error.
    """
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    try:
        stderr_fd = sys.__stderr__.fileno() if sys.__stderr__ else 2
        saved = os.dup(stderr_fd)
    except (OSError, ValueError):
        import pybullet

        return pybullet
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, stderr_fd)
        import pybullet
    finally:
        os.dup2(saved, stderr_fd)
        os.close(saved)
        os.close(devnull)
    return pybullet


pb = _import_quietly()


def _flush_c_stdio() -> None:
    with contextlib.suppress(Exception):
        ctypes.CDLL(None).fflush(None)


@contextlib.contextmanager
def silenced() -> Iterator[None]:
    """Point file descriptors 1 and 2 at /dev/null meanwhile: PyBullet's EGL plugin prints
    its vendor ("ven = …") and "Destroy EGL OpenGL window." from C code."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    try:
        fds = [s.fileno() for s in (sys.__stdout__, sys.__stderr__) if s is not None]
        saved = [os.dup(fd) for fd in fds]
    except (OSError, ValueError):
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            os.dup2(devnull, fd)
        yield
    finally:
        _flush_c_stdio()  # C's stdout is buffered when it is a pipe: empty it into /dev/null
        for fd, copy in zip(fds, saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)
