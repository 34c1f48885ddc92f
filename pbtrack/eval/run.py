"""``pbtrack eval``: run a suite into a folder, resumably, and write its reports."""

from __future__ import annotations

import json
import logging
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from pbtrack.errors import ScenarioError
from pbtrack.eval.executors import run_local, run_ray
from pbtrack.eval.report import write_reports
from pbtrack.eval.results import ResultsLog
from pbtrack.eval.suite import Suite, bundled_suites, load_suite
from pbtrack.output.files import atomic_open, write_json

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
) -> EvalOutcome:
    """Run every episode of the suite not yet in ``out/results.jsonl``, then the reports.

    Raises:
        ScenarioError: a bad suite, or an ``out`` that holds another suite's results (or
            any results, without ``resume``).
    """
    suite = load_suite(suite_name)
    results = ResultsLog(out / "results.jsonl")
    manifest = out / "suite.json"
    if results.path.exists() and not resume:
        raise ScenarioError(
            str(out),
            None,
            "already holds results.jsonl: add --resume to finish it, or choose another --out",
        )
    if resume and manifest.exists():
        previous = json.loads(manifest.read_text(encoding="utf-8"))
        if previous.get("digest") != suite.digest:
            raise ScenarioError(
                str(out),
                None,
                f"holds results of another definition of the suite ({previous.get('suite')!r}, "
                f"digest {previous.get('digest')}, now {suite.digest}); choose another --out",
            )
    out.mkdir(parents=True, exist_ok=True)
    write_json(
        manifest,
        {
            "suite": suite.name,
            "source": _portable(suite.source),
            "description": suite.description,
            "digest": suite.digest,
            "episodes": len(suite.episodes),
            "command": command,
        },
    )
    with atomic_open(out / "suite.yaml") as f, open(suite.source, encoding="utf-8") as src:
        shutil.copyfileobj(src, f)
    dropped = results.repair()
    if dropped:
        log.warning("dropped %d line(s) cut short in %s", dropped, results.path)
    records = results.read()
    if retry_failed and any(r["status"] != "ok" for r in records):
        records = [r for r in records if r["status"] == "ok"]
        results.rewrite(records)
    done = {r["id"] for r in records}
    todo = [e.spec() for e in suite.episodes if e.id not in done]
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
            if record["status"] != "ok":
                failed += 1
                bar.set_postfix(failed=failed)
                log.warning("episode %s failed: %s", record["id"], record.get("error"))
            bar.update()

        if todo:
            if executor == "ray":
                run_ray(todo, workers, address, on_record)
            else:
                run_local(todo, workers, on_record)
    reports = write_reports(
        out, results.read(), f"Suite `{suite.name}`", suite.description, command
    )
    return EvalOutcome(suite, len(todo), len(done), failed, reports)


def _portable(source: str) -> str:
    """A bundled suite by its place in the repository, any other by its path as given."""
    path = Path(source).resolve()
    for name, bundled in bundled_suites().items():
        if bundled.resolve() == path:
            return f"scenarios/suites/{name}.yaml"
    return source
