"""``pbtrack eval``: run a suite into a folder, resumably, and write its reports."""

from __future__ import annotations

import contextlib
import logging
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from pbtrack.errors import ScenarioError
from pbtrack.eval.executors import ray_session, registered_plugins, run_local, run_ray
from pbtrack.eval.report import write_reports
from pbtrack.eval.results import LOCK_NAME, FolderLock, ResultsLog, read_manifest
from pbtrack.eval.suite import Suite, bundled_suites, load_suite, resolve_suite_path
from pbtrack.output.files import atomic_open, write_json
from pbtrack.output.folders import check_not_current, check_not_inside_results, make_folder

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class EvalOutcome:
    suite: Suite
    ran: int  # episodes run now
    skipped: int  # already in results.jsonl (resumed)
    failed: int  # failed episodes in results.jsonl, all told
    reports: list[Path]


def evaluate(
    suite_name: str,
    out: Path,
    *,
    workers: int,
    executor: str = "local",
    address: str | None = None,
    resume: bool = False,
    retry_failed: bool = False,
    progress: bool = False,
    command: str = "",
    log_format: str | None = None,
    overrides: Sequence[str] = (),
    row: tuple[str, dict[str, Any]] | None = None,
) -> EvalOutcome:
    """Run every episode of the suite not yet in ``out/results.jsonl``, then the reports;
    with ``log_format`` (``mcap`` or ``rerun``), each episode's log too, in ``out/logs/``.
    ``overrides`` (``KEY=VALUE``) apply to every episode; ``row`` replaces the suite's
    ``tracker`` factor (see :func:`~pbtrack.eval.suite.load_suite`).

    Raises:
        ScenarioError: a bad suite, or an ``out`` that holds another suite's results (or
            any results, without ``resume``).
    """
    suite = load_suite(suite_name, overrides, row=row)
    source = resolve_suite_path(suite_name)
    if out.exists() and not out.is_dir():
        raise ScenarioError(str(out), None, "is a file, not a folder; choose another --out")
    check_not_inside_results(out)
    check_not_current(out)
    if resume and not out.is_dir():
        raise ScenarioError(
            str(out), None, "does not exist: there is nothing to resume (leave --resume out)"
        )
    registered_plugins()  # one the workers could not import: said before the folder is made
    connected = ray_session(workers, address) if executor == "ray" else contextlib.nullcontext()
    with connected:
        make_folder(out)
        with FolderLock(out):
            return _evaluate(
                suite,
                source,
                out,
                workers,
                executor,
                resume,
                retry_failed,
                progress,
                command,
                log_format,
            )


def _evaluate(
    suite: Suite,
    source: Path,
    out: Path,
    workers: int,
    executor: str,
    resume: bool,
    retry_failed: bool,
    progress: bool,
    command: str,
    log_format: str | None = None,
) -> EvalOutcome:
    results = ResultsLog(out / "results.jsonl")
    records = _check_folder(suite, out, results, resume, log_format)
    _write_suite_files(suite, source, out, command, log_format)
    results.repair()  # a last line cut short (read() has said so) goes before appending
    if retry_failed and any(r["status"] != "ok" for r in records):
        records = [r for r in records if r["status"] == "ok"]
        results.rewrite(records)
    done = {r["id"] for r in records}
    todo = [e.spec() for e in suite.episodes if e.id not in done]
    if log_format is not None:  # where each worker writes its episode's log
        (out / "logs").mkdir(exist_ok=True)
        for spec in todo:
            spec["log"] = {"format": log_format, "folder": str((out / "logs").absolute())}
    failed = sum(r["status"] != "ok" for r in records)
    with (
        results,
        tqdm(
            total=len(suite.episodes),
            initial=len(suite.episodes) - len(todo),
            unit="episode",
            disable=not progress,
            dynamic_ncols=True,
        ) as bar,
    ):
        bar.set_postfix(failed=failed)

        def on_record(record: dict[str, Any]) -> None:
            nonlocal failed
            results.append(record)
            log.info("episode %s: %s", record["id"], record["status"])
            if record["status"] != "ok":
                failed += 1
                bar.set_postfix(failed=failed)
                log.warning("episode %s failed: %s", record["id"], record.get("error"))
            bar.update()

        try:
            if todo and executor == "ray":
                run_ray(todo, workers, on_record)
            elif todo:
                run_local(todo, workers, on_record)
        finally:
            _remove_partial_logs(out)
    reports = write_reports(
        out, results.read(), f"Suite `{suite.name}`", suite.description, command
    )
    return EvalOutcome(suite, len(todo), len(done), failed, reports)


def _write_suite_files(
    suite: Suite, source: Path, out: Path, command: str, log_format: str | None
) -> None:
    """suite.json (what ran, and how) and suite.yaml (the suite as written)."""
    write_json(
        out / "suite.json",
        {
            "suite": suite.name,
            "source": _portable(source),
            "description": suite.description,
            "digest": suite.digest,
            "episodes": len(suite.episodes),
            "command": command,
            "log": log_format,
        },
    )
    _remove_partial_logs(out)  # of workers stopped mid-episode (Ctrl-C, a kill)
    with atomic_open(out / "suite.yaml") as f, open(source, encoding="utf-8") as src:
        shutil.copyfileobj(src, f)


def _remove_partial_logs(out: Path) -> None:
    """Episode logs left half-written by workers that were stopped: one eval at a time
    writes to ``out`` (its lock), so none of them is being written now."""
    logs = out / "logs"
    if logs.is_dir():
        for partial in logs.glob(".*.partial-*"):
            partial.unlink(missing_ok=True)


def _check_folder(
    suite: Suite, out: Path, results: ResultsLog, resume: bool, log_format: str | None = None
) -> list[dict[str, Any]]:
    """The records ``out`` already holds for ``suite``, checked before anything is written:
    an ``out`` that holds anything needs ``resume``, and then the same suite's manifest, only
    its episodes, and the same ``--log`` (a folder's episodes are all logged alike)."""
    held = [p.name for p in out.iterdir() if p.name != LOCK_NAME]
    if not held:
        return []
    if not resume:
        raise ScenarioError(
            str(out),
            None,
            "already exists and is not empty: add --resume to finish the suite it holds, "
            "or choose another --out",
        )
    previous = read_manifest(out / "suite.json")
    if previous.get("digest") != suite.digest:
        raise ScenarioError(
            str(out),
            None,
            f"holds results of another suite or another definition of it "
            f"({previous.get('suite')!r}, digest {previous.get('digest')}, now "
            f"{suite.digest}); choose another --out",
        )
    logged = previous.get("log")
    if logged != log_format:
        wanted = f"--log {logged}" if logged else "no --log"
        raise ScenarioError(
            str(out),
            "--log",
            f"its episodes were run with {wanted}: resume with {wanted}, so that every "
            "episode is logged alike",
        )
    records = results.read()
    known = {e.id for e in suite.episodes}
    if strangers := [r["id"] for r in records if r["id"] not in known]:
        raise ScenarioError(
            str(results.path), None, f"holds episodes not in this suite ({strangers[0]!r}, …)"
        )
    return records


def _portable(source: Path) -> str:
    """A bundled suite by its place in the repository, any other by its path as given."""
    path = source.resolve()
    for name, bundled in bundled_suites().items():
        if bundled.resolve() == path:
            return f"scenarios/suites/{name}.yaml"
    return str(source)
