"""Does the working tree give the same bytes as an older commit? Every bundled scenario run
by both, on this machine, with `pbtrack run`, and their trajectory.csv and frames.csv
compared byte for byte: the check that a refactor, or a feature that is off, changes no run.

    python tools/same_bytes.py COMMIT                 # each scenario cut to 6 s
    python tools/same_bytes.py COMMIT --duration 0    # each at its full length
    python tools/same_bytes.py COMMIT --scenarios chase_vision clutter_random
    python tools/same_bytes.py COMMIT --new-set perception.association=false  # a new key off
    python tools/same_bytes.py COMMIT --set camera.render_window=false  # both sides off-default

The older commit is exported into a temporary folder (`git archive`) and run from there with
this interpreter, so both sides use the same packages. Exit status 0 when every file is the
same, 1 when any differs, 2 on bad arguments.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FILES = ("trajectory.csv", "frames.csv")


def export(commit: str, into: Path) -> Path:
    """The tree of ``commit`` in ``into``."""
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", "--format=tar", commit],
        capture_output=True,
        check=False,
    )
    if archive.returncode != 0:
        print(f"same_bytes: {commit}: {archive.stderr.decode().strip()}", file=sys.stderr)
        sys.exit(2)
    into.mkdir(parents=True)
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive.stdout, check=True)
    return into


def scenarios(tree: Path) -> list[str]:
    """The bundled scenarios of a tree, as its own `pbtrack scenarios` lists them."""
    listed = _pbtrack(tree, ["scenarios"], tree)
    return [line.split()[0] for line in listed.stdout.splitlines() if line.strip()]


def _pbtrack(tree: Path, args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    """``python -m pbtrack ARGS`` with ``tree``'s package first on the path."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    return subprocess.run(
        [sys.executable, "-m", "pbtrack", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )


def run(tree: Path, name: str, duration: float, out: Path, sets: list[str] = ()) -> str | None:
    """Run ``name`` from ``tree`` into ``out`` with the overrides ``sets``; the error, if it
    failed."""
    args = ["run", name, "--out", str(out)]
    if duration > 0:
        args += ["--set", f"world.duration={duration}"]
    for item in sets:
        args += ["--set", item]
    done = _pbtrack(tree, args, tree)
    return None if done.returncode == 0 else (done.stderr.strip().splitlines() or ["?"])[-1]


def compare(old: Path, new: Path) -> list[str]:
    """For each file, 'same' or where it first differs."""
    verdicts = []
    for name in FILES:
        a, b = old / name, new / name
        if not a.exists() and not b.exists():
            continue
        if not (a.exists() and b.exists()):
            verdicts.append(f"{name}: only in {'new' if b.exists() else 'old'}")
            continue
        lines_a, lines_b = a.read_bytes().splitlines(), b.read_bytes().splitlines()
        if lines_a == lines_b:
            verdicts.append(f"{name}: same ({len(lines_a) - 1} rows)")
            continue
        first = next(
            (i for i, (x, y) in enumerate(zip(lines_a, lines_b, strict=False)) if x != y),
            min(len(lines_a), len(lines_b)),
        )
        verdicts.append(f"{name}: DIFFERS from row {first} ({len(lines_a)} vs {len(lines_b)})")
    return verdicts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="same_bytes", description=__doc__.split("\n\n")[0])
    parser.add_argument("commit", help="the older commit (a hash, a tag, HEAD~1, …)")
    parser.add_argument("--duration", type=float, default=6.0, help="[s]; 0: full length")
    parser.add_argument("--scenarios", nargs="*", help="only these (default: every one)")
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    parser.add_argument(
        "--new-set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an override for the working tree's runs only: a key the older commit lacks, "
        "set to what it did (repeatable)",
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        dest="both_set",
        metavar="KEY=VALUE",
        help="an override for both sides' runs: a path off by default (repeatable)",
    )
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="same-bytes-") as folder:
        work = Path(folder)
        old_tree = export(args.commit, work / "old")
        common = sorted(set(scenarios(old_tree)) & set(scenarios(ROOT)))
        unknown = [name for name in args.scenarios or () if name not in common]
        if unknown or not common:
            what = f"{unknown[0]}: not a bundled scenario of both trees" if unknown else "none"
            print(f"same_bytes: {what} (common to both: {len(common)})", file=sys.stderr)
            return 2
        names = args.scenarios or common

        def both(name: str) -> tuple[str, list[str]]:
            outs = {side: work / side / "out" / name.replace("/", "_") for side in ("o", "n")}
            errors = [run(old_tree, name, args.duration, outs["o"], args.both_set), None]
            errors[1] = run(ROOT, name, args.duration, outs["n"], args.both_set + args.new_set)
            if any(errors):
                return name, [f"run failed: old {errors[0]!r}, new {errors[1]!r}"]
            return name, compare(outs["o"], outs["n"])

        (work / "o" / "out").mkdir(parents=True)
        (work / "n" / "out").mkdir(parents=True)
        with ThreadPoolExecutor(max(1, args.jobs)) as pool:
            results = list(pool.map(both, names))
    cut = f"cut to {args.duration:g} s" if args.duration > 0 else "at full length"
    print(f"{len(names)} bundled scenarios, {cut}: {args.commit} against the working tree")
    differs = 0
    for name, verdicts in results:
        bad = any("same" not in v for v in verdicts)
        differs += bad
        print(f"{'!!' if bad else 'ok'} {name:<28} " + "; ".join(verdicts))
    print("every file the same" if not differs else f"{differs} scenario(s) differ")
    return 1 if differs else 0


if __name__ == "__main__":
    raise SystemExit(main())
