"""The ``pbtrack`` command line. The only place where errors become messages and exit codes."""

from __future__ import annotations

import argparse
import errno
import functools
import logging
import signal
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from pbtrack import __version__

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130

log = logging.getLogger("pbtrack")


class _Parser(argparse.ArgumentParser):
    """argparse, with a wrong argument said in one line (and exit 2), like any bad input."""

    def error(self, message: str) -> NoReturn:
        command = self.prog.partition(" ")[2]  # "run" of "pbtrack run"; "" for pbtrack itself
        where = f"{command}: " if command else ""
        self.exit(EXIT_BAD_INPUT, f"pbtrack: {where}{message} (see {self.prog} --help)\n")


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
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
        dest="command", required=True, metavar="COMMAND", parser_class=_Parser
    )
    _add_run_commands(commands)
    _add_eval_commands(commands)
    return parser


def _add_run_commands(commands: argparse._SubParsersAction) -> None:
    """``run``, ``scenarios``, ``validate``, ``schema`` and ``paper``."""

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
    _add_dataset_command(commands)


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
    """``eval``, ``report`` and ``suites``."""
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


EXIT_ENVIRONMENT = 1


def main(argv: Sequence[str] | None = None) -> int:
    args = _build_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    from pbtrack.errors import MissingExtraError, NotYetAvailableError, PluginError, ScenarioError

    commands = {
        "run": _cmd_run,
        "scenarios": _cmd_scenarios,
        "validate": _cmd_validate,
        "schema": _cmd_schema,
        "paper": _cmd_paper,
        "dataset": _cmd_dataset,
        "eval": lambda a: _cmd_eval(a, argv),
        "report": _cmd_report,
        "suites": _cmd_suites,
    }
    previous = _stop_on_signals()
    try:
        return commands[args.command](args)
    except (ScenarioError, NotYetAvailableError, MissingExtraError) as exc:
        return _fail(str(exc), EXIT_BAD_INPUT)
    except PluginError as exc:  # the user's code failed: not pbtrack's defect
        if args.verbose:
            raise
        where = f"{exc.source}: " if exc.source else ""
        return _fail(f"{where}{exc} (run with -v for the traceback)", EXIT_ENVIRONMENT)
    except RecursionError:
        return _fail("the input is nested too deeply to be read", EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        return _fail("interrupted; nothing half-written was left", EXIT_INTERRUPTED)
    except BrokenPipeError:  # the output was piped into something that stopped reading
        sys.stderr.close()
        return EXIT_OK
    except OSError as exc:  # the environment failed: disk full, permission denied, …
        where = f"{exc.filename}: " if exc.filename else ""
        status = EXIT_BAD_INPUT if exc.errno == errno.ENAMETOOLONG else EXIT_ENVIRONMENT
        return _fail(f"{where}{exc.strerror or exc}", status)
    except MemoryError:
        return _fail("out of memory", EXIT_ENVIRONMENT)
    except Exception as exc:  # a defect of pbtrack's: one line, the traceback with -v
        if args.verbose:
            raise
        return _fail(
            f"internal error: {type(exc).__name__}: {exc} (run with -v for the traceback, "
            "and please report it)",
            EXIT_ENVIRONMENT,
        )
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


MAX_MESSAGE = 400
"""Longest message printed [characters]: a hostile input is not echoed whole."""


def _fail(message: str, status: int) -> int:
    line = " ".join(message.split())
    if len(line) > MAX_MESSAGE:  # keep the start (the file, the key) and the problem
        line = line[: MAX_MESSAGE // 2] + " … " + line[-MAX_MESSAGE // 2 :]
    print(f"pbtrack: {line}", file=sys.stderr)
    return status


def _stop_on_signals() -> dict[int, Any]:
    """SIGTERM (a batch scheduler, ``timeout``, ``docker stop``) and SIGHUP stop a command
    as Ctrl-C does: what is half-written is removed and the command says so. Returns the
    handlers they had, to put back."""

    def stop(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    previous = {}
    for name in ("SIGTERM", "SIGHUP"):
        if hasattr(signal, name):
            signum = getattr(signal, name)
            previous[signum] = signal.signal(signum, stop)
    return previous


def _cmd_run(args: argparse.Namespace) -> int:
    from pbtrack.env.episode import scenario_obstacles
    from pbtrack.errors import ScenarioError
    from pbtrack.output.folders import StagedFolder, default_folder
    from pbtrack.output.run_dir import write_run
    from pbtrack.output.video import Recording
    from pbtrack.resolve import load_scenario
    from pbtrack.sim.runner import run_scenario

    scenario = load_scenario(args.scenario, args.overrides, seed=args.seed)
    if (args.video or args.frames) and scenario.perception.mode != "vision":
        raise ScenarioError(
            args.scenario,
            "perception.mode",
            "--video and --frames record the onboard camera: they need 'vision' "
            "(add --set perception.mode=vision)",
        )
    if args.video and (scenario.camera.width % 2 or scenario.camera.height % 2):
        raise ScenarioError(
            args.scenario,
            "camera.width",
            "--video needs an even camera.width and camera.height (H.264's 4:2:0 colour) "
            f"(got {scenario.camera.width}×{scenario.camera.height})",
        )
    try:  # a random field or distractors that cannot be placed: now, naming the file
        scenario_obstacles(scenario)
    except ScenarioError as exc:
        raise ScenarioError(args.scenario, exc.key, exc.problem) from None
    makers = _run_loggers(args.log)
    out = args.out if args.out is not None else default_folder(scenario.name)
    log.info("running %s (seed %d) into %s", scenario.name, scenario.seed, out)
    with StagedFolder(out, numbered=args.out is None) as folder:
        staging = folder.staging
        with Recording(staging, scenario, args.video, args.frames) as recording:
            result = run_scenario(
                scenario,
                sinks=[recording] if args.video or args.frames else (),
                logs=[functools.partial(make, staging) for make in makers],
            )
        write_run(staging, result)
    m = result.metrics
    if m["captured"]:
        outcome = f"caught the goal at t = {m['capture_time']:.2f} s"
    else:
        outcome = (
            f"ended ({m['end_reason']}) at t = {m['sim_time']:.2f} s, "
            f"min range {m['min_range']:.2f} m"
        )
    print(
        f"{scenario.name}: {outcome}; path {m['path_length']:.1f} m, final LOS "
        f"{m['final_los_deg']:.2f}°, {m['realtime_factor']:.3g}× real time\n"
        f"outputs in {folder.path}"
    )
    return EXIT_OK


def _run_loggers(log_format: str | None) -> list[Callable[..., Any]]:
    """Makers of a run's loggers, each called with the staging folder, the episode and the
    tracker: the log asked for (its extra checked now, before the run) and, on a terminal,
    the progress line (nothing in a pipe, a log or CI)."""
    makers: list[Callable[..., Any]] = []
    if log_format == "mcap":
        from pbtrack.output.mcap_log import McapLog, require_foxglove

        require_foxglove()
        makers.append(
            lambda staging, episode, tracker: McapLog(staging / "run.mcap", episode, tracker)
        )
    elif log_format == "rerun":
        from pbtrack.output.rerun_log import RerunLog, require_rerun

        require_rerun()
        makers.append(
            lambda staging, episode, tracker: RerunLog(staging / "run.rrd", episode, tracker)
        )
    if sys.stderr.isatty():
        from pbtrack.output.progress import RunProgress

        makers.append(lambda staging, episode, tracker: RunProgress(episode, tracker, sys.stderr))
    return makers


def _cmd_dataset(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from pbtrack.config.load import read_scenario_mapping, resolve_scenario_path
    from pbtrack.env.episode import scenario_obstacles
    from pbtrack.errors import ScenarioError
    from pbtrack.eval.suite import bundled_suites, load_suite
    from pbtrack.output.dataset import Coco, DatasetLog
    from pbtrack.output.folders import StagedFolder
    from pbtrack.resolve import load_scenario
    from pbtrack.sim.runner import run_scenario
    from pbtrack.world import World

    source = args.source
    is_suite = source.removesuffix(".yaml") in bundled_suites()
    if not is_suite:
        path = resolve_scenario_path(source)
        is_suite = "blocks" in read_scenario_mapping(path, source)
    if is_suite:
        if args.seed is not None:
            raise ScenarioError("--seed", None, "a suite has its own seeds; leave --seed out")
        suite = load_suite(source, args.overrides)
        runs = [(e.id, load_scenario(e.base, e.overrides, seed=e.seed)) for e in suite.episodes]
    else:
        runs = [(source, load_scenario(source, args.overrides, seed=args.seed))]
    vision = [(label, s) for label, s in runs if s.perception.mode == "vision"]
    if not vision:
        raise ScenarioError(
            source, "perception.mode", "the dataset is camera frames: it needs 'vision'"
        )
    for label, scenario in vision:  # a field that cannot be placed: now, naming the episode
        try:
            scenario_obstacles(scenario)
        except ScenarioError as exc:
            raise ScenarioError(f"{source} ({label})", exc.key, exc.problem) from None
    if len(vision) < len(runs):
        left_out = len(runs) - len(vision)
        print(
            f"pbtrack: {left_out} oracle episode{'s' * (left_out > 1)} left out (no camera)",
            file=sys.stderr,
        )
    coco = Coco(f"pbtrack dataset {source}")
    with StagedFolder(args.out) as folder, World() as world:
        for label, scenario in tqdm(vision, desc="episodes", unit="episode", disable=None):
            logs = [
                lambda episode, tracker, label=label: DatasetLog(
                    folder.staging, label, coco, episode, tracker
                )
            ]
            run_scenario(scenario, world, logs=logs)
        coco.write(folder.staging / "annotations.json")
    images, boxes = len(coco.data["images"]), len(coco.data["annotations"])
    episodes = f"{len(vision)} episode{'s' * (len(vision) > 1)}"
    print(f"{images} frames, {boxes} with the goal's box, of {episodes}: {folder.path}")
    return EXIT_OK


def _cmd_validate(args: argparse.Namespace) -> int:
    from pbtrack.eval.suite import validate_file

    print(validate_file(args.file, args.overrides))
    return EXIT_OK


def _cmd_schema(args: argparse.Namespace) -> int:
    import json

    from pbtrack.config.reference import json_schema

    print(json.dumps(json_schema(), indent=2, ensure_ascii=False))
    return EXIT_OK


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from pbtrack.assets import bundled_scenarios
    from pbtrack.resolve import load_scenario

    names = bundled_scenarios()
    width = max(map(len, names), default=0)
    for name in names:
        description = load_scenario(name).description.strip().splitlines()
        print(f"{name:<{width}}  {description[0] if description else ''}")
    return EXIT_OK


def _cmd_paper(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from pbtrack.config.load import parse_override
    from pbtrack.output.folders import StagedFolder, default_folder
    from pbtrack.paper import EXPERIMENTS, experiment_runs, run_paper
    from pbtrack.resolve import load_scenario

    overrides = dict(parse_override(text) for text in args.overrides)
    names = list(
        dict.fromkeys(n.removesuffix(".yaml") for n in args.experiments)
        if args.experiments
        else (name for name, _ in EXPERIMENTS)
    )
    total = sum(len(experiment_runs(load_scenario(name, overrides))) for name in names)
    started = time.perf_counter()
    out = args.out if args.out is not None else default_folder("paper")
    with (
        StagedFolder(out, numbered=args.out is None) as folder,
        tqdm(total=total, unit="run", disable=not sys.stderr.isatty()) as bar,
    ):

        def progress(experiment: str, label: str) -> None:
            bar.set_postfix_str(f"{Path(experiment).name} {label}")
            bar.update()
            log.info("%s: %s done", experiment, label)

        rows = run_paper(folder.staging, overrides, names, on_run=progress)
    assert folder.path is not None
    caught = sum(r.captured for r in rows)
    print(
        f"{len(rows)} runs, {caught} caught, in {time.perf_counter() - started:.1f} s\n"
        f"report: {folder.path / 'paper.md'}"
    )
    return EXIT_OK


MAX_WORKERS = 1024
"""The most worker processes ``pbtrack eval`` starts on one machine."""


def _cmd_eval(args: argparse.Namespace, argv: Sequence[str] | None) -> int:
    import shlex

    from pbtrack.errors import ScenarioError
    from pbtrack.eval.run import evaluate

    if args.workers < 1:
        raise ScenarioError("--workers", None, f"must be ≥ 1 (got {args.workers})")
    if args.workers > MAX_WORKERS:
        raise ScenarioError("--workers", None, f"must be ≤ {MAX_WORKERS} (got {args.workers})")
    if args.retry_failed and not args.resume:
        raise ScenarioError("--retry-failed", None, "needs --resume")
    if args.address is not None and not args.address.strip():
        raise ScenarioError("--address", None, "expected HOST:PORT (got '')")
    if args.address and args.executor != "ray":
        raise ScenarioError("--address", None, "joins a Ray cluster: it needs --executor ray")
    out = args.out or Path("runs") / "eval" / Path(args.suite).stem
    command = "pbtrack " + shlex.join(sys.argv[1:] if argv is None else list(argv))
    if args.log == "mcap":
        from pbtrack.output.mcap_log import require_foxglove

        require_foxglove()  # before any episode: a missing extra is said at once
    elif args.log == "rerun":
        from pbtrack.output.rerun_log import require_rerun

        require_rerun()

    started = time.perf_counter()
    try:
        outcome = evaluate(
            args.suite,
            out,
            workers=args.workers,
            executor=args.executor,
            address=args.address,
            resume=args.resume,
            retry_failed=args.retry_failed,
            progress=sys.stderr.isatty(),
            command=command,
            log_format=args.log,
        )
    except KeyboardInterrupt:
        results = out / "results.jsonl"
        kept = (
            f"every finished episode is in {results}"
            if results.is_file() and results.stat().st_size
            else "no episode had finished"
        )
        print(
            f"pbtrack: interrupted; {kept}; "
            f"`pbtrack eval {args.suite} --out {out} --resume"
            + (f" --log {args.log}" if args.log else "")
            + "` finishes the suite",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    total = len(outcome.suite.episodes)
    print(
        f"{outcome.suite.name}: {outcome.ran} episodes run"
        + (f", {outcome.skipped} already done" if outcome.skipped else "")
        + f", {outcome.failed} failed of {total}, in {time.perf_counter() - started:.1f} s "
        f"with {args.workers} {args.executor} worker(s)\nreport: {out / 'summary.md'}"
    )
    return EXIT_OK


def _cmd_report(args: argparse.Namespace) -> int:
    from pbtrack.errors import ScenarioError
    from pbtrack.eval.report import write_reports
    from pbtrack.eval.results import ResultsLog, read_manifest

    if not args.folder.is_dir():
        raise ScenarioError(
            str(args.folder), None, "does not exist (name a folder that `pbtrack eval` wrote)"
        )
    results = ResultsLog(args.folder / "results.jsonl")
    if not results.path.exists():
        raise ScenarioError(
            str(args.folder), None, "holds no results.jsonl (not a `pbtrack eval` folder?)"
        )
    records = results.read()
    manifest = args.folder / "suite.json"
    meta = read_manifest(manifest) if manifest.exists() else {}
    title = f"Suite `{meta['suite']}`" if "suite" in meta else "Evaluation"
    written = write_reports(
        args.folder,
        records,
        title,
        str(meta.get("description", "")),
        str(meta.get("command", "")),
    )
    print(f"{len(records)} episodes; wrote " + ", ".join(p.name for p in written))
    return EXIT_OK


def _cmd_suites(args: argparse.Namespace) -> int:
    from pbtrack.eval.suite import bundled_suites, load_suite

    for name in bundled_suites():
        suite = load_suite(name)
        first = suite.description.strip().splitlines()
        print(f"{name:<10} {len(suite.episodes):>5} episodes  {first[0] if first else ''}")
    return EXIT_OK
