"""Reading YAML that a user wrote, with bounds: a hostile file is one clear error, never a
hang, a blown stack or a silently dropped key.

PyYAML's ``safe_load`` keeps the last of two equal keys, follows aliases into structures far
larger than the file (a "billion laughs"), accepts an alias that refers to itself, and
composes nesting recursively until Python's stack gives out. :func:`parse_yaml` refuses all
four, naming the line.
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

import yaml
from yaml.constructor import ConstructorError
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

MAX_BYTES = 4_000_000
"""Longest scenario or suite file [bytes]."""
MAX_DEPTH = 40
"""Deepest nesting of mappings and lists, aliases followed."""
MAX_NODES = 200_000
"""Most values in a document once every alias is expanded."""

_MERGE_TAG = "tag:yaml.org,2002:merge"


class YamlLimitError(yaml.YAMLError):
    """The text is valid YAML but exceeds a bound, or repeats a key."""

    def __init__(self, problem: str, mark: yaml.Mark | None) -> None:
        super().__init__(problem)
        self.problem = problem
        self.problem_mark = mark


class _BoundedLoader(yaml.SafeLoader):
    """``SafeLoader`` that bounds nesting and alias expansion and rejects repeated keys."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Node | None, index: object) -> Node | None:
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise YamlLimitError(f"nested deeper than {MAX_DEPTH} levels", mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def compose_document(self) -> Node | None:
        node = super().compose_document()
        if node is not None:
            _check_expansion(node)
        return node

    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict[Any, Any]:
        if isinstance(node, MappingNode):
            seen: dict[Hashable, Node] = {}
            for key_node, _ in node.value:
                if key_node.tag == _MERGE_TAG:
                    continue
                key = self.construct_object(key_node, deep=True)
                if not isinstance(key, str):
                    raise YamlLimitError(
                        f"the key {key!r} is not text (quote it)", key_node.start_mark
                    )
                if key in seen:
                    first = seen[key].start_mark.line + 1
                    raise YamlLimitError(
                        f"the key {key!r} is repeated (first at line {first})",
                        key_node.start_mark,
                    )
                seen[key] = key_node
        return super().construct_mapping(node, deep=deep)


def _check_expansion(root: Node) -> None:
    """Raise when ``root``, every alias expanded, refers to itself, nests deeper than
    :data:`MAX_DEPTH` or holds more than :data:`MAX_NODES` values. Iterative, and each node
    is measured once, so a bomb costs as much as its text."""
    sizes: dict[int, tuple[int, int]] = {}  # id(node) → (values, depth)
    on_path: set[int] = set()
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if children_done:
            on_path.discard(key)
            children = _children(node)
            size = 1 + sum(sizes[id(child)][0] for child in children)
            depth = 1 + max((sizes[id(child)][1] for child in children), default=0)
            if size > MAX_NODES:
                raise YamlLimitError(
                    f"expands to more than {MAX_NODES} values (aliases)", node.start_mark
                )
            if depth > MAX_DEPTH:
                raise YamlLimitError(
                    f"nested deeper than {MAX_DEPTH} levels (aliases)", node.start_mark
                )
            sizes[key] = (size, depth)
            continue
        if key in sizes:
            continue
        if key in on_path:
            raise YamlLimitError("an alias refers to the value that holds it", node.start_mark)
        on_path.add(key)
        stack.append((node, True))
        stack.extend((child, False) for child in _children(node) if id(child) not in sizes)


def _children(node: Node) -> list[Node]:
    if isinstance(node, ScalarNode):
        return []
    if isinstance(node, SequenceNode):
        return list(node.value)
    return [part for pair in node.value for part in pair]


def parse_yaml(text: str) -> Any:
    """The value of one YAML document, within the bounds above.

    Raises:
        yaml.YAMLError: a syntax error or a bound exceeded (with ``problem`` and
            ``problem_mark`` where known).
        ValueError: a value PyYAML cannot construct (e.g. the date ``2024-13-40``).
    """
    if len(text) > MAX_BYTES:
        raise YamlLimitError(f"is longer than {MAX_BYTES} characters", None)
    loader = _BoundedLoader(text)
    try:
        return loader.get_single_data()
    except ConstructorError:
        raise
    except (OverflowError, TypeError) as exc:
        raise ValueError(str(exc)) from None
    finally:
        loader.dispose()
