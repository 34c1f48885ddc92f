"""The ``pbtrack`` command line. The only place where errors become messages and exit codes."""

from __future__ import annotations

import argparse
import logging
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from pbtrack import __version__

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pbtrack",
        description="A PyBullet robot chases a moving goal by proportional navigation.",
    )
    parser.add_argument("--version", action="version", version=f"pbtrack {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = commands.add_parser("run", help="run one scenario and write its outputs")
    run.add_argument("scenario", help="a scenario file, or a bundled name (`pbtrack scenarios`)")
    run.add_argument("--out", type=Path, help="output folder (default: runs/NAME-TIMESTAMP)")
    run.add_argument("--seed", type=int, help="replace the scenario's seed")
    _add_set(run)
    run.add_argument("--video", action="store_true", help="write camera.mp4 and topdown.mp4")
    run.add_argument("--frames", action="store_true", help="write frames/NNNNNN.png")

    commands.add_parser("scenarios", help="list the bundled scenarios")

    paper = commands.add_parser("paper", help="reproduce the paper's experiments")
    paper.add_argument("--out", type=Path, default=Path("runs/paper"), help="output folder")
    paper.add_argument(
        "--experiment",
        dest="experiments",
        action="append",
        metavar="NAME",
        help="run only this experiment (repeatable), e.g. paper/ex4_line",
    )
    _add_set(paper)

    evaluate = commands.add_parser(
        "eval", help="run a suite of episodes (scenario × factors × seeds) and summarise it"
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

    report = commands.add_parser("report", help="rebuild a suite's reports from results.jsonl")
    report.add_argument("folder", type=Path, help="the folder that `pbtrack eval` wrote")

    commands.add_parser("suites", help="list the bundled evaluation suites")
    return parser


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


def main(argv: Sequence[str] | None = None) -> int:
    args = _build_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    from pbtrack.errors import MissingExtraError, NotYetAvailableError, ScenarioError

    try:
        if args.command == "run":
            return _cmd_run(args)
        if args.command == "scenarios":
            return _cmd_scenarios()
        if args.command == "paper":
            return _cmd_paper(args)
        if args.command == "eval":
            return _cmd_eval(args, argv)
        if args.command == "report":
            return _cmd_report(args)
        if args.command == "suites":
            return _cmd_suites()
    except (ScenarioError, NotYetAvailableError, MissingExtraError) as exc:
        print(f"pbtrack: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("pbtrack: interrupted; files already written are complete", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the output was piped into something that stopped reading
        sys.stderr.close()
        return EXIT_OK
    raise AssertionError(args.command)  # pragma: no cover (argparse requires a command)


def _default_out(name: str) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    base = Path("runs") / f"{name.replace('/', '_')}-{stamp}"
    out, n = base, 1
    while out.exists():
        n += 1
        out = base.with_name(f"{base.name}-{n}")
    return out


def _cmd_run(args: argparse.Namespace) -> int:
    from pbtrack.config.load import load_scenario
    from pbtrack.errors import ScenarioError
    from pbtrack.output.run_dir import write_run
    from pbtrack.output.video import Recording
    from pbtrack.sim.runner import goal_path, run_scenario

    scenario = load_scenario(args.scenario, args.overrides, seed=args.seed)
    if (args.video or args.frames) and scenario.perception.mode != "vision":
        raise ScenarioError(
            args.scenario,
            "perception.mode",
            "--video and --frames record the onboard camera: they need 'vision' "
            "(add --set perception.mode=vision)",
        )
    out = args.out or _default_out(scenario.name)
    with Recording(out, scenario, goal_path(scenario), args.video, args.frames) as recording:
        result = run_scenario(scenario, sinks=[recording] if args.video or args.frames else ())
    write_run(out, result)
    m = result.metrics
    if m["captured"]:
        outcome = f"caught the goal at t = {m['capture_time']:.2f} s"
    else:
        outcome = (
            f"ended by {m['end_reason']} at t = {m['sim_time']:.2f} s, "
            f"min range {m['min_range']:.2f} m"
        )
    print(
        f"{scenario.name}: {outcome}; path {m['path_length']:.1f} m, final LOS "
        f"{m['final_los_deg']:.2f}°, {m['realtime_factor']:.3g}× real time\n"
        f"outputs in {out}"
    )
    return EXIT_OK


def _cmd_scenarios() -> int:
    from pbtrack.assets import bundled_scenarios
    from pbtrack.config.load import load_scenario

    names = bundled_scenarios()
    width = max(map(len, names), default=0)
    for name in names:
        description = load_scenario(name).description.strip().splitlines()
        print(f"{name:<{width}}  {description[0] if description else ''}")
    return EXIT_OK


def _cmd_paper(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from pbtrack.config.load import load_scenario, parse_override
    from pbtrack.paper import EXPERIMENTS, experiment_runs, run_paper

    overrides = dict(parse_override(text) for text in args.overrides)
    names = args.experiments or [name for name, _ in EXPERIMENTS]
    total = sum(len(experiment_runs(load_scenario(name, overrides))) for name in names)
    started = time.perf_counter()
    with tqdm(total=total, unit="run", disable=not sys.stderr.isatty()) as bar:

        def progress(experiment: str, label: str) -> None:
            bar.set_postfix_str(f"{Path(experiment).name} {label}")
            bar.update()

        rows = run_paper(args.out, overrides, names, on_run=progress)
    caught = sum(r.captured for r in rows)
    print(
        f"{len(rows)} runs, {caught} caught, in {time.perf_counter() - started:.1f} s\n"
        f"report: {args.out / 'paper.md'}"
    )
    return EXIT_OK


def _cmd_eval(args: argparse.Namespace, argv: Sequence[str] | None) -> int:
    import shlex
    import signal

    from pbtrack.errors import ScenarioError
    from pbtrack.eval.run import evaluate

    if args.workers < 1:
        raise ScenarioError("--workers", None, f"must be ≥ 1 (got {args.workers})")
    if args.retry_failed and not args.resume:
        raise ScenarioError("--retry-failed", None, "needs --resume")
    out = args.out or Path("runs") / "eval" / Path(args.suite).stem
    command = "pbtrack " + shlex.join(sys.argv[1:] if argv is None else list(argv))

    def stop(signum: int, frame: object) -> None:
        raise KeyboardInterrupt  # a SIGTERM (e.g. from a batch scheduler) stops like Ctrl-C

    previous = signal.signal(signal.SIGTERM, stop)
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
        )
    except KeyboardInterrupt:
        print(
            f"pbtrack: interrupted; every finished episode is in {out / 'results.jsonl'}; "
            f"`pbtrack eval {args.suite} --out {out} --resume` finishes the suite",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)
    total = len(outcome.suite.episodes)
    print(
        f"{outcome.suite.name}: {outcome.ran} episodes run"
        + (f", {outcome.skipped} already done" if outcome.skipped else "")
        + f", {outcome.failed} failed of {total}, in {time.perf_counter() - started:.1f} s "
        f"with {args.workers} {args.executor} worker(s)\nreport: {out / 'summary.md'}"
    )
    return EXIT_OK


def _cmd_report(args: argparse.Namespace) -> int:
    import json

    from pbtrack.errors import ScenarioError
    from pbtrack.eval.report import write_reports
    from pbtrack.eval.results import ResultsLog

    results = ResultsLog(args.folder / "results.jsonl")
    if not results.path.is_file():
        raise ScenarioError(
            str(args.folder), None, "holds no results.jsonl (not a `pbtrack eval` folder?)"
        )
    records = results.read()
    manifest = args.folder / "suite.json"
    meta = json.loads(manifest.read_text(encoding="utf-8")) if manifest.is_file() else {}
    title = f"Suite `{meta['suite']}`" if "suite" in meta else "Evaluation"
    written = write_reports(
        args.folder, records, title, meta.get("description", ""), meta.get("command", "")
    )
    print(f"{len(records)} episodes; wrote " + ", ".join(p.name for p in written))
    return EXIT_OK


def _cmd_suites() -> int:
    from pbtrack.eval.suite import bundled_suites, load_suite

    for name in bundled_suites():
        suite = load_suite(name)
        first = suite.description.strip().splitlines()
        print(f"{name:<10} {len(suite.episodes):>5} episodes  {first[0] if first else ''}")
    return EXIT_OK
