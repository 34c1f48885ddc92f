"""The layer contract (docs/architecture.md): pbtrack's imports flow one way, down the
layers, with no cycle, counting the imports made inside functions."""

from __future__ import annotations

import shutil

import import_graph as graph


def test_every_part_of_pbtrack_has_a_layer():
    parts = {graph.part_of(module) for module in graph.modules()}
    for part in parts:
        graph.layer_of(part)  # raises KeyError naming the part without one


def test_no_import_cycle_even_through_imports_inside_functions():
    assert graph.cycles(graph.import_graph()) == []


def test_imports_only_go_down_the_layers():
    assert graph.wrong_way(graph.import_graph()) == []


def test_the_contract_sees_a_wrong_way_import_and_a_cycle_made_inside_a_function(tmp_path):
    copy = tmp_path / "pbtrack"
    shutil.copytree(graph.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    kalman = copy / "perception" / "kalman.py"
    kalman.write_text(
        kalman.read_text(encoding="utf-8")
        + "\n\ndef _late():\n    from pbtrack.tracker import tracker\n\n    return tracker\n",
        encoding="utf-8",
    )
    built = graph.import_graph(copy)
    problems = graph.wrong_way(built)
    assert len(problems) == 1
    assert problems[0].startswith("pbtrack.perception.kalman:")
    assert "imports pbtrack.tracker.tracker, which is above it" in problems[0]
    cycle = next(c for c in graph.cycles(built) if "pbtrack.perception.kalman" in c)
    assert "pbtrack.tracker.tracker" in cycle


def test_relative_imports_are_followed(tmp_path):
    copy = tmp_path / "pbtrack"
    shutil.copytree(graph.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    (copy / "world" / "extra.py").write_text("from ..env import episode\n", encoding="utf-8")
    problems = graph.wrong_way(graph.import_graph(copy))
    assert problems == ["pbtrack.world.extra:1 imports pbtrack.env.episode, which is above it"]


def test_imports_only_a_type_checker_runs_are_not_counted(tmp_path):
    copy = tmp_path / "pbtrack"
    shutil.copytree(graph.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    (copy / "world" / "typed.py").write_text(
        "from typing import TYPE_CHECKING\n\nif TYPE_CHECKING:\n"
        "    from pbtrack.env.episode import Episode\n",
        encoding="utf-8",
    )
    assert graph.wrong_way(graph.import_graph(copy)) == []


def test_the_architecture_page_draws_the_layers_the_contract_holds():
    page = (graph.PACKAGE.parent / "docs" / "architecture.md").read_text(encoding="utf-8")
    assert graph.mermaid() in page, (
        "docs/architecture.md's layer diagram is stale: paste `python tests/structure/"
        "import_graph.py` into it"
    )
