"""The exit statuses of ``pbtrack`` and its one-line messages."""

from __future__ import annotations

import sys

EXIT_OK = 0
EXIT_ENVIRONMENT = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130

MAX_MESSAGE = 400
"""Longest message printed [characters]: a hostile input is not echoed whole."""


def fail(message: str, status: int) -> int:
    """Say ``message`` in one line on stderr; give back ``status``."""
    line = " ".join(message.split())
    if len(line) > MAX_MESSAGE:  # keep the start (the file, the key) and the problem
        line = line[: MAX_MESSAGE // 2] + " … " + line[-MAX_MESSAGE // 2 :]
    print(f"pbtrack: {line}", file=sys.stderr)
    return status
