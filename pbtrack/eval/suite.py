"""Suites: a base scenario, factors whose levels are scenario overrides, and seeds.

A suite file has one or more blocks. Each block is a grid over its factors (every
combination of levels is a *cell*), optionally crossed with seeded random samples, and each
cell runs once per seed. A factor is either

- a dotted scenario key with a list of values (``guidance.N: [1, 3, 5]``),
- a name with a mapping of level names to overrides
  (``manoeuvre: {line: {goal.motion: {type: line, speed: 0.5}}}``), or
- ``experiment``: the levels are the base scenario's own ``experiment.variants``.

Every cell is validated before anything runs, so a mistake in a suite costs nothing. The
episode count is checked first (at most :data:`MAX_EPISODES`), each distinct cell is
validated once, and a progress bar shows on a terminal when there are many.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError
from tqdm import tqdm

from pbtrack.assets import bundled_scenarios, scenarios_dir
from pbtrack.config.draws import draw, draw_start
from pbtrack.config.load import (
    describe_problem,
    is_suite,
    parse_override,
    path_exists,
    read_scenario_mapping,
    resolve_named_file,
    resolve_scenario_path,
    source_name,
)
from pbtrack.config.schema import Scenario
from pbtrack.errors import ScenarioError
from pbtrack.eval.suite_file import (
    MAX_EPISODES,
    Block,
    Levels,
    Samples,
    SuiteFile,
)
from pbtrack.resolve import build_scenario, load_scenario

PROGRESS_AFTER = 200
"""Cells to validate before a progress bar is worth showing."""


@dataclass(frozen=True)
class Episode:
    """One run: a cell of the suite with one seed. Plain data, so it can cross processes."""

    id: str
    block: str
    cell: dict[str, str]  # factor → level label
    base: str  # the base scenario: a bundled name or a file's absolute path
    overrides: dict[str, Any]
    seed: int

    def spec(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "block": self.block,
            "cell": self.cell,
            "base": self.base,
            "overrides": self.overrides,
            "seed": self.seed,
        }


@dataclass(frozen=True)
class Suite:
    name: str
    source: str
    description: str
    episodes: list[Episode] = field(default_factory=list)
    digest: str = ""
    """A hash of every episode's definition and of its base file's bytes: a resumed suite
    must match it."""


def bundled_suites() -> dict[str, Path]:
    """Bundled suites by name (``scenarios/suites/NAME.yaml``), sorted."""
    root = scenarios_dir() / "suites"
    return {path.stem: path for path in sorted(root.glob("*.yaml"))}


def resolve_suite_path(name_or_path: str) -> Path:
    try:
        return resolve_named_file(name_or_path, bundled_suites(), "suite", "pbtrack suites")
    except ScenarioError:
        key = name_or_path.removesuffix(".yaml")
        if not path_exists(name_or_path) and key in bundled_scenarios():
            raise ScenarioError(
                name_or_path,
                None,
                f"is a bundled scenario, not a suite: `pbtrack run {key}` runs it",
            ) from None
        raise


ROW_FACTOR = "tracker"
"""The factor whose levels are the rows of a leaderboard (``pbtrack eval --detector``,
``--law``: one row of one's own in their place)."""


def load_suite(
    name_or_path: str,
    overrides: Iterable[str] = (),
    progress: bool | None = None,
    row: tuple[str, dict[str, Any]] | None = None,
) -> Suite:
    """Read a suite, expand it into episodes and validate every cell's scenario.

    Args:
        name_or_path: a suite file or a bundled suite's name.
        overrides: ``KEY=VALUE`` strings applied to every episode, after the suite's own.
        progress: show a progress bar on stderr while validating many cells; by default
            when stderr is a terminal.
        row: (label, overrides): the one level of the suite's :data:`ROW_FACTOR` factor,
            in place of its own (a user's detector or law, scored beside the baselines).

    Raises:
        ScenarioError: naming the suite file, the key and the problem.
    """
    path = resolve_suite_path(name_or_path)
    source = source_name(name_or_path, path)
    suite = _read_suite_file(path, source)
    names = [b.name for b in suite.blocks]
    if len(set(names)) != len(names):
        raise ScenarioError(source, "blocks", f"block names must differ (got {names})")
    extra = dict(parse_override(text) for text in overrides)
    plans = [
        _plan_block(suite, block, index, path, source) for index, block in enumerate(suite.blocks)
    ]
    if row is not None:
        plans = _with_row(plans, row, source)
    total = sum(plan.episode_count for plan in plans)
    if total > MAX_EPISODES:
        raise ScenarioError(
            source, None, f"expands to {total} episodes; at most {MAX_EPISODES} in one suite"
        )
    cells = sum(plan.cell_count for plan in plans)
    show = sys.stderr.isatty() if progress is None else progress
    checker = _CellChecker(source)
    with tqdm(
        total=cells,
        unit="cell",
        desc="validating",
        leave=False,
        disable=not show or cells < PROGRESS_AFTER,
    ) as bar:
        episodes: list[Episode] = []
        for plan in plans:
            episodes += plan.episodes(checker, extra, bar.update)
    _check_ids_differ(episodes, source)
    bases = {base: _file_digest(base) for base in sorted({e.base for e in episodes})}
    definition = {"episodes": [e.spec() for e in episodes], "bases": bases}
    digest = hashlib.sha256(
        json.dumps(definition, sort_keys=True, default=str).encode()
    ).hexdigest()[:16]
    return Suite(path.stem, source, suite.description, episodes, digest)


def _with_row(
    plans: list[_BlockPlan], row: tuple[str, dict[str, Any]], source: str
) -> list[_BlockPlan]:
    """The plans with their :data:`ROW_FACTOR` axis replaced by the one level ``row``."""
    label, overrides = row
    if not any(axis and axis[0][0] == ROW_FACTOR for plan in plans for axis in plan.axes):
        raise ScenarioError(
            source,
            None,
            f"has no `{ROW_FACTOR}` factor for --detector or --law to replace "
            "(--set applies to every episode)",
        )
    return [
        replace(
            plan,
            axes=[
                [(ROW_FACTOR, label, overrides)] if axis and axis[0][0] == ROW_FACTOR else axis
                for axis in plan.axes
            ],
        )
        for plan in plans
    ]


def _read_suite_file(path: Path, source: str) -> SuiteFile:
    """The suite file, validated; the first problem becomes a ScenarioError."""
    raw = read_scenario_mapping(path, source)
    if not is_suite(raw) and ("robot" in raw or "goal" in raw):
        raise ScenarioError(
            source,
            None,
            "is a scenario, not an evaluation suite (no blocks): `pbtrack run` runs it",
        )
    try:
        return SuiteFile.model_validate(raw)
    except ValidationError as exc:
        error = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")[0]
        problem = "unknown key" if error["type"] == "extra_forbidden" else describe_problem(error)
        raise ScenarioError(source, _key_of(raw, error) or None, problem) from None


def _check_ids_differ(episodes: list[Episode], source: str) -> None:
    ids = [e.id for e in episodes]
    if len(set(ids)) != len(ids):
        twice = next(i for i in ids if ids.count(i) > 1)
        raise ScenarioError(
            source,
            None,
            f"two episodes have the id {twice!r}: level labels with ',' or '=' can read "
            "alike; rename them",
        )


def _file_digest(base: str) -> str:
    """A hash of a base scenario file's bytes: a suite whose base changed is another."""
    return hashlib.sha256(resolve_scenario_path(base).read_bytes()).hexdigest()[:16]


def _key_of(raw: Any, error: Mapping[str, Any]) -> str:
    """The dotted key of a validation error, as the user wrote it (pydantic's location also
    names the union members it tried, which are not keys)."""
    parts, node = [], raw
    loc = error["loc"]
    for i, part in enumerate(loc):
        inside = (isinstance(node, dict) and part in node) or (
            isinstance(node, list) and isinstance(part, int) and part < len(node)
        )
        if inside:
            node = node[part]
        elif not (i == len(loc) - 1 and error["type"] == "missing"):
            continue
        parts.append(str(part))
    return ".".join(parts)


Axis = list[tuple[str, str, dict[str, Any]]]
"""One factor's levels: (factor, level label, overrides)."""


@dataclass(frozen=True)
class _BlockPlan:
    """A block's factors, resolved but not yet expanded: its size is known before any cell
    is built."""

    suite: SuiteFile
    block: Block
    where: str
    base: str
    axes: list[Axis]

    @property
    def cell_count(self) -> int:
        return math.prod(len(axis) for axis in self.axes)

    @property
    def episode_count(self) -> int:
        return self.cell_count * (self.block.seeds or self.suite.seeds)

    def episodes(self, checker: _CellChecker, extra: dict[str, Any], advance: Any) -> list[Episode]:
        suite, block = self.suite, self.block
        seeds = block.seeds or suite.seeds
        episodes = []
        for combination in itertools.product(*self.axes):
            cell = {factor: label for factor, label, _ in combination}
            overrides: dict[str, Any] = {**suite.set, **block.set}
            for _, _, level in combination:
                overrides.update(level)
            overrides.update(extra)
            checker.check(self.base, overrides, self.where, cell)
            advance()
            cell_key = ",".join(f"{k}={v}" for k, v in cell.items())
            prefix = f"{block.name}/{cell_key}" if cell else block.name
            per_seed = {**suite.per_seed, **block.per_seed}
            for seed in range(suite.first_seed, suite.first_seed + seeds):
                episode_id = f"{prefix}/seed={seed}"
                drawn = overrides
                if per_seed:
                    drawn = {
                        **overrides,
                        **draw_start(per_seed, seed),
                    }
                    checker.check(self.base, drawn, self.where, {**cell, "seed": str(seed)})
                episodes.append(Episode(episode_id, block.name, cell, self.base, drawn, seed))
        return episodes


def _plan_block(suite: SuiteFile, block: Block, index: int, path: Path, source: str) -> _BlockPlan:
    where = f"blocks.{index}"
    base = _resolve_base(block.base, path, source, where)
    axes: list[Axis] = []
    for factor, levels in block.factors.items():
        at = f"{where}.factors.{factor}"
        axis = _levels(factor, levels, base, source, at)
        labels = [label for _, label, _ in axis]
        repeated = sorted({label for label in labels if labels.count(label) > 1})
        if repeated:
            raise ScenarioError(
                source,
                at,
                f"levels must differ (repeated: {repeated}): two episodes would share an id",
            )
        axes.append(axis)
    if block.samples is not None:
        axes.append(_samples(block.samples))
    return _BlockPlan(suite, block, where, base, axes)


class _CellChecker:
    """Validates cells, each distinct (base, overrides) once, reading each base file once."""

    def __init__(self, source: str) -> None:
        self._source = source
        self._bases: dict[str, tuple[str, dict[str, Any], str]] = {}
        self._checked: set[str] = set()

    def check(self, base: str, overrides: dict[str, Any], where: str, cell: dict[str, str]) -> None:
        key = json.dumps([base, overrides], sort_keys=True, default=repr)
        if key in self._checked:
            return
        if base not in self._bases:
            path = resolve_scenario_path(base)
            name = source_name(base, path)
            self._bases[base] = (name, read_scenario_mapping(path, name), path.stem)
        name, data, stem = self._bases[base]
        try:
            scenario = build_scenario(copy.deepcopy(data), name, overrides, default_name=stem)
            if scenario.draws_obstacles or scenario.world.decoys is not None:
                from pbtrack.env.placement import (  # (PyBullet: only if needed)
                    scenario_decoys,
                    scenario_obstacles,
                )

                # an area where they cannot be placed
                scenario_decoys(scenario, scenario_obstacles(scenario))
        except ScenarioError as exc:
            problem = exc.problem.removesuffix(" (set on the command line)")
            label = ", ".join(f"{k}={v}" for k, v in cell.items()) or "the base"
            at = f"{where} ({label}): {exc.key}" if exc.key else f"{where} ({label})"
            raise ScenarioError(self._source, at, problem) from None
        self._checked.add(key)


def _resolve_base(base: str, suite_path: Path, source: str, where: str) -> str:
    """A bundled scenario's name (the same on every machine of a cluster), or a file's
    absolute path."""
    relative = suite_path.parent / base
    if relative.is_file():
        return str(relative.resolve())
    if base.removesuffix(".yaml") in bundled_scenarios():
        return base.removesuffix(".yaml")
    try:
        return str(resolve_scenario_path(base).resolve())
    except ScenarioError as exc:
        raise ScenarioError(source, f"{where}.base", exc.problem) from None


def _levels(
    factor: str, levels: Levels, base: str, source: str, where: str
) -> list[tuple[str, str, dict[str, Any]]]:
    if levels == "experiment":
        try:
            experiment = load_scenario(base).experiment
        except ScenarioError as exc:
            raise ScenarioError(source, where, str(exc)) from None
        if experiment is None:
            raise ScenarioError(source, where, f"{base} has no experiment.variants")
        return [(factor, v.label, dict(v.set)) for v in experiment.variants]
    if isinstance(levels, dict):
        if not levels:
            raise ScenarioError(source, where, "needs at least one level")
        return [(factor, str(label), dict(overrides)) for label, overrides in levels.items()]
    if not levels:
        raise ScenarioError(source, where, "needs at least one value")
    return [(factor, _label(value), {factor: value}) for value in levels]


def _samples(samples: Samples) -> list[tuple[str, str, dict[str, Any]]]:
    rng = np.random.default_rng(samples.seed)
    return [("sample", str(k), draw(samples.factors, rng)) for k in range(samples.count)]


def _label(value: Any) -> str:
    if isinstance(value, float) and value.is_integer():
        return str(int(value)) if abs(value) < 1e15 else str(value)
    return str(value)


def validate_file(name_or_path: str, overrides: Iterable[str] = ()) -> str:
    """Check a scenario or a suite (a file with ``blocks``) without running it.

    Returns:
        A one-line summary, e.g. ``"chase_vision: valid scenario (vision, dynamic, 120 s)"``
        or ``"standard: valid suite, 200 episodes in 2 blocks"``.

    Raises:
        ScenarioError: the first problem, naming the file and the key.
    """
    key = name_or_path.removesuffix(".yaml")
    is_path = path_exists(name_or_path) and Path(name_or_path).is_file()
    if not is_path and key in bundled_scenarios():
        a_suite = False
    elif not is_path and key in bundled_suites():
        a_suite = True
    else:
        path = resolve_scenario_path(name_or_path)
        a_suite = is_suite(read_scenario_mapping(path, source_name(name_or_path, path)))
    if a_suite:
        suite = load_suite(name_or_path, overrides)
        blocks = len({e.block for e in suite.episodes})
        return (
            f"{suite.name}: valid suite, {len(suite.episodes)} episodes in {blocks} "
            f"block{'s' if blocks != 1 else ''}"
        )
    scenario: Scenario = load_scenario(name_or_path, overrides)
    from pbtrack.env.placement import (  # (imports PyBullet: only here)
        scenario_decoys,
        scenario_obstacles,
    )

    # a random field or decoys that cannot be placed fail now, not later
    scenario_decoys(scenario, scenario_obstacles(scenario))
    runs = len(scenario.experiment.variants) if scenario.experiment else 0
    return (
        f"{scenario.name}: valid scenario ({scenario.perception.mode}, "
        f"{scenario.robot.actuation}, {scenario.world.duration:g} s"
        + (f", {runs} experiment variants" if runs else "")
        + ")"
    )
