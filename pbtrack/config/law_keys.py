"""The guidance keys a pursuit law sets itself: a law chosen by an override takes ``N`` and
``c`` from the law, in place of the file's, which were written for another law."""

from __future__ import annotations

import logging
from typing import Any

from pbtrack.config.schema import PURSUIT_LAWS, Scenario

log = logging.getLogger(__name__)

LAW_KEYS = ("N", "c")
"""The guidance keys that a pursuit law sets itself (N = 1; c = 0, or the lead)."""


def take_law_keys(data: dict[str, Any], overridden: list[str]) -> dict[str, Any]:
    """Leave out of ``data`` the file's ``N`` and ``c`` when an override chose a pursuit law;
    keys that are overridden too are kept, and checked against the law as usual. Returns
    the file's values that were left out."""
    guidance = data.get("guidance")
    if "guidance.law" not in overridden or not isinstance(guidance, dict):
        return {}
    if guidance.get("law") not in PURSUIT_LAWS:
        return {}
    return {
        key: guidance.pop(key)
        for key in LAW_KEYS
        if key in guidance and f"guidance.{key}" not in overridden
    }


def say_law_keys(taken: dict[str, Any], scenario: Scenario, source: str) -> None:
    """One line naming the file's values that the law replaced (those it changed)."""
    changed = {k: v for k, v in taken.items() if not _same_number(v, getattr(scenario.guidance, k))}
    if changed:
        log.warning(
            "%s: guidance.law=%s on the command line: its N and c are the law's, in place "
            "of the file's %s",
            source,
            scenario.guidance.law,
            ", ".join(f"guidance.{key} = {value}" for key, value in changed.items()),
        )


def _same_number(written: Any, value: Any) -> bool:
    """Whether a file's value (as written: 0.0, 1, "pi/4") is the number ``value``."""
    try:
        return float(written) == float(value)
    except (TypeError, ValueError):
        return False
