"""Plug-ins chosen by name in a scenario: pbtrack's own, registered here, or a user's
factory named ``"module:attribute"``, imported in every process that runs the scenario
(``pbtrack eval`` workers included, which import it afresh) from ``PYTHONPATH`` or, after
it, the current folder."""

from __future__ import annotations

import importlib
import math
import numbers
import os
import re
import sys
import sysconfig
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from pbtrack.errors import PluginError
from pbtrack.goal.motion import GoalState

Factory = Callable[..., Any]

_BUILT_IN: dict[str, dict[str, Factory]] = {"detector": {}, "guidance law": {}, "goal motion": {}}
"""Each kind of plug-in: its built-ins by name."""


_USER_MODULES: set[str] = set()
"""The top-level modules of the users' plug-ins imported so far."""


def user_sources() -> list[str]:
    """The files or package folders of the users' plug-ins imported so far, except those
    installed as packages (those must be installed where they run, as pbtrack is): what a
    Ray cluster's workers are sent to import."""
    installed = {Path(sysconfig.get_paths()[key]).resolve() for key in ("purelib", "platlib")}
    found = []
    for name in sorted(_USER_MODULES):
        file = getattr(sys.modules.get(name), "__file__", None)
        if file is None:
            continue
        path = Path(file).resolve()
        source = path.parent if path.name == "__init__.py" else path
        if not any(source.is_relative_to(folder) for folder in installed):
            found.append(str(source))
    return found


def call(function: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """Call a user's code: a ``sys.exit`` there becomes an error like any other, and a change
    of the working folder is undone (pbtrack's paths stay where the user gave them)."""
    folder = os.getcwd()
    try:
        return function(*args, **kwargs)
    except SystemExit as exc:
        raise RuntimeError(f"called sys.exit({exc.code!r})") from None
    finally:
        if os.getcwd() != folder:
            os.chdir(folder)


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
    if not re.fullmatch(r"[\w.]+:[\w.]+", spec):
        raise ValueError(f"{spec!r} is not 'module:attribute'")
    module_name, _, attribute = spec.partition(":")
    if os.getcwd() not in sys.path:  # as ``python -m`` would: the user's folder, last
        sys.path.append(os.getcwd())
    try:
        module = call(importlib.import_module, module_name)
    except Exception as exc:  # an ImportError, or the module's own error on import
        raise ValueError(f"cannot import {module_name!r} ({type(exc).__name__}: {exc})") from None
    _USER_MODULES.add(module_name.partition(".")[0])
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
        made = call(factory, **options)
    except Exception as exc:
        raise ValueError(f"{spec!r}(**options) failed ({type(exc).__name__}: {exc})") from None
    if not callable(getattr(made, contract, None)):
        raise ValueError(f"{spec!r} made {_a(type(made).__name__)} without a {contract}() method")
    return made


def build_motion(
    spec: str,
    start: tuple[float, float],
    options: Mapping[str, Any],
    rng: np.random.Generator | None = None,
) -> PluggedMotion:
    """A user's goal motion: ``factory(start=start, rng=rng, **options)``, checked to give a
    finite state at t = 0 (``rng`` seeded 0 when none is given, as at loading).

    Raises:
        ValueError: a one-line reason.
    """
    factory = resolve("goal motion", spec)
    rng = np.random.default_rng(0) if rng is None else rng
    try:
        made = call(factory, start=start, rng=rng, **options)
    except Exception as exc:
        raise ValueError(
            f"{spec!r}(start=…, rng=…, **options) failed ({type(exc).__name__}: {exc})"
        ) from None
    if not callable(getattr(made, "state", None)):
        raise ValueError(f"{spec!r} made {_a(type(made).__name__)} without a state() method")
    motion = PluggedMotion(made, spec)
    try:
        motion.state(0.0)
    except PluginError as exc:
        raise ValueError(f"{spec!r}: {exc.problem}") from None
    return motion


def _load_built_ins() -> None:
    if not _BUILT_IN["detector"]:
        importlib.import_module("pbtrack.perception.detector")  # registers hsv_blob


def _a(noun: str) -> str:
    return f"{'an' if noun[:1].lower() in 'aeiou' else 'a'} {noun}"


def real(value: Any) -> float:
    """A plug-in's number as a float: a real number, not a string or a bool.

    Raises:
        TypeError: it is not one.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{value!r} is not a number")
    return float(value)


class PluggedMotion:
    """A user's goal motion, whose ``state(t)`` is checked to be four finite numbers."""

    def __init__(self, motion: Any, spec: str) -> None:
        from pbtrack.config.schema import MAX_COORDINATE, MAX_SPEED  # the scenario's bounds

        self._motion, self._spec = motion, spec
        self._bounds = (MAX_COORDINATE, MAX_SPEED)

    def state(self, t: float) -> GoalState:
        try:
            x, y, heading, speed = (real(v) for v in call(self._motion.state, t))
        except Exception as exc:
            raise PluginError(
                "goal.motion.type",
                self._spec,
                f"state({t:g}) did not give (x, y, heading, speed) ({type(exc).__name__}: {exc})",
            ) from exc
        if not all(math.isfinite(v) for v in (x, y, heading, speed)):
            raise PluginError("goal.motion.type", self._spec, f"state({t:g}) is not finite")
        reach, fastest = self._bounds
        if max(abs(x), abs(y)) > reach or not 0.0 <= speed <= fastest:
            raise PluginError(
                "goal.motion.type",
                self._spec,
                f"state({t:g}) = ({x:g}, {y:g}, {heading:g}, {speed:g}) is out of bounds: "
                f"|x|, |y| ≤ {reach:g} m and 0 ≤ speed ≤ {fastest:g} m/s",
            )
        return GoalState(x, y, heading, speed)
