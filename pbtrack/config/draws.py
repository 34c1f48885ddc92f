"""Keys drawn from a seed: a suite's ``per_seed`` and a scenario's own ``per_seed`` (the
start geometry that the Gymnasium environment, and ``pbtrack run --vary-start``, draw
afresh for each seed)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, field_validator

from pbtrack import streams


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Uniform(_Strict):
    uniform: Annotated[
        list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=2, max_length=2)
    ]
    """Draw uniformly from [low, high]."""

    @field_validator("uniform")
    @classmethod
    def _ordered(cls, bounds: list[float]) -> list[float]:
        if bounds[0] > bounds[1]:
            raise ValueError("must be [low, high] with low ≤ high")
        return bounds


class Choice(_Strict):
    choice: Annotated[list[Any], Field(min_length=1)]
    """Draw one of these values."""


def _kind(value: Any) -> str | None:
    """Which law a draw is written as: by its one key (``uniform`` or ``choice``)."""
    if isinstance(value, Uniform | Choice):
        return "uniform" if isinstance(value, Uniform) else "choice"
    if isinstance(value, dict):
        for kind in ("uniform", "choice"):
            if kind in value:
                return kind
    return None


Law = Annotated[
    Annotated[Uniform, Tag("uniform")] | Annotated[Choice, Tag("choice")],
    Discriminator(
        _kind,
        custom_error_type="law",
        custom_error_message="must be {uniform: [low, high]} or {choice: [value, ...]}",
    ),
]
"""A draw: ``{uniform: [low, high]}`` or ``{choice: [...]}`` (its errors are its own)."""
Draws = dict[str, Law]
"""Dotted scenario keys and how to draw each."""


def draw(laws: Mapping[str, Uniform | Choice], rng: np.random.Generator) -> dict[str, Any]:
    """One draw of each key, in the order given (a uniform one rounded to 6 decimals)."""
    drawn: dict[str, Any] = {}
    for key, law in laws.items():
        if isinstance(law, Uniform):
            low, high = law.uniform
            drawn[key] = round(float(rng.uniform(low, high)), 6)
        else:
            drawn[key] = law.choice[int(rng.integers(len(law.choice)))]
    return drawn


def draw_start(laws: Mapping[str, Uniform | Choice], seed: int) -> dict[str, Any]:
    """Seed ``seed``'s draw of ``laws``, from ``[seed, SUITE_STARTS]``: a suite's episode of
    that seed and a scenario's varied start of that seed draw the same values."""
    return draw(laws, np.random.default_rng([seed, streams.SUITE_STARTS]))
