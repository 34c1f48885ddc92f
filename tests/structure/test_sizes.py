"""Small enough to read: no function over 60 lines and no module over 500 in pbtrack/
(a function's lines run from its ``def``, decorators excluded, to its last line)."""

from __future__ import annotations

import ast

import import_graph as graph

MAX_FUNCTION_LINES = 60
MAX_MODULE_LINES = 500


def long_functions() -> list[str]:
    found = []
    for module, path in graph.modules().items():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES:
                    found.append(f"{module}:{node.lineno} {node.name}() has {lines} lines")
    return sorted(found)


def long_modules() -> list[str]:
    found = []
    for module, path in graph.modules().items():
        lines = len(path.read_text(encoding="utf-8").splitlines())
        if lines > MAX_MODULE_LINES:
            found.append(f"{module} has {lines} lines")
    return sorted(found)


def test_no_function_is_over_60_lines():
    assert long_functions() == []


def test_no_module_is_over_500_lines():
    assert long_modules() == []
