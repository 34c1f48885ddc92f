"""Suites: a base scenario, factors whose levels are scenario overrides, and seeds.

A suite file has one or more blocks. Each block is a grid over its factors (every
combination of levels is a *cell*), optionally crossed with seeded random samples, and each
cell runs once per seed. A factor is either

- a dotted scenario key with a list of values (``guidance.N: [1, 3, 5]``),
- a name with a mapping of level names to overrides
  (``manoeuvre: {line: {goal.motion: {type: line, speed: 0.5}}}``), or
- ``experiment``: the levels are the base scenario's own ``experiment.variants``.

Every cell is validated before anything runs, so a mistake in a suite costs nothing.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from pbtrack.assets import bundled_scenarios, scenarios_dir
from pbtrack.config.load import (
    describe_problem,
    load_scenario,
    read_scenario_mapping,
    resolve_named_file,
    resolve_scenario_path,
)
from pbtrack.errors import ScenarioError

Levels = list[Any] | dict[str, dict[str, Any]] | Literal["experiment"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Uniform(_Strict):
    uniform: Annotated[list[float], Field(min_length=2, max_length=2)]
    """Draw uniformly from [low, high]."""


class Choice(_Strict):
    choice: Annotated[list[Any], Field(min_length=1)]
    """Draw one of these values."""


class Samples(_Strict):
    count: Annotated[int, Field(strict=True, ge=1)]
    """How many random draws of the factors below; each draw is a cell of its own."""
    seed: Annotated[int, Field(strict=True, ge=0)] = 0
    factors: Annotated[dict[str, Uniform | Choice], Field(min_length=1)]
    """Dotted scenario keys and how to draw them."""


class Block(_Strict):
    name: Annotated[str, Field(min_length=1, pattern=r"^[\w.+-]+$")]
    base: str
    """A bundled scenario name, or a path relative to the suite file."""
    set: dict[str, Any] = {}
    """Overrides applied to every cell of this block (after the suite's)."""
    factors: dict[str, Levels] = {}
    samples: Samples | None = None
    seeds: Annotated[int, Field(strict=True, ge=1)] | None = None
    """Seeds per cell; the suite's when not given."""


class SuiteFile(_Strict):
    description: str = ""
    seeds: Annotated[int, Field(strict=True, ge=1)] = 1
    """Seeds per cell: ``first_seed``, ``first_seed + 1``, …"""
    first_seed: Annotated[int, Field(strict=True, ge=0)] = 0
    set: dict[str, Any] = {}
    """Overrides applied to every episode."""
    blocks: Annotated[list[Block], Field(min_length=1)]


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
    """A hash of every episode's definition: a resumed suite must match it."""


def bundled_suites() -> dict[str, Path]:
    """Bundled suites by name (``scenarios/suites/NAME.yaml``), sorted."""
    root = scenarios_dir() / "suites"
    return {path.stem: path for path in sorted(root.glob("*.yaml"))}


def resolve_suite_path(name_or_path: str) -> Path:
    return resolve_named_file(name_or_path, bundled_suites(), "suite", "pbtrack suites")


def load_suite(name_or_path: str) -> Suite:
    """Read a suite, expand it into episodes and validate every cell's scenario.

    Raises:
        ScenarioError: naming the suite file, the key and the problem.
    """
    path = resolve_suite_path(name_or_path)
    source = str(path)
    raw = read_scenario_mapping(path)
    try:
        suite = SuiteFile.model_validate(raw)
    except ValidationError as exc:
        error = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")[0]
        problem = "unknown key" if error["type"] == "extra_forbidden" else describe_problem(error)
        raise ScenarioError(source, _key_of(raw, error) or None, problem) from None
    names = [b.name for b in suite.blocks]
    if len(set(names)) != len(names):
        raise ScenarioError(source, "blocks", f"block names must differ (got {names})")
    episodes: list[Episode] = []
    for index, block in enumerate(suite.blocks):
        episodes += _block_episodes(suite, block, index, path)
    digest = hashlib.sha256(
        json.dumps([e.spec() for e in episodes], sort_keys=True, default=str).encode()
    ).hexdigest()[:16]
    return Suite(path.stem, source, suite.description, episodes, digest)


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


def _block_episodes(suite: SuiteFile, block: Block, index: int, path: Path) -> list[Episode]:
    source, where = str(path), f"blocks.{index}"
    base = _resolve_base(block.base, path, source, where)
    axes: list[list[tuple[str, str, dict[str, Any]]]] = []
    for factor, levels in block.factors.items():
        axes.append(_levels(factor, levels, base, source, f"{where}.factors.{factor}"))
    if block.samples is not None:
        axes.append(_samples(block.samples))
    seeds = block.seeds or suite.seeds
    episodes = []
    for combination in itertools.product(*axes):
        cell = {factor: label for factor, label, _ in combination}
        overrides: dict[str, Any] = {**suite.set, **block.set}
        for _, _, level in combination:
            overrides.update(level)
        _check_cell(base, overrides, source, where, cell)
        cell_key = ",".join(f"{k}={v}" for k, v in cell.items())
        prefix = f"{block.name}/{cell_key}" if cell else block.name
        for seed in range(suite.first_seed, suite.first_seed + seeds):
            episode_id = f"{prefix}/seed={seed}"
            episodes.append(Episode(episode_id, block.name, cell, base, overrides, seed))
    return episodes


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
        experiment = read_scenario_mapping(resolve_scenario_path(base)).get("experiment")
        if not isinstance(experiment, Mapping) or not experiment.get("variants"):
            raise ScenarioError(source, where, f"{base} has no experiment.variants")
        return [(factor, str(v["label"]), dict(v.get("set", {}))) for v in experiment["variants"]]
    if isinstance(levels, dict):
        if not levels:
            raise ScenarioError(source, where, "needs at least one level")
        return [(factor, str(label), dict(overrides)) for label, overrides in levels.items()]
    if not levels:
        raise ScenarioError(source, where, "needs at least one value")
    return [(factor, _label(value), {factor: value}) for value in levels]


def _samples(samples: Samples) -> list[tuple[str, str, dict[str, Any]]]:
    rng = np.random.default_rng(samples.seed)
    draws = []
    for k in range(samples.count):
        overrides: dict[str, Any] = {}
        for key, law in samples.factors.items():
            if isinstance(law, Uniform):
                low, high = law.uniform
                overrides[key] = round(float(rng.uniform(low, high)), 6)
            else:
                overrides[key] = law.choice[int(rng.integers(len(law.choice)))]
        draws.append(("sample", str(k), overrides))
    return draws


def _label(value: Any) -> str:
    if isinstance(value, float) and value.is_integer():
        return str(int(value)) if abs(value) < 1e15 else str(value)
    return str(value)


def _check_cell(
    base: str, overrides: dict[str, Any], source: str, where: str, cell: dict[str, str]
) -> None:
    try:
        load_scenario(base, overrides)
    except ScenarioError as exc:
        problem = exc.problem.removesuffix(" (set on the command line)")
        label = ", ".join(f"{k}={v}" for k, v in cell.items()) or "the base"
        key = f"{where} ({label}): {exc.key}" if exc.key else f"{where} ({label})"
        raise ScenarioError(source, key, problem) from None
