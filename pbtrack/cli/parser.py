"""The ``pbtrack`` command line's arguments: one parser, a sub-command each."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import NoReturn

from pbtrack import __version__
from pbtrack.cli.exits import EXIT_BAD_INPUT


class Parser(argparse.ArgumentParser):
    """argparse, with a wrong argument said in one line (and exit 2), like any bad input."""

    def error(self, message: str) -> NoReturn:
        command = self.prog.partition(" ")[2]  # "run" of "pbtrack run"; "" for pbtrack itself
        where = f"{command}: " if command else ""
        self.exit(EXIT_BAD_INPUT, f"pbtrack: {where}{message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="pbtrack",
        description="A PyBullet robot chases a moving goal by proportional navigation.",
    )
    parser.add_argument("--version", action="version", version=f"pbtrack {__version__}")
    parser.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        help="log what is done, step by step, and show the traceback of an internal error",
    )
    commands = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=Parser
    )
    _add_run_commands(commands)
    _add_eval_commands(commands)
    return parser


def _add_run_commands(commands: argparse._SubParsersAction) -> None:
    """``run``, and the commands around it: ``scenarios``, ``validate``, ``schema``,
    ``paper`` and ``dataset``."""

    run = _command(
        commands,
        "run",
        "run one scenario and write its outputs",
        "Run one scenario to its end (capture, timeout, escape or loss) and write its output "
        "folder: scenario.yaml, trajectory.csv, path.png, metrics.json (and frames.csv, "
        "los.png in vision mode). The folder appears, under its name, only when complete.",
    )
    run.add_argument("scenario", help="a scenario file, or a bundled name (`pbtrack scenarios`)")
    run.add_argument(
        "--out",
        type=Path,
        help="output folder, new or empty (default: runs/NAME-TIMESTAMP, numbered when taken)",
    )
    run.add_argument("--seed", type=int, help="replace the scenario's seed")
    run.add_argument(
        "--vary-start",
        action="store_true",
        help="draw the start from the seed (the scenario's per_seed, or its default ranges)",
    )
    _add_set(run)
    run.add_argument(
        "--video",
        action="store_true",
        help="write camera.mp4, topdown.mp4 and replay.mp4 (both, over plots)",
    )
    run.add_argument("--frames", action="store_true", help="write frames/NNNNNN.png")
    run.add_argument(
        "--log",
        choices=("mcap", "rerun"),
        help="also write the run as a log: mcap, run.mcap for Foxglove (the mcap extra); "
        "rerun, run.rrd for Rerun (the rerun extra)",
    )

    _add_check_commands(commands)
    _add_paper_command(commands)
    _add_dataset_command(commands)


def _add_check_commands(commands: argparse._SubParsersAction) -> None:
    """``scenarios``, ``validate`` and ``schema``."""
    _command(
        commands,
        "scenarios",
        "list the bundled scenarios",
        "List the bundled scenarios, one line each: the name `pbtrack run` takes, and what it is.",
    )

    validate = _command(
        commands,
        "validate",
        "check a scenario or a suite without running it",
        "Check a scenario file (or a suite: a file with `blocks`) and its overrides exactly as "
        "`pbtrack run` or `pbtrack eval` would, without running anything. Exit 0 and one "
        "line when it is valid, 2 and the problem otherwise.",
    )
    validate.add_argument("file", help="a scenario or suite file, or a bundled name")
    _add_set(validate)

    _command(
        commands,
        "schema",
        "print the scenario JSON Schema",
        "Print the JSON Schema of a scenario file, for editors that complete and check YAML "
        "(e.g. `pbtrack schema > pbtrack.schema.json`, then "
        "`# yaml-language-server: $schema=pbtrack.schema.json` at the top of a scenario).",
    )


def _add_paper_command(commands: argparse._SubParsersAction) -> None:
    paper = _command(
        commands,
        "paper",
        "reproduce the paper's experiments",
        "Run the paper's experiments (Ex. 1-6), every variant of each, and write one folder "
        "per run, one figure per experiment, paper.md and paper.json.",
    )
    paper.add_argument(
        "--out",
        type=Path,
        help="output folder, new or empty (default: runs/paper-TIMESTAMP)",
    )
    paper.add_argument(
        "--experiment",
        dest="experiments",
        action="append",
        metavar="NAME",
        help="run only this experiment (repeatable), e.g. paper/ex4_line",
    )
    _add_set(paper)


def _add_dataset_command(commands: argparse._SubParsersAction) -> None:
    dataset = _command(
        commands,
        "dataset",
        "write camera frames with the goal's true boxes, for training a detector",
        "Run a scenario, or every vision episode of a suite, and write each camera frame as "
        "it was seen (images/, PNG), its depth (depth/, 16-bit PNG in mm) and the goal's true "
        "box, outline and centre (annotations.json, COCO). The folder appears only when "
        "complete.",
    )
    dataset.add_argument("source", help="a scenario or a suite: a file, or a bundled name")
    dataset.add_argument("--out", type=Path, required=True, help="output folder, new or empty")
    dataset.add_argument("--seed", type=int, help="a scenario's seed (suites have their own)")
    _add_set(dataset)


def _add_eval_commands(commands: argparse._SubParsersAction) -> None:
    """``eval``, ``report``, ``leaderboard`` and ``suites``."""
    evaluate = _command(
        commands,
        "eval",
        "run a suite of episodes (scenario × factors × seeds) and summarise it",
        "Run every episode of a suite on worker processes (or Ray), append each result to "
        "results.jsonl the moment it finishes, and write summary.md, summary.csv and plots. "
        "One `pbtrack eval` at a time writes to a folder; --resume finishes an interrupted one.",
    )
    evaluate.add_argument("suite", help="a suite file, or a bundled name (`pbtrack suites`)")
    evaluate.add_argument("--out", type=Path, help="output folder (default: runs/eval/SUITE)")
    evaluate.add_argument(
        "--workers", type=int, default=_cpus(), help="worker processes (default: all cores)"
    )
    evaluate.add_argument("--executor", choices=("local", "ray"), default="local")
    evaluate.add_argument(
        "--address", help="a running Ray cluster's address (default: start a local Ray)"
    )
    evaluate.add_argument(
        "--resume", action="store_true", help="finish a suite that --out already holds"
    )
    evaluate.add_argument(
        "--retry-failed", action="store_true", help="with --resume, run failed episodes again"
    )
    evaluate.add_argument(
        "--log",
        choices=("mcap", "rerun"),
        help="also keep each episode's log in logs/ (as `pbtrack run --log`); off by default",
    )
    _add_set(evaluate)
    evaluate.add_argument(
        "--detector",
        help="score this detector (perception.detector: a registered name or module:attribute) "
        "as the one row of the suite's `tracker` factor, as `pbtrack leaderboard` ranks it",
    )
    evaluate.add_argument(
        "--law", help="... this guidance law (guidance.law), likewise (with --detector: both)"
    )
    evaluate.add_argument(
        "--row", help="the row's name with --detector or --law (default: mine)", default=None
    )
    report = _command(
        commands,
        "report",
        "rebuild a suite's reports from results.jsonl",
        "Rebuild summary.md, summary.csv and the plots of a `pbtrack eval` folder from its "
        "results.jsonl.",
    )
    report.add_argument("folder", type=Path, help="the folder that `pbtrack eval` wrote")

    _command(
        commands,
        "suites",
        "list the bundled evaluation suites",
        "List the bundled evaluation suites with their episode counts.",
    )
    _add_leaderboard(commands)


def _add_leaderboard(commands: argparse._SubParsersAction) -> None:
    """``leaderboard``."""
    board = _command(
        commands,
        "leaderboard",
        "rank a benchmark's rows across its splits",
        "Rank the rows (the `tracker` factor) of one or more `pbtrack eval` folders of a "
        "benchmark across its splits (the blocks): success (caught with no collision) with its "
        "95 % interval, capture, tracking and collision rates, wrong-target fraction, capture "
        "time. Writes leaderboard.md, leaderboard.csv and leaderboard.png.",
    )
    board.add_argument("folders", type=Path, nargs="+", help="folders that `pbtrack eval` wrote")
    board.add_argument(
        "--out", type=Path, help="where the leaderboard goes (default: the first folder)"
    )


def _command(
    commands: argparse._SubParsersAction, name: str, summary: str, description: str
) -> argparse.ArgumentParser:
    return commands.add_parser(name, help=summary, description=description)


def _cpus() -> int:
    import os

    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def _add_set(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key by its dotted path, e.g. guidance.N=4 (repeatable)",
    )
