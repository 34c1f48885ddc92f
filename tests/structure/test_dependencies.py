"""``[dev]`` declares every package the tests import (with pbtrack's own dependencies): a
fresh ``pip install -e '.[dev]'`` runs the whole suite."""

from __future__ import annotations

import ast
import importlib.metadata
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _imported_top_levels() -> set[str]:
    names = set()
    for path in (ROOT / "tests").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.Import):
                names |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                names.add(node.module.split(".")[0])
    return names


def _declared() -> set[str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    requirements = project["dependencies"] + project["optional-dependencies"]["dev"]
    return {_normal(re.match(r"[A-Za-z0-9_.-]+", r).group(0)) for r in requirements}


def _normal(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def test_every_package_the_tests_import_is_declared():
    local = {path.stem for path in (ROOT / "tests").rglob("*.py")} | {"tests", "pbtrack"}
    distributions = importlib.metadata.packages_distributions()
    missing = {}
    for name in sorted(_imported_top_levels() - local - set(sys.stdlib_module_names)):
        owners = {_normal(d) for d in distributions.get(name, [])}
        if not owners & _declared():
            missing[name] = sorted(owners) or ["(not installed)"]
    assert missing == {}, f"imported by the tests, not declared in [dev]: {missing}"
