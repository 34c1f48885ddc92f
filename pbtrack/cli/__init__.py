"""The ``pbtrack`` command line. The only place where errors become messages and exit codes."""

from __future__ import annotations

import errno
import logging
import signal
import sys
from collections.abc import Sequence
from typing import Any

from pbtrack import interrupts
from pbtrack.cli.eval_commands import cmd_eval, cmd_leaderboard, cmd_report, cmd_suites
from pbtrack.cli.exits import (
    EXIT_BAD_INPUT,
    EXIT_ENVIRONMENT,
    EXIT_INTERRUPTED,
    EXIT_OK,
    fail,
)
from pbtrack.cli.parser import build_parser
from pbtrack.cli.run_commands import (
    cmd_dataset,
    cmd_paper,
    cmd_run,
    cmd_scenarios,
    cmd_schema,
    cmd_validate,
)

log = logging.getLogger("pbtrack")


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    from pbtrack.errors import MissingExtraError, NotYetAvailableError, PluginError, ScenarioError

    commands = {
        "run": cmd_run,
        "scenarios": cmd_scenarios,
        "validate": cmd_validate,
        "schema": cmd_schema,
        "paper": cmd_paper,
        "dataset": cmd_dataset,
        "eval": lambda a: cmd_eval(a, argv),
        "report": cmd_report,
        "leaderboard": cmd_leaderboard,
        "suites": cmd_suites,
    }
    previous = _stop_on_signals()
    try:
        return commands[args.command](args)
    except (ScenarioError, NotYetAvailableError, MissingExtraError) as exc:
        return fail(str(exc), EXIT_BAD_INPUT)
    except PluginError as exc:  # the user's code failed: not pbtrack's defect
        if args.verbose:
            raise
        where = f"{exc.source}: " if exc.source else ""
        return fail(f"{where}{exc} (run with -v for the traceback)", EXIT_ENVIRONMENT)
    except RecursionError:
        return fail("the input is nested too deeply to be read", EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        return fail("interrupted; nothing half-written was left", EXIT_INTERRUPTED)
    except BrokenPipeError:  # the output was piped into something that stopped reading
        sys.stderr.close()
        return EXIT_OK
    except OSError as exc:  # the environment failed: disk full, permission denied, …
        where = f"{exc.filename}: " if exc.filename else ""
        status = EXIT_BAD_INPUT if exc.errno == errno.ENAMETOOLONG else EXIT_ENVIRONMENT
        return fail(f"{where}{exc.strerror or exc}", status)
    except MemoryError:
        return fail("out of memory", EXIT_ENVIRONMENT)
    except Exception as exc:  # a defect of pbtrack's: one line, the traceback with -v
        if args.verbose:
            raise
        return fail(
            f"internal error: {type(exc).__name__}: {exc} (run with -v for the traceback, "
            "and please report it)",
            EXIT_ENVIRONMENT,
        )
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        interrupts.clear()


def _stop_on_signals() -> dict[int, Any]:
    """SIGTERM (a batch scheduler, ``timeout``, ``docker stop``) and SIGHUP stop a command
    as Ctrl-C does: what is half-written is removed and the command says so. Each, Ctrl-C
    included (unless it is ignored, as in a background job), is also remembered
    (:mod:`pbtrack.interrupts`), for where Python swallows the ``KeyboardInterrupt``.
    Returns the handlers they had, to put back."""

    def stop(signum: int, frame: object) -> None:
        interrupts.request()
        raise KeyboardInterrupt

    interrupts.clear()
    previous = {}
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        previous[signal.SIGINT] = signal.signal(signal.SIGINT, stop)
    for name in ("SIGTERM", "SIGHUP"):
        if hasattr(signal, name):
            signum = getattr(signal, name)
            previous[signum] = signal.signal(signum, stop)
    return previous


__all__ = ["EXIT_BAD_INPUT", "EXIT_ENVIRONMENT", "EXIT_INTERRUPTED", "EXIT_OK", "main"]
