"""Plug-ins chosen by name in a scenario: pbtrack's own, registered here, or a user's
factory named ``"module:attribute"``, imported in every process that runs the scenario
(``pbtrack eval`` workers included, which import it afresh)."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any

Factory = Callable[..., Any]

_BUILT_IN: dict[str, dict[str, Factory]] = {"detector": {}, "guidance law": {}}
"""Each kind of plug-in: its built-ins by name."""


def register(kind: str, name: str) -> Callable[[Factory], Factory]:
    """Register a built-in factory of ``kind`` under ``name`` (as a decorator)."""

    def add(factory: Factory) -> Factory:
        _BUILT_IN[kind][name] = factory
        return factory

    return add


def built_in(kind: str) -> list[str]:
    """The names of the built-ins of ``kind``."""
    _load_built_ins()
    return sorted(_BUILT_IN[kind])


def resolve(kind: str, spec: str) -> Factory:
    """The factory that ``spec`` names: a built-in's name or ``"module:attribute"``.

    Raises:
        ValueError: a one-line reason (the caller names the scenario key).
    """
    _load_built_ins()
    if ":" not in spec:
        if spec in _BUILT_IN[kind]:
            return _BUILT_IN[kind][spec]
        raise ValueError(
            f"unknown {kind} {spec!r}: a built-in ({', '.join(built_in(kind))}) or "
            "'module:attribute' naming your factory"
        )
    module_name, _, attribute = spec.partition(":")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # an ImportError, or the module's own error on import
        raise ValueError(f"cannot import {module_name!r} ({type(exc).__name__}: {exc})") from None
    factory = getattr(module, attribute, None)
    if not callable(factory):
        raise ValueError(f"{module_name!r} has no callable {attribute!r}")
    return factory


def build(kind: str, spec: str, options: Mapping[str, Any], contract: str) -> Any:
    """Call the factory ``spec`` names with ``options`` and check that what it made has the
    callable method ``contract``.

    Raises:
        ValueError: a one-line reason.
    """
    factory = resolve(kind, spec)
    try:
        made = factory(**options)
    except Exception as exc:
        raise ValueError(f"{spec!r}(**options) failed ({type(exc).__name__}: {exc})") from None
    if not callable(getattr(made, contract, None)):
        raise ValueError(f"{spec!r} made a {type(made).__name__} without a {contract}() method")
    return made


def _load_built_ins() -> None:
    if not _BUILT_IN["detector"]:
        importlib.import_module("pbtrack.perception.detector")  # registers hsv_blob
