"""Any policy on an evaluation suite, through ``pbtrack/Track-v0``: the suite's episodes
(same worlds, same seeds), the metrics and summary of ``pbtrack eval``, and each episode's
return under both rewards.

    python -m pbtrack.gym.evaluate tracker smoke --out runs/gym/tracker
    python -m pbtrack.gym.evaluate random smoke --out runs/gym/random
    python -m pbtrack.gym.evaluate my_module:make_policy smoke --out runs/gym/mine

A policy is ``tracker`` (pbtrack's PN), ``random`` (uniform actions, seeded by the episode),
or ``module:attribute``, a factory called with the environment that returns a
:class:`~pbtrack.gym.policies.Policy`.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import signal
import statistics
import sys
import time
import traceback
from collections import Counter
from collections.abc import Callable, Collection, Mapping, Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from pbtrack.errors import ScenarioError
from pbtrack.eval.episode import record_metrics
from pbtrack.eval.report import write_reports
from pbtrack.eval.results import LOCK_NAME, FolderLock, ResultsLog, read_manifest
from pbtrack.eval.suite import load_suite
from pbtrack.gym.env import REWARDS, TrackEnv
from pbtrack.gym.policies import Policy, RandomPolicy, TrackerPolicy
from pbtrack.output.files import write_json, write_text
from pbtrack.output.folders import check_not_current, check_not_inside_results, make_folder
from pbtrack.resolve import load_scenario

PolicyFactory = Callable[[TrackEnv, int], Policy]
"""Makes a policy for an environment and the episode's seed."""


def policy_factory(name: str) -> PolicyFactory:
    """``tracker``, ``random`` or ``module:attribute`` (called with the environment)."""
    if name == "tracker":
        return lambda env, seed: TrackerPolicy()
    if name == "random":
        return lambda env, seed: RandomPolicy(env.action_space, seed)
    module, _, attribute = name.partition(":")
    if not module or not attribute:
        raise ValueError(f"a policy is tracker, random or module:attribute, got {name!r}")
    factory = getattr(importlib.import_module(module), attribute)
    if not callable(factory):
        raise ValueError(f"{name} is a {type(factory).__name__}, not a factory to call")
    return lambda env, seed: factory(env)


def run_policy_episode(env: TrackEnv, policy: Policy, seed: int) -> dict[str, Any]:
    """One episode of ``policy``: its metrics (those of ``pbtrack run``), its returns under
    each reward, and its steps."""
    observation, info = env.reset(seed=seed)
    returns = dict.fromkeys(REWARDS, 0.0)
    steps = 0
    while True:
        observation, _, terminated, truncated, info = env.step(policy(observation, info))
        steps += 1
        for name, value in info["rewards"].items():
            returns[name] += value
        if terminated or truncated:
            break
    metrics = info["metrics"]
    assert env.result is not None
    return {
        "metrics": record_metrics(env.result),
        "returns": returns,
        "steps": steps,
        "timing": {"wall_time_s": metrics["wall_time_s"], "episode_s": metrics["wall_time_s"]},
    }


def evaluate_policy(
    policy: str,
    suite: str,
    env_kwargs: dict[str, Any] | None = None,
    progress: bool | None = None,
    done: Collection[str] = (),
    on_record: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Run ``policy`` on every episode of ``suite`` whose id is not in ``done``; one record
    per episode, shaped as ``pbtrack eval``'s (``status``, ``metrics`` or ``error``) with
    ``returns`` added, each handed to ``on_record`` as soon as it is made."""
    make = policy_factory(policy)
    episodes = [e for e in load_suite(suite).episodes if e.id not in done]
    records: list[dict[str, Any]] = []
    envs: dict[str, TrackEnv] = {}
    try:
        bar = tqdm(episodes, desc=policy, unit="episode", disable=progress is False)
        for episode in bar:
            record: dict[str, Any] = {**episode.spec(), "policy": policy}
            key = repr((episode.base, sorted(episode.overrides.items())))
            try:
                env = envs.get(key)
                if env is None:  # one environment (one world) per cell, reset per seed
                    for old in envs.values():
                        old.close()
                    kwargs = _cell_kwargs(episode.base, episode.overrides, env_kwargs or {})
                    envs = {key: TrackEnv(episode.base, episode.overrides, **kwargs)}
                    env = envs[key]
                record.update(
                    status="ok", **run_policy_episode(env, make(env, episode.seed), episode.seed)
                )
            except Exception as exc:  # the policy's or the episode's: recorded, the suite goes on
                record.update(
                    status="failed",
                    error=f"{type(exc).__name__}: {exc}",
                    traceback=traceback.format_exc(limit=8)[-4000:],
                )
            records.append(record)
            if on_record is not None:
                on_record(record)
    finally:
        for env in envs.values():
            env.close()
    return records


def _cell_kwargs(
    base: str, overrides: Mapping[str, Any], env_kwargs: Mapping[str, Any]
) -> dict[str, Any]:
    """The environment's arguments for a suite's cell: its episodes' starts as the suite
    drew them (``starts="scenario"``), and ``image: False`` as the observation's keys
    without the camera's images (the estimate in their place)."""
    kwargs = {"starts": "scenario", **env_kwargs}
    if kwargs.pop("image", True) is False and "observations" not in kwargs:
        scenario = load_scenario(base, overrides)
        kwargs["observations"] = ("estimate", "state") + ("lidar",) * scenario.has_obstacles
    return kwargs


def returns_table(records: Sequence[dict[str, Any]]) -> str:
    """Per policy and cell: episodes, caught, median capture time, mean returns under each
    reward, collisions and failed episodes."""
    lines = [
        "| policy | cell | episodes | caught | capture time, median [s] "
        "| capture return, mean | follow return, mean | collisions | failed |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in records:
        cell = ", ".join([r["block"], *(f"{k}={v}" for k, v in r["cell"].items())])
        groups.setdefault((r["policy"], cell), []).append(r)
    for (name, cell), group in groups.items():
        ok = [r for r in group if r["status"] == "ok"]
        times = [r["metrics"]["capture_time"] for r in ok if r["metrics"]["captured"]]
        mean = {
            k: f"{statistics.fmean(r['returns'][k] for r in ok):.2f}" if ok else "—"
            for k in REWARDS
        }
        median = f"{statistics.median(times):.2f}" if times else "—"
        lines.append(
            f"| {name} | {cell} | {len(ok)} | {sum(bool(r['metrics']['captured']) for r in ok)} "
            f"| {median} | {mean['capture']} | {mean['follow']} "
            f"| {sum(r['metrics']['collisions'] or 0 for r in ok)} | {len(group) - len(ok)} |"
        )
    return "\n".join(lines) + "\n"


PROG = "python -m pbtrack.gym.evaluate"
MANIFEST = "policy.json"
"""The folder's own record of what it holds: the policy, the suite and its digest, --image."""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    parser.add_argument("policy", help="tracker, random or module:attribute")
    parser.add_argument("suite", help="a bundled suite's name or a suite file")
    parser.add_argument("--out", type=Path, required=True, help="a new folder for the results")
    parser.add_argument(
        "--image",
        action="store_true",
        help="put the camera image in the observation (needed by image policies; "
        "the built-in policies do without it, and run faster)",
    )
    parser.add_argument(
        "--resume", action="store_true", help="finish an interrupted evaluation that --out holds"
    )
    return parser


def _check(args: argparse.Namespace) -> dict[str, Any]:
    """Everything that can be wrong with the arguments, before anything is written; the
    manifest the folder is to hold."""
    try:
        policy_factory(args.policy)
    except (ValueError, ImportError, AttributeError) as exc:
        raise ScenarioError("policy", None, f"{args.policy!r}: {exc}") from None
    suite = load_suite(args.suite)
    check_not_current(args.out)
    check_not_inside_results(args.out)
    if args.out.exists() and not args.out.is_dir():
        raise ScenarioError(str(args.out), None, "is a file, not a folder; choose another --out")
    if args.resume and not args.out.is_dir():
        raise ScenarioError(
            str(args.out), None, "does not exist: there is nothing to resume (leave --resume out)"
        )
    return {"policy": args.policy, "suite": suite.name, "digest": suite.digest, "image": args.image}


def _held(args: argparse.Namespace, manifest: dict[str, Any]) -> list[dict[str, Any]]:
    """The records ``--out`` already holds: none in a new folder; with ``--resume``, those of
    the evaluation its manifest says it began, which must be this one."""
    held = [p.name for p in args.out.iterdir() if p.name != LOCK_NAME]
    if not held:
        return []
    if not args.resume:
        raise ScenarioError(
            str(args.out),
            None,
            "already exists and is not empty: add --resume to finish the evaluation it holds, "
            "or choose another --out",
        )
    if not (args.out / MANIFEST).is_file():
        raise ScenarioError(
            str(args.out),
            None,
            f"holds no {MANIFEST}: it is not this script's; choose another --out",
        )
    if read_manifest(args.out / MANIFEST) != manifest:
        raise ScenarioError(
            str(args.out), None, f"holds another evaluation ({MANIFEST}); choose another --out"
        )
    results = ResultsLog(args.out / "results.jsonl")
    results.repair()  # a last line cut short by a kill goes before appending
    return results.read()


def _run(args: argparse.Namespace) -> tuple[list[dict[str, Any]], int]:
    """The evaluation into ``--out``: each episode appended to results.jsonl as it ends,
    then the reports; every record, and how many of them were already there."""
    manifest = _check(args)
    make_folder(args.out)
    with FolderLock(args.out):
        held = _held(args, manifest)
        write_json(args.out / MANIFEST, manifest)
        with ResultsLog(args.out / "results.jsonl") as results:
            evaluate_policy(
                args.policy,
                args.suite,
                {"image": args.image},
                progress=sys.stderr.isatty(),
                done={r["id"] for r in held},
                on_record=results.append,
            )
            records = results.read()
        write_text(args.out / "returns.md", returns_table(records))
        write_reports(args.out, records, title=f"{args.policy} on {args.suite}")
    return records, len(held)


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    previous = signal.signal(signal.SIGTERM, _interrupt)  # a scheduler's stop, as Ctrl-C
    started = time.perf_counter()
    try:
        records, held = _run(args)
    except ScenarioError as exc:
        print(f"{PROG}: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # the environment failed (a full disk, an I/O error), or a name
        print(f"{PROG}: {exc.filename or args.out}: {exc.strerror or exc}", file=sys.stderr)
        return 2 if exc.errno == errno.ENAMETOOLONG else 1
    except KeyboardInterrupt:
        again = f"{PROG} {args.policy} {args.suite} --out {args.out}" + " --image" * args.image
        print(
            f"{PROG}: interrupted; every finished episode is in {args.out / 'results.jsonl'}; "
            f"`{again} --resume` finishes the evaluation",
            file=sys.stderr,
        )
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    print((args.out / "returns.md").read_text(), end="")
    failures = Counter(r["error"] for r in records if r["status"] == "failed")
    for error, count in failures.most_common():
        print(f"failed ({count} episode{'s' * (count > 1)}): {error}", file=sys.stderr)
    failed = sum(r["status"] != "ok" for r in records)
    print(
        f"{len(records) - held} episodes run"
        + (f", {held} already done" if held else "")
        + f", {failed} failed of {len(records)}, in {time.perf_counter() - started:.1f} s: "
        f"{args.out}"
    )
    return 0


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


if __name__ == "__main__":
    raise SystemExit(main())
