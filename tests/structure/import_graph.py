"""pbtrack's import graph, read from its source: every import of a pbtrack module, at the
top of a module or inside a function, except those only a type checker runs
(``if TYPE_CHECKING:``)."""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "pbtrack"

LAYERS: tuple[tuple[str, ...], ...] = (
    (
        "errors",
        "angles",
        "kinematics",
        "footprint",
        "assets",
        "stopwatch",
        "closing",
        "streams",
        "plugins",
        "env_ids",
        "interrupts",
    ),
    ("config",),
    ("goal", "world"),
    ("actuation",),
    ("sensors",),
    ("perception",),
    ("guidance",),
    ("resolve",),
    ("env",),
    ("tracker",),
    ("sim",),
    ("output",),
    ("eval",),
    ("gym", "analysis"),
    ("multiagent",),
    ("paper",),
    ("__init__",),
    ("cli",),
    ("__main__",),
)
"""pbtrack's layers, lowest first: a module imports from its own layer's packages (within
one package only) and from the layers below it, never from a layer above."""


def modules(root: Path = PACKAGE) -> dict[str, Path]:
    """Every module of the package by dotted name (a package by its own name)."""
    found = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def part_of(module: str) -> str:
    """The top-level part of ``pbtrack`` that a module belongs to (``pbtrack.env.episode``:
    ``env``; ``pbtrack`` itself: ``__init__``)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def layer_of(part: str) -> int:
    for index, layer in enumerate(LAYERS):
        if part in layer:
            return index
    raise KeyError(f"pbtrack.{part} is in no layer: add it to LAYERS")


class _Imports(ast.NodeVisitor):
    def __init__(self, module: str, is_package: bool, known: dict[str, Path]) -> None:
        self.module, self.is_package, self.known = module, is_package, known
        self.found: list[tuple[str, int]] = []

    def visit_If(self, node: ast.If) -> None:
        if "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.orelse:
                self.visit(child)
            return
        self.generic_visit(node)

    def _add(self, name: str, line: int) -> None:
        while name and name not in self.known:
            name = name.rpartition(".")[0]
        if name and name != self.module:
            self.found.append((name, line))

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            if alias.name.split(".")[0] == "pbtrack":
                self._add(alias.name, node.lineno)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.level:
            base = self.module.split(".")[: None if self.is_package else -1]
            base = base[: len(base) - node.level + 1]
            name = ".".join([*base, *([node.module] if node.module else [])])
        else:
            name = node.module or ""
        if name.split(".")[0] != "pbtrack":
            return
        for alias in node.names:
            full = f"{name}.{alias.name}"
            self._add(full if full in self.known else name, node.lineno)


def import_graph(root: Path = PACKAGE) -> dict[str, list[tuple[str, int]]]:
    """Each module's imports of pbtrack modules, with their line numbers."""
    known = modules(root)
    graph = {}
    for module, path in known.items():
        visitor = _Imports(module, path.name == "__init__.py", known)
        visitor.visit(ast.parse(path.read_text(encoding="utf-8"), str(path)))
        graph[module] = visitor.found
    return graph


def cycles(graph: dict[str, list[tuple[str, int]]]) -> list[list[str]]:
    """The import cycles: each strongly connected set of two or more modules (Tarjan's)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target, _ in graph.get(node, []):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def wrong_way(graph: dict[str, list[tuple[str, int]]]) -> list[str]:
    """Every import that goes up the layers, or across to another package of its layer."""
    problems = []
    for module, imports in sorted(graph.items()):
        here = part_of(module)
        for target, line in imports:
            there = part_of(target)
            if here == there:
                continue
            if layer_of(there) >= layer_of(here):
                problems.append(
                    f"{module}:{line} imports {target}, which is "
                    f"{'above it' if layer_of(there) > layer_of(here) else 'beside it'}"
                )
    return problems


def edges_between_parts(graph: dict[str, list[tuple[str, int]]]) -> dict[str, set[str]]:
    """Which parts import which (for the architecture drawing)."""
    edges: dict[str, set[str]] = defaultdict(set)
    for module, imports in graph.items():
        for target, _ in imports:
            if part_of(module) != part_of(target):
                edges[part_of(module)].add(part_of(target))
    return edges


def mermaid() -> str:
    """The layers as a Mermaid diagram (docs/architecture.md holds it; a test compares)."""
    lines = ["```mermaid", "flowchart TD"]
    for index in reversed(range(len(LAYERS))):
        names = " · ".join(LAYERS[index])
        lines.append(f'    L{index}["{names}"]')
    for index in reversed(range(1, len(LAYERS))):
        lines.append(f"    L{index} --> L{index - 1}")
    lines.append("```")
    return "\n".join(lines)


if __name__ == "__main__":  # python tests/structure/import_graph.py: the diagram, to paste
    print(mermaid())
