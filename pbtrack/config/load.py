"""Loading a scenario: YAML → overrides → validation, every mistake as one clear line."""

from __future__ import annotations

import difflib
import re
import types
import typing
from collections.abc import Callable, Iterable, Mapping
from copy import deepcopy
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from pbtrack.assets import bundled_scenarios, scenarios_dir
from pbtrack.config.law_keys import say_law_keys, take_law_keys
from pbtrack.config.schema import (
    MOTION_TYPES,
    NAME_LENGTH,
    PLUGIN_TAG,
    BoxObstacle,
    CylinderObstacle,
    KeyedError,
    Motion,
    Scenario,
    UserMotion,
)
from pbtrack.config.yaml_text import MAX_BYTES, YamlLimitError, parse_yaml
from pbtrack.errors import ScenarioError

MAX_VARIANTS_CHECKED = 200
"""Most experiment variants validated with a scenario (each one is a full validation)."""


def is_suite(data: Mapping[str, Any]) -> bool:
    """Whether a file's mapping is an evaluation suite (it has ``blocks``, and no ``robot``)
    rather than a scenario: the one rule every command decides it by."""
    return "blocks" in data and "robot" not in data


def resolve_scenario_path(name_or_path: str) -> Path:
    """A scenario file given as a path, or as a bundled name such as ``paper/ex1_stationary``."""
    try:
        return resolve_named_file(
            name_or_path, bundled_scenarios(), "scenario", "pbtrack scenarios"
        )
    except ScenarioError:
        key = name_or_path.removesuffix(".yaml")
        suite = scenarios_dir() / "suites" / f"{key}.yaml"
        if not path_exists(name_or_path) and path_exists(suite):
            raise ScenarioError(
                name_or_path,
                None,
                f"is a bundled suite, not a scenario: `pbtrack eval {key}` runs it",
            ) from None
        raise


def resolve_named_file(
    name_or_path: str, bundled: Mapping[str, Path], kind: str, lister: str
) -> Path:
    """A file given as a path, or by its name in ``bundled``; a clear error naming the
    nearest bundled ``kind`` and the command ``lister`` that lists them otherwise."""
    if not name_or_path or "\0" in name_or_path:
        raise ScenarioError(repr(name_or_path), None, f"is not a file or a bundled {kind} name")
    path = Path(name_or_path)
    key = name_or_path.removesuffix(".yaml")
    try:
        if path.is_file():
            return path
        if key in bundled:
            return bundled[key]
        if path.is_dir():
            raise ScenarioError(name_or_path, None, "is a folder, not a file")
        if path.exists():
            raise ScenarioError(name_or_path, None, "is not a file")
    except OSError as exc:  # a name too long for the file system, say
        raise ScenarioError(name_or_path, None, f"cannot be a file ({exc.strerror})") from None
    hint = difflib.get_close_matches(key, list(bundled), n=1)
    suggestion = f" (did you mean {hint[0]!r}?)" if hint else ""
    raise ScenarioError(
        name_or_path,
        None,
        f"no such file or bundled {kind}{suggestion}; `{lister}` lists them",
    )


def path_exists(path: str | Path) -> bool:
    """``Path(path).exists()``, False for a name the file system cannot hold."""
    try:
        return Path(path).exists()
    except OSError:
        return False


def source_name(name_or_path: str, path: Path) -> str:
    """How errors name a file: as the user gave it; a bundled one by its bundled name
    (``chase_vision``), not by where it is installed."""
    if Path(name_or_path) == path:
        return name_or_path
    return name_or_path.removesuffix(".yaml")


def read_scenario_mapping(path: Path, source: str | None = None) -> dict[str, Any]:
    """The raw mapping of a scenario (or suite) file; a clear error if it cannot be read or
    parsed, is empty, repeats a key or exceeds a size bound (:mod:`pbtrack.config.yaml_text`).
    ``source`` names the file in errors (its path by default)."""
    source = str(path) if source is None else source
    try:
        with path.open("rb") as stream:
            raw = stream.read(MAX_BYTES + 1)
    except FileNotFoundError:
        raise ScenarioError(source, None, "no such file") from None
    except IsADirectoryError:
        raise ScenarioError(source, None, "is a folder, not a file") from None
    except OSError as exc:  # the environment's failure (permission denied, I/O error): exit 1
        raise OSError(exc.errno, exc.strerror, source) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ScenarioError(source, None, "is not UTF-8 text (a binary file?)") from None
    data = _parse_text(text, source, None)
    if data is None:
        raise ScenarioError(source, None, "is empty; a scenario is a mapping of sections")
    if not isinstance(data, dict):
        raise ScenarioError(
            source, None, f"must be a mapping of sections, not a {type(data).__name__}"
        )
    return data


def _parse_text(text: str, source: str, key: str | None) -> Any:
    try:
        return parse_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "syntax error"
        raise ScenarioError(source, key, f"not valid YAML{where}: {problem}") from None
    except ValueError as exc:
        raise ScenarioError(source, key, f"not valid YAML: {exc}") from None


def parse_override(text: str) -> tuple[str, Any]:
    """``"guidance.N=4"`` → ``("guidance.N", 4)``; the value is read as YAML."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ScenarioError("--set", text, "expected KEY=VALUE, e.g. guidance.N=4")
    if not raw.strip():
        return key, None
    try:
        return key, parse_yaml(raw)
    except (yaml.YAMLError, ValueError) as exc:
        problem = getattr(exc, "problem", None)
        detail = f" ({problem})" if isinstance(exc, YamlLimitError) else ""
        raise ScenarioError("--set", key, f"cannot read the value {raw[:60]!r}{detail}") from None


def apply_override(data: dict[str, Any], key: str, value: Any, source: str) -> None:
    """Set ``value`` at the dotted ``key`` of ``data`` (list items by index), in place."""
    if not isinstance(key, str) or not key:
        raise ScenarioError(source, repr(key), "an override's key must be text" + _CLI)
    parts = key.split(".")
    if not all(parts):
        raise ScenarioError(source, key, "a dotted key has an empty part" + _CLI)
    node: Any = data
    for depth, part in enumerate(parts[:-1]):
        here = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            child = node[_list_index(node, part, here, source)]
        else:
            child = node.get(part)
            if child is None:
                following = parts[depth + 1]
                if following.isdecimal() or following.startswith("-"):
                    raise ScenarioError(
                        source,
                        f"{here}.{following}",
                        f"no item {following!r}: {here} is unset" + _CLI,
                    )
                child = node[part] = {}
        if not isinstance(child, dict | list):
            raise ScenarioError(
                source, here, f"is a value, not a section (cannot set {key})" + _CLI
            )
        node = child
    last = parts[-1]
    if isinstance(node, list):
        node[_list_index(node, last, key, source)] = value
    else:
        node[last] = value


_CLI = " (set on the command line)"
CLI_SUFFIX = _CLI
"""What a problem of an override ends with."""


def _list_index(items: list[Any], part: str, key: str, source: str) -> int:
    if not part.isdecimal() or int(part) >= len(items):
        raise ScenarioError(source, key, f"no item {part!r} in a list of {len(items)}" + _CLI)
    return int(part)


Validate = Callable[[Mapping[str, Any], str, Iterable[str]], Scenario]
"""Validates a raw mapping read from a source, with the keys overridden: validation alone
(:func:`validate_scenario`) or with the resolve step after it (:mod:`pbtrack.resolve`)."""


def build_scenario(
    data: dict[str, Any],
    source: str,
    overrides: Iterable[str] | Mapping[str, Any] = (),
    seed: int | None = None,
    default_name: str = "",
    *,
    validate: Validate,
) -> Scenario:
    """Override (in place) and ``validate`` a scenario's raw mapping, as read from
    ``source``; the experiment's variants are validated too."""
    if is_suite(data):
        raise ScenarioError(
            source,
            None,
            "is an evaluation suite (it has blocks), not a scenario: `pbtrack eval` runs it",
        )
    pairs = (
        list(overrides.items())
        if isinstance(overrides, Mapping)
        else [parse_override(text) for text in overrides]
    )
    # variants are checked on the scenario as written: an override may remove what a
    # variant changes (``--set obstacles=[]``) in a run that does not use the variants
    touches_experiment = any(key.split(".")[0] == "experiment" for key, _ in pairs)
    written = (
        deepcopy(data)
        if pairs and not touches_experiment and isinstance(data.get("experiment"), dict)
        else data
    )
    for key, value in pairs:
        apply_override(data, key, value, source)
    taken = take_law_keys(data, [key for key, _ in pairs])
    if seed is not None:
        data["seed"] = seed
    data.setdefault("name", default_name)
    overridden = [key for key, _ in pairs] + ([] if seed is None else ["seed"])
    scenario = validate(data, source, overridden)
    if not isinstance(overrides, Mapping):  # said for --set, not for a suite's set
        say_law_keys(taken, scenario, source)
    if scenario.experiment is not None:
        written.setdefault("name", default_name)
        _check_variants(written, source, overridden if written is data else [], validate)
    return scenario


def _check_variants(
    data: Mapping[str, Any], source: str, overridden: list[str], validate: Validate
) -> None:
    """Validate every experiment variant on top of the scenario, so that a mistake in one is
    found when the scenario is loaded, not when ``pbtrack paper`` reaches it."""
    base = {k: v for k, v in data.items() if k != "experiment"}
    variants = data["experiment"]["variants"]
    if len(variants) > MAX_VARIANTS_CHECKED:
        raise ScenarioError(
            source, "experiment.variants", f"at most {MAX_VARIANTS_CHECKED} (got {len(variants)})"
        )
    for index, variant in enumerate(variants):
        where = f"experiment.variants.{index} ({variant['label']})"
        copy = deepcopy(base)
        try:
            for key, value in variant["set"].items():
                apply_override(copy, key, value, source)
            validate(copy, source, overridden)
        except ScenarioError as exc:
            inner = f": {exc.key}" if exc.key else ""
            problem = exc.problem.removesuffix(_CLI)
            raise ScenarioError(source, where + inner, problem) from None


def validate_scenario(
    data: Mapping[str, Any], source: str, overridden: Iterable[str] = ()
) -> Scenario:
    """Validate a raw mapping; the first problem becomes a :class:`ScenarioError`."""
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        # An unknown key is usually the cause of the other complaints (a misspelt key
        # leaves the real one missing), so it is reported first.
        errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")
        error = errors[0]
        key, problem = describe_error(error)
        overridden = list(overridden)
        if error["type"] == "extra_forbidden":
            problem += _replaced_type_hint(data, key, overridden)
        raise scenario_error(source, key, problem, overridden) from None
    except RecursionError:
        raise ScenarioError(source, None, "nested too deeply") from None


def scenario_error(source: str, key: str, problem: str, overridden: Iterable[str]) -> ScenarioError:
    """The error for ``problem`` at ``key``, saying so where the key came from ``--set``."""
    if any(
        key == o or f"{key}.".startswith(f"{o}.") or o.startswith(f"{key}.") for o in overridden
    ):
        problem += _CLI
    return ScenarioError(source, key or None, problem)


def _replaced_type_hint(data: Mapping[str, Any], key: str, overridden: list[str]) -> str:
    """When ``--set X.type=T`` left keys of the old type behind: how to replace all of X."""
    section = key.rpartition(".")[0]
    if not section or f"{section}.type" not in overridden:
        return ""
    node: Any = data
    for part in section.split("."):
        node = node[int(part)] if isinstance(node, list) else node.get(part)
    new_type = node.get("type") if isinstance(node, Mapping) else None
    model = _model_of_type(new_type)
    if model is None:
        return ""
    required = [
        name for name, field in model.model_fields.items() if field.is_required() and name != "type"
    ]
    example = ", ".join([f"type: {new_type}"] + [f"{name}: …" for name in required])
    return (
        f" ({section}.type changed to {new_type!r}: set the whole section, "
        f"e.g. --set '{section}={{{example}}}')"
    )


def _model_of_type(tag: object) -> type[BaseModel] | None:
    for model in (*_models_in(Motion), CylinderObstacle, BoxObstacle):
        if tag in typing.get_args(model.model_fields["type"].annotation):
            return model
    return None


def default_name(path: Path) -> str:
    for name, bundled in bundled_scenarios().items():
        if bundled.resolve() == path.resolve():
            return name
    return re.sub(r"[^\w.+ -]+", "_", path.stem)[:NAME_LENGTH]


def describe_error(error: Mapping[str, Any]) -> tuple[str, str]:
    """A pydantic error as (dotted key, short problem)."""
    keyed = (error.get("ctx") or {}).get("error")
    if isinstance(keyed, KeyedError):  # a cross-section check names its own key
        return keyed.key, keyed.problem
    model: type[BaseModel] | None = Scenario
    parent: type[BaseModel] | None = None
    parts: list[str] = []
    for part in error["loc"]:
        if isinstance(part, int):
            parts.append(str(part))
            continue
        if model is None:
            continue  # past a leaf, pydantic names the union member that failed: not a key
        if part not in model.model_fields and (member := _tagged_member(model, part)):
            model = member  # a tagged union's tag: the user wrote it as `type:`, not as a key
            continue
        parent, model = model, _field_model(model, part)
        parts.append(part)
    key = ".".join(parts)
    if error["type"] == "extra_forbidden" and parent is not None and parts:
        hint = _nearest_key(parts[-1], list(parent.model_fields))
        return key, "unknown key" + (f" (did you mean {hint!r}?)" if hint else "")
    return key, describe_problem(error)


def _nearest_key(key: str, known: list[str]) -> str | None:
    """The known key ``key`` was probably meant to be: a close spelling, or a longer key it
    abbreviates (``amp`` → ``amplitude``)."""
    hint = difflib.get_close_matches(key, known, n=1)
    if hint:
        return hint[0]
    longer = [name for name in known if len(key) >= 2 and name.startswith(key)]
    return longer[0] if len(longer) == 1 else None


def describe_problem(error: Mapping[str, Any]) -> str:
    kind = error["type"]
    ctx = error.get("ctx") or {}
    got = error.get("input")
    if kind == "missing":
        at_item = bool(error["loc"]) and isinstance(error["loc"][-1], int)
        return "too few items" if at_item else "required key is missing"
    if kind == "union_tag_invalid":
        expected = ctx.get("expected_tags")
        if PLUGIN_TAG in str(expected):  # the goal's motions: zigzag shares a member's tag
            expected = ", ".join(repr(t) for t in (*MOTION_TYPES, PLUGIN_TAG))
        return f"unknown type {ctx.get('tag')!r}; expected one of {expected}"
    if kind == "union_tag_not_found":
        return "needs a 'type' key"
    bounds = {
        "greater_than_equal": ("≥", "ge"),
        "greater_than": (">", "gt"),
        "less_than_equal": ("≤", "le"),
        "less_than": ("<", "lt"),
    }
    if kind in bounds:
        symbol, name = bounds[kind]
        return f"must be {symbol} {ctx.get(name)} (got {_shown(got)})"
    message = str(error["msg"]).removeprefix("Value error, ")
    message = message[0].lower() + message[1:] if message else kind
    if isinstance(got, str) and (number := _yaml_float(got)) is not None:
        message += f" (YAML reads {got.strip()} as text: write {number})"
    return f"{message} (got {_shown(got)})" if not isinstance(got, dict | list) else message


def _yaml_float(text: str) -> str | None:
    """``text`` written so that YAML reads it as a number, when it is a number in scientific
    notation that YAML reads as text (YAML 1.1 wants a point and a signed exponent:
    ``1e9`` → ``1.0e+9``, ``1e-9`` → ``1.0e-9``); None otherwise."""
    match = re.fullmatch(r"([-+]?\d+)(\.\d*)?[eE]([-+]?)(\d+)", text.strip())
    if match is None:
        return None
    whole, fraction, sign, exponent = match.groups()
    return f"{whole}{fraction or '.0'}e{sign or '+'}{exponent}"


def _shown(value: object, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters: an error stays one short line."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _field_model(model: type[BaseModel], name: str) -> type[BaseModel] | None:
    field = model.model_fields.get(name)
    if field is None:
        return None
    candidates = _models_in(field.annotation)
    return candidates[0] if len(candidates) == 1 else _UnionMarker.of(candidates)


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    found: list[type[BaseModel]] = []
    for arg in typing.get_args(annotation):
        found.extend(_models_in(arg))
    return found


class _UnionMarker(BaseModel):
    """Stands for a tagged union of sections while walking an error's location."""

    members: typing.ClassVar[list[type[BaseModel]]] = []

    @classmethod
    def of(cls, members: list[type[BaseModel]]) -> type[BaseModel] | None:
        if not members:
            return None
        return types.new_class("Union", (cls,), exec_body=lambda ns: ns.update(members=members))


def _tagged_member(model: type[BaseModel], tag: str) -> type[BaseModel] | None:
    if not issubclass(model, _UnionMarker):
        return None
    for member in model.members:
        field = member.model_fields.get("type")  # a draw's laws have no type: no tag
        if field is not None and tag in typing.get_args(field.annotation):
            return member
        if tag == PLUGIN_TAG and member is UserMotion:
            return member
    return None
