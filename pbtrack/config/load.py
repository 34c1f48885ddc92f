"""Loading a scenario: YAML → overrides → validation, every mistake as one clear line."""

from __future__ import annotations

import difflib
import types
import typing
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from pbtrack.assets import bundled_scenarios
from pbtrack.config.schema import Scenario
from pbtrack.errors import ScenarioError


def resolve_scenario_path(name_or_path: str) -> Path:
    """A scenario file given as a path, or as a bundled name such as ``paper/ex1_stationary``."""
    return resolve_named_file(name_or_path, bundled_scenarios(), "scenario", "pbtrack scenarios")


def resolve_named_file(
    name_or_path: str, bundled: Mapping[str, Path], kind: str, lister: str
) -> Path:
    """A file given as a path, or by its name in ``bundled``; a clear error naming the
    nearest bundled ``kind`` and the command ``lister`` that lists them otherwise."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    key = name_or_path.removesuffix(".yaml")
    if key in bundled:
        return bundled[key]
    if path.exists():
        raise ScenarioError(name_or_path, None, "is not a file")
    hint = difflib.get_close_matches(key, list(bundled), n=1)
    suggestion = f" (did you mean {hint[0]!r}?)" if hint else ""
    raise ScenarioError(
        name_or_path,
        None,
        f"no such file or bundled {kind}{suggestion}; `{lister}` lists them",
    )


def read_scenario_mapping(path: Path) -> dict[str, Any]:
    """The raw mapping of a scenario file; a clear error if it cannot be read or parsed."""
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(source, None, "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(source, None, f"cannot be read ({exc})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "syntax error"
        raise ScenarioError(source, None, f"not valid YAML{where}: {problem}") from None
    if data is None:
        raise ScenarioError(source, None, "is empty; a scenario is a mapping of sections")
    if not isinstance(data, dict):
        raise ScenarioError(
            source, None, f"must be a mapping of sections, not a {type(data).__name__}"
        )
    return data


def parse_override(text: str) -> tuple[str, Any]:
    """``"guidance.N=4"`` → ``("guidance.N", 4)``; the value is read as YAML."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ScenarioError("--set", text, "expected KEY=VALUE, e.g. guidance.N=4")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        raise ScenarioError("--set", key, f"cannot read the value {raw!r}") from None
    return key, value


def apply_override(data: dict[str, Any], key: str, value: Any, source: str) -> None:
    """Set ``value`` at the dotted ``key`` of ``data`` (list items by index), in place."""
    parts = key.split(".")
    node: Any = data
    for depth, part in enumerate(parts[:-1]):
        here = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            node = node[_list_index(node, part, here, source)]
            continue
        child = node.get(part)
        if child is None:
            child = node[part] = {}
        if not isinstance(child, dict | list):
            raise ScenarioError(source, here, f"is a value, not a section (cannot set {key})")
        node = child
    last = parts[-1]
    if isinstance(node, list):
        node[_list_index(node, last, key, source)] = value
    else:
        node[last] = value


def _list_index(items: list[Any], part: str, key: str, source: str) -> int:
    if not part.isdigit() or int(part) >= len(items):
        raise ScenarioError(source, key, f"no item {part!r} in a list of {len(items)}")
    return int(part)


def load_scenario(
    name_or_path: str | Path,
    overrides: Iterable[str] | Mapping[str, Any] = (),
    seed: int | None = None,
) -> Scenario:
    """Read, override and validate a scenario.

    Args:
        name_or_path: a file path or a bundled scenario name.
        overrides: ``KEY=VALUE`` strings (as given to ``--set``) or a mapping of dotted keys.
        seed: replaces the scenario's seed when given.

    Raises:
        ScenarioError: naming the file, the dotted key and the problem.
    """
    path = resolve_scenario_path(str(name_or_path))
    data = read_scenario_mapping(path)
    pairs = (
        list(overrides.items())
        if isinstance(overrides, Mapping)
        else [parse_override(text) for text in overrides]
    )
    source = str(path)
    for key, value in pairs:
        apply_override(data, key, value, source)
    if seed is not None:
        data["seed"] = seed
    data.setdefault("name", _default_name(path))
    return validate_scenario(data, source, overridden=[key for key, _ in pairs])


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
        if any(key == o or key.startswith(o + ".") for o in overridden):
            problem += " (set on the command line)"
        raise ScenarioError(source, key or None, problem) from None


def _default_name(path: Path) -> str:
    for name, bundled in bundled_scenarios().items():
        if bundled.resolve() == path.resolve():
            return name
    return path.stem


def describe_error(error: Mapping[str, Any]) -> tuple[str, str]:
    """A pydantic error as (dotted key, short problem)."""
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
        hint = difflib.get_close_matches(parts[-1], list(parent.model_fields), n=1)
        return key, "unknown key" + (f" (did you mean {hint[0]!r}?)" if hint else "")
    return key, describe_problem(error)


def describe_problem(error: Mapping[str, Any]) -> str:
    kind = error["type"]
    ctx = error.get("ctx") or {}
    got = error.get("input")
    if kind == "missing":
        return "too few items" if isinstance(error["loc"][-1], int) else "required key is missing"
    if kind == "union_tag_invalid":
        return f"unknown type {ctx.get('tag')!r}; expected one of {ctx.get('expected_tags')}"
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
        return f"must be {symbol} {ctx.get(name)} (got {got!r})"
    message = str(error["msg"]).removeprefix("Value error, ")
    message = message[0].lower() + message[1:] if message else kind
    return f"{message} (got {got!r})" if not isinstance(got, dict | list) else message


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
        if tag in typing.get_args(member.model_fields["type"].annotation):
            return member
    return None
