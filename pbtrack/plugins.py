"""The plug-in registry: every detector, guidance law and goal motion is chosen by name.

A name resolves, in this order, to:

1. a factory registered in this process, ``pbtrack.register(kind, name, factory)``;
2. one of pbtrack's own, registered here by ``module:attribute`` (imported on first use);
3. an installed package's entry point in the group ``pbtrack.detectors``,
   ``pbtrack.laws`` or ``pbtrack.motions``;
4. ``"module:attribute"``, a user's factory imported in every process that runs the
   scenario (``pbtrack eval`` workers included, which import it afresh) from
   ``PYTHONPATH`` or, after it, the current folder.

The kinds are ``detector``, ``law`` and ``motion``; their contracts are in
docs/user-guide.md. This module imports nothing of pbtrack's but its errors: every layer
may use it.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.metadata
import numbers
import os
import re
import sys
import sysconfig
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

Factory = Callable[..., Any]

KINDS = ("detector", "law", "motion")
"""The kinds of plug-in."""
LABEL = {"detector": "detector", "law": "guidance law", "motion": "goal motion"}
"""How messages name each kind."""
ENTRY_POINT_GROUP = {kind: f"pbtrack.{kind}s" for kind in KINDS}
"""Where an installed package declares its plug-ins: ``pbtrack.detectors``, ``pbtrack.laws``,
``pbtrack.motions`` (``[project.entry-points."pbtrack.detectors"]`` in its pyproject.toml)."""

_BUILT_IN: dict[str, dict[str, str]] = {
    "detector": {
        "hsv_blob": "pbtrack.perception.detector:HsvBlobDetector",
        "threshold": "pbtrack.perception.threshold:ThresholdDetector",
    },
    "law": {
        name: f"pbtrack.guidance.laws:{cls}"
        for name, cls in {
            "pn": "PnLaw",
            "pn_rate": "PnRateLaw",
            "apn": "ApnLaw",
            "pure_pursuit": "PnLaw",
            "deviated_pursuit": "PnLaw",
        }.items()
    },
    "motion": {
        name: f"pbtrack.goal.factory:{function}"
        for name, function in {
            "stationary": "stationary",
            "line": "line",
            "circle": "circle",
            "sinusoid": "sinusoid",
            "zigzag": "zigzag",
            "random": "random_manoeuvres",
            "waypoints": "waypoints",
            "flee": "flee",
            "flee_when_close": "flee_when_close",
            "jink": "jink",
            "hide": "hide",
        }.items()
    },
}
"""pbtrack's own plug-ins of each kind, by name: where their factories live."""

_REGISTERED: dict[str, dict[str, Factory]] = {kind: {} for kind in KINDS}
"""The factories registered in this process, by kind and name."""

_USER_MODULES: set[str] = set()
"""The top-level modules of the users' plug-ins imported so far."""


def _kind(kind: str) -> str:
    if kind not in KINDS:
        raise ValueError(f"unknown kind of plug-in {kind!r}: one of {', '.join(KINDS)}")
    return kind


def register(kind: str, name: str, factory: Factory) -> Factory:
    """Register ``factory`` as the ``kind`` plug-in called ``name`` in this process; a
    scenario then names it like a built-in (``perception.detector: name``). ``pbtrack eval``
    hands the registration to its worker processes, which import the factory by its module
    and name, so it must be defined at the top level of a module.

    Raises:
        ValueError: an unknown kind, a name that is not a plain identifier, a built-in's
            name, or a factory that is not callable.
    """
    _kind(kind)
    if not re.fullmatch(r"[A-Za-z_][\w.]*", name):
        raise ValueError(f"{name!r} is not a plug-in name (letters, digits, _ and .)")
    if name in _BUILT_IN[kind]:
        raise ValueError(f"{name!r} is pbtrack's own {LABEL[kind]}; choose another name")
    if not callable(factory):
        raise ValueError(f"the factory registered as {name!r} is not callable")
    _REGISTERED[kind][name] = factory
    return factory


def unregister(kind: str, name: str) -> None:
    """Undo :func:`register` (nothing happens where ``name`` is not registered)."""
    _REGISTERED[_kind(kind)].pop(name, None)


def registrations() -> list[tuple[str, str, str]]:
    """The in-process registrations as ``(kind, name, "module:qualified name")``, to hand
    to another process (:func:`restore`)."""
    return [
        (kind, name, f"{factory.__module__}:{factory.__qualname__}")
        for kind in KINDS
        for name, factory in sorted(_REGISTERED[kind].items())
    ]


def restore(entries: Sequence[tuple[str, str, str]]) -> None:
    """Register again, in this process, what :func:`registrations` gave in another.

    Raises:
        ValueError: a factory that cannot be imported by its name (defined inside a
            function, or a lambda).
    """
    for kind, name, where in entries:
        module_name, _, qualname = where.partition(":")
        try:
            target: Any = importlib.import_module(module_name)
            for part in qualname.split("."):
                target = getattr(target, part)
        except Exception as exc:
            raise ValueError(
                f"the {LABEL[kind]} registered as {name!r} ({where}) cannot be imported in a "
                f"worker process ({type(exc).__name__}: {exc}); define its factory at the "
                "top level of a module"
            ) from None
        _REGISTERED[kind][name] = target


def names(kind: str) -> list[str]:
    """Every name of ``kind`` that resolves without a colon: pbtrack's own, those
    registered here and those of installed packages."""
    return sorted(
        {*_BUILT_IN[_kind(kind)], *_REGISTERED[kind], *(e.name for e in _entry_points(kind))}
    )


def is_built_in(kind: str, spec: str) -> bool:
    """Whether ``spec`` names one of pbtrack's own plug-ins of ``kind``."""
    return spec in _BUILT_IN[_kind(kind)] and spec not in _REGISTERED[kind]


def _entry_points(kind: str) -> list[importlib.metadata.EntryPoint]:
    return list(importlib.metadata.entry_points(group=ENTRY_POINT_GROUP[kind]))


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


def resolve(kind: str, spec: str) -> Factory:
    """The factory that ``spec`` names (see the module's docstring for the order).

    Raises:
        ValueError: a one-line reason (the caller names the scenario key).
    """
    label = LABEL[_kind(kind)]
    if ":" not in spec:
        if spec in _REGISTERED[kind]:
            return _REGISTERED[kind][spec]
        if spec in _BUILT_IN[kind]:
            return _import(_BUILT_IN[kind][spec])
        for entry in _entry_points(kind):
            if entry.name == spec:
                return _loaded(entry, label)
        known = names(kind)
        close = difflib.get_close_matches(spec, known, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ValueError(
            f"unknown {label} {spec!r}{hint}: one of {', '.join(known)}, or "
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


def _import(where: str) -> Any:
    module_name, _, attribute = where.partition(":")
    module = importlib.import_module(module_name)
    for part in attribute.split("."):
        module = getattr(module, part)
    return module


def _loaded(entry: importlib.metadata.EntryPoint, label: str) -> Factory:
    try:
        factory = call(entry.load)
    except Exception as exc:
        raise ValueError(
            f"the installed {label} {entry.name!r} ({entry.value}) cannot be imported "
            f"({type(exc).__name__}: {exc})"
        ) from None
    if not callable(factory):
        raise ValueError(f"the installed {label} {entry.name!r} ({entry.value}) is not callable")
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
        raise ValueError(
            f"{spec!r} made {article(type(made).__name__)} without a {contract}() method"
        )
    return made


def article(noun: str) -> str:
    """``noun`` with its indefinite article: "a Blob", "an Estimate"."""
    return f"{'an' if noun[:1].lower() in 'aeiou' else 'a'} {noun}"


def real(value: Any) -> float:
    """A plug-in's number as a float: a real number, not a string or a bool.

    Raises:
        TypeError: it is not one.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{value!r} is not a number")
    return float(value)
