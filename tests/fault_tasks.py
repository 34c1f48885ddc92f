"""Episode tasks for fault tests, importable by spawned worker processes (tests/ is on their
path, as it is on the tests')."""

import os
import signal
import time
from pathlib import Path


def die_or_finish(spec):
    """Kill this worker when the spec says so (``die``: always; ``die_once``: the first
    time, remembered in the file ``mark``); otherwise finish after ``sleep`` seconds."""
    if spec.get("die") or (spec.get("die_once") and not Path(spec["mark"]).exists()):
        if spec.get("die_once"):
            Path(spec["mark"]).write_text("died")
        os.kill(os.getpid(), signal.SIGKILL)
    time.sleep(spec.get("sleep", 0.0))
    return {**spec, "status": "ok", "metrics": {}, "timing": {}}


def finish_then_hang_at_exit(spec):
    """Finish, leaving this worker deaf to SIGTERM and stuck in its interpreter's exit (as
    one caught in C code, or already past where a Python handler can run, is)."""
    import atexit

    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    atexit.register(time.sleep, 3600)
    return {**spec, "status": "ok", "metrics": {}, "timing": {}}
