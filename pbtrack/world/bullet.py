"""The PyBullet module, imported without the build banner it writes to stderr."""

from __future__ import annotations

import os
import sys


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
