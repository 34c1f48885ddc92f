"""``pbtrack eval``, ``report`` and ``suites``."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from pbtrack.cli.exits import EXIT_ENVIRONMENT, EXIT_INTERRUPTED, EXIT_OK, fail

MAX_WORKERS = 1024
"""The most worker processes ``pbtrack eval`` starts on one machine."""


def cmd_eval(args: argparse.Namespace, argv: Sequence[str] | None) -> int:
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
            overrides=args.overrides,
            row=_row(args),
        )
    except KeyboardInterrupt:
        return _interrupted(args, out)
    total = len(outcome.suite.episodes)
    print(
        f"{outcome.suite.name}: {outcome.ran} episodes run"
        + (f", {outcome.skipped} already done" if outcome.skipped else "")
        + f", {outcome.failed} failed of {total}, in {time.perf_counter() - started:.1f} s "
        f"with {args.workers} {args.executor} worker(s)\nreport: {out / 'summary.md'}"
    )
    from pbtrack.eval.results import ResultsLog

    return _capture_check(ResultsLog(out / "results.jsonl").read())


def _row(args: argparse.Namespace) -> tuple[str, dict] | None:
    """``--detector`` and ``--law`` as the one level of the suite's ``tracker`` factor."""
    from pbtrack.errors import ScenarioError

    overrides = {}
    if args.detector is not None:
        overrides["perception.detector"] = args.detector
    if args.law is not None:
        overrides["guidance.law"] = args.law
    if not overrides:
        if args.row is not None:
            raise ScenarioError("--row", None, "names the row of --detector or --law: give one")
        return None
    label = args.row or "mine"
    if not label.replace("_", "").replace("-", "").replace(".", "").isalnum():
        raise ScenarioError(
            "--row", None, f"letters, digits, '_', '-' and '.' only (got {label!r})"
        )
    return label, overrides


def _capture_check(records: Sequence[dict]) -> int:
    """Exit 1, saying so, where an episode is scored captured that never came within its
    capture radius (capture is the truth's: such a record is not to be trusted)."""
    from pbtrack.eval.report import captures_outside_the_radius

    outside = captures_outside_the_radius(records)
    if not outside:
        return EXIT_OK
    return fail(
        f"{len(outside)} episode(s) scored captured never came within the capture radius "
        f"(true minimum range above it): {', '.join(outside[:5])}",
        EXIT_ENVIRONMENT,
    )


def _interrupted(args: argparse.Namespace, out: Path) -> int:
    """Say what an interrupted ``pbtrack eval`` kept, and how to finish it."""
    results = out / "results.jsonl"
    kept = (
        f"every finished episode is in {results}"
        if results.is_file() and results.stat().st_size
        else "no episode had finished"
    )
    import shlex

    again = ["--log", args.log] if args.log else []
    for item in args.overrides:
        again += ["--set", item]
    for flag in ("detector", "law", "row"):
        if getattr(args, flag) is not None:
            again += [f"--{flag}", getattr(args, flag)]
    print(
        f"pbtrack: interrupted; {kept}; "
        f"`pbtrack eval {args.suite} --out {out} --resume"
        + "".join(f" {shlex.quote(word)}" for word in again)
        + "` finishes the suite",
        file=sys.stderr,
    )
    return EXIT_INTERRUPTED


def cmd_report(args: argparse.Namespace) -> int:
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
    return _capture_check(records)


def cmd_leaderboard(args: argparse.Namespace) -> int:
    from pbtrack.errors import ScenarioError
    from pbtrack.eval.leaderboard import entries, markdown, plot, to_csv
    from pbtrack.eval.results import ResultsLog
    from pbtrack.output.files import write_text

    records = []
    for folder in args.folders:
        results = ResultsLog(folder / "results.jsonl")
        if not results.path.is_file():
            raise ScenarioError(
                str(folder), None, "holds no results.jsonl (not a `pbtrack eval` folder?)"
            )
        records += results.read()
    table = entries(records)
    if not table:
        raise ScenarioError(
            str(args.folders[0]), None, "has no finished episode with a `tracker` factor to rank"
        )
    out = args.out or args.folders[0]
    out.mkdir(parents=True, exist_ok=True)
    sources = ", ".join(f"`{folder}`" for folder in args.folders)
    write_text(out / "leaderboard.md", f"# Leaderboard\n\nFrom {sources}.\n\n" + markdown(table))
    write_text(out / "leaderboard.csv", to_csv(table))
    plot(out / "leaderboard.png", table)
    rows = len({e.row for e in table})
    splits = len({e.split for e in table})
    print(f"{rows} rows × {splits} splits; wrote {out / 'leaderboard.md'}, .csv and .png")
    return EXIT_OK


def cmd_suites(args: argparse.Namespace) -> int:
    from pbtrack.eval.suite import bundled_suites, load_suite

    for name in bundled_suites():
        suite = load_suite(name)
        first = suite.description.strip().splitlines()
        print(f"{name:<10} {len(suite.episodes):>5} episodes  {first[0] if first else ''}")
    return EXIT_OK
