"""The benchmark's splits as registered environments: ``pbtrack/Track-Single-v0``,
``-Distracted-v0``, ``-Ambiguous-v0`` and ``-Occluded-v0``.

Each is its block of ``scenarios/suites/benchmark.yaml`` (the suite's and the block's
``set``, under the default tracker), its start drawn from the suite's ``per_seed`` ranges:
``reset(seed=s)`` is the benchmark's episode of seed s, the same world and the same start.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pbtrack.env_ids import SPLIT_IDS
from pbtrack.gym.env import TrackEnv

SPLITS = SPLIT_IDS
"""The benchmark's blocks and their environment ids (registered by ``import pbtrack``)."""
SUITE = "benchmark"


def split_settings(split: str) -> tuple[str, dict[str, Any], dict[str, Any]]:
    """The split's scenario, overrides and start ranges, as the benchmark suite has them."""
    from pbtrack.eval.suite import _read_suite_file, resolve_suite_path

    if split not in SPLITS:
        raise ValueError(f"split must be one of {', '.join(SPLITS)}, got {split!r}")
    path = resolve_suite_path(SUITE)
    suite = _read_suite_file(path, SUITE)
    block = next(b for b in suite.blocks if b.name == split)
    return block.base, {**suite.set, **block.set}, {**suite.per_seed, **block.per_seed}


def make_split(split: str, overrides: Mapping[str, Any] | None = None, **kwargs: Any) -> TrackEnv:
    """The environment of one split; ``overrides`` go on top of the split's own."""
    if "scenario" in kwargs:
        raise ValueError(f"{SPLITS.get(split, split)} is its own scenario: leave scenario= out")
    base, settings, starts = split_settings(split)
    kwargs.setdefault("starts", starts)
    return TrackEnv(base, {**settings, **dict(overrides or {})}, **kwargs)
