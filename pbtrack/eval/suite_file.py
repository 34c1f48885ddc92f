"""The schema of a suite file: its blocks, factors, samples and per-seed draws."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from pbtrack.config.draws import Choice, Law, Uniform

__all__ = ["MAX_EPISODES", "SEED_LIMIT", "Block", "Choice", "Samples", "SuiteFile", "Uniform"]

MAX_EPISODES = 100_000
"""Most episodes in one suite."""
SEED_LIMIT = 2**63
"""Seeds stay below this (a scenario's ``seed``)."""

Levels = list[Any] | dict[str, dict[str, Any]] | Literal["experiment"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Samples(_Strict):
    count: Annotated[int, Field(strict=True, ge=1, le=MAX_EPISODES)]
    """How many random draws of the factors below; each draw is a cell of its own."""
    seed: Annotated[int, Field(strict=True, ge=0, lt=SEED_LIMIT)] = 0
    factors: Annotated[dict[str, Law], Field(min_length=1)]
    """Dotted scenario keys and how to draw them."""


class Block(_Strict):
    name: Annotated[str, Field(min_length=1, pattern=r"^[\w.+-]+$")]
    base: str
    """A bundled scenario name, or a path relative to the suite file."""
    set: dict[str, Any] = {}
    """Overrides applied to every cell of this block (after the suite's)."""
    factors: dict[str, Levels] = {}
    samples: Samples | None = None
    seeds: Annotated[int, Field(strict=True, ge=1, le=MAX_EPISODES)] | None = None
    """Seeds per cell; the suite's when not given."""
    per_seed: dict[str, Law] = {}
    """Keys drawn afresh for each seed (after the suite's own ``per_seed``), so that the
    seeds of a cell differ in these too: the start geometry, say."""


class SuiteFile(_Strict):
    description: str = ""
    seeds: Annotated[int, Field(strict=True, ge=1, le=MAX_EPISODES)] = 1
    """Seeds per cell: ``first_seed``, ``first_seed + 1``, …"""
    first_seed: Annotated[int, Field(strict=True, ge=0, lt=SEED_LIMIT)] = 0
    set: dict[str, Any] = {}
    """Overrides applied to every episode."""
    per_seed: dict[str, Law] = {}
    """Keys drawn afresh for each seed of every cell, from ``[seed, 7]``."""
    blocks: Annotated[list[Block], Field(min_length=1, max_length=1000)]

    @model_validator(mode="after")
    def _seeds_fit(self) -> SuiteFile:
        most = max([self.seeds] + [block.seeds or 0 for block in self.blocks])
        if self.first_seed + most > SEED_LIMIT:
            raise ValueError(f"first_seed + seeds must be ≤ 2**63 (got {self.first_seed} + {most})")
        return self
