"""Suites expand into episodes by their factors and seeds, and a mistake is one clear line."""

import pytest

from pbtrack.cli import main
from pbtrack.errors import ScenarioError
from pbtrack.eval.episode import run_episode
from pbtrack.eval.suite import bundled_suites, load_suite


def test_bundled_suites_expand_into_their_cells_and_seeds():
    assert set(bundled_suites()) >= {"smoke", "standard", "paper"}
    smoke = load_suite("smoke")
    assert len(smoke.episodes) == 2 * 2 * 2  # perception × N × seeds
    ids = [e.id for e in smoke.episodes]
    assert len(set(ids)) == len(ids)
    first = smoke.episodes[0]
    assert first.cell == {"perception.mode": "oracle", "guidance.N": "2"}
    assert first.overrides["guidance.N"] == 2.0 and first.overrides["world.duration"] == 10.0
    assert [e.seed for e in smoke.episodes[:2]] == [0, 1]
    assert first.base == "chase_vision"  # a bundled name: the same on every cluster node
    # standard: 2 × 2 × 3 × 3 cells in the open and 2 × 2 among obstacles, 5 seeds each
    assert len(load_suite("standard").episodes) == (36 + 4) * 5
    # paper: every run of each experiment, from the scenarios' own variants
    paper = load_suite("paper")
    assert len(paper.episodes) == 26
    assert {e.cell["run"] for e in paper.episodes if e.block == "ex1"} >= {"N = 2", "N = 7"}


def test_random_samples_are_drawn_from_the_suite_seed(tmp_path):
    text = """\
seeds: 1
blocks:
  - name: sampled
    base: chase_random
    samples:
      count: 4
      seed: 11
      factors:
        guidance.N: {uniform: [2.0, 4.0]}
        goal.motion.speed: {choice: [0.3, 0.5]}
"""
    path = tmp_path / "s.yaml"
    path.write_text(text)
    first, again = load_suite(str(path)), load_suite(str(path))
    values = [e.overrides["guidance.N"] for e in first.episodes]
    assert len(values) == 4 and all(2.0 <= v <= 4.0 for v in values)
    assert len(set(values)) == 4
    assert [e.overrides for e in first.episodes] == [e.overrides for e in again.episodes]
    assert first.digest == again.digest
    assert {e.overrides["goal.motion.speed"] for e in first.episodes} <= {0.3, 0.5}


def test_per_seed_draws_make_the_seeds_of_a_cell_differ(tmp_path, world):
    path = tmp_path / "s.yaml"
    path.write_text(
        "seeds: 3\n"
        "set: {world.duration: 4.0, experiment: null}\n"
        "per_seed: {robot.yaw: {uniform: [-0.5, 0.5]}}\n"
        "blocks:\n"
        "  - name: line\n"
        "    base: paper/ex4_line\n"
        "    per_seed: {goal.x: {uniform: [12.0, 20.0]}}\n"
        "    factors: {guidance.N: [3.0]}\n"
    )
    first, again = load_suite(str(path)), load_suite(str(path))
    yaws = [e.overrides["robot.yaw"] for e in first.episodes]
    xs = [e.overrides["goal.x"] for e in first.episodes]
    assert all(-0.5 <= v <= 0.5 for v in yaws) and all(12.0 <= v <= 20.0 for v in xs)
    assert len(set(yaws)) == 3 and len(set(xs)) == 3
    assert [e.overrides for e in first.episodes] == [e.overrides for e in again.episodes]
    runs = [run_episode(e.spec())["metrics"]["min_range"] for e in first.episodes]
    assert len(set(runs)) == 3  # three different runs, not three copies


def test_a_per_seed_draw_that_breaks_the_scenario_is_named(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        "seeds: 2\n"
        "per_seed: {guidance.N: {uniform: [200.0, 300.0]}}\n"
        "blocks: [{name: a, base: chase_random}]\n"
    )
    with pytest.raises(ScenarioError, match=r"guidance\.N") as caught:
        load_suite(str(path))
    assert "seed=0" in str(caught.value)


BAD = {
    "unknown suite key": ("seeds: 1\nblokcs: []\n", ["blokcs", "unknown key"]),
    "seeds not a number": (
        "seeds: many\nblocks: [{name: a, base: chase_random}]\n",
        ["seeds", "integer"],
    ),
    "unknown base": ("blocks: [{name: a, base: chase_randm}]\n", ["blocks.0.base", "chase_random"]),
    "bad level value": (
        "blocks: [{name: a, base: chase_random, factors: {guidance.N: [3.0, 0.5]}}]\n",
        ["blocks.0", "guidance.N=0.5", "guidance.N", "≥ 1"],
    ),
    "unknown scenario key in a level": (
        "blocks: [{name: a, base: chase_random, factors: {guidance.NN: [3.0]}}]\n",
        ["blocks.0", "guidance.NN", "unknown key"],
    ),
    "no experiment": (
        "blocks: [{name: a, base: chase_random, factors: {run: experiment}}]\n",
        ["blocks.0.factors.run", "experiment.variants"],
    ),
    "distractors with no room": (
        "blocks: [{name: a, base: chase_random, factors: {crowd: {tight: "
        "{world.distractors: {count: 5, x: [5.0, 5.1], y: [5.0, 5.1]}}}}}]\n",
        ["blocks.0", "crowd=tight", "world.distractors", "could not place 5"],
    ),
    "same block twice": (
        "blocks: [{name: a, base: chase_random}, {name: a, base: zigzag}]\n",
        ["blocks", "differ"],
    ),
}


@pytest.mark.parametrize("case", BAD)
def test_a_bad_suite_is_one_line_naming_file_and_key(case, tmp_path):
    text, words = BAD[case]
    path = tmp_path / "suite.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as caught:
        load_suite(str(path))
    message = str(caught.value)
    assert message.startswith(str(path)), message
    for word in words:
        assert word in message, message


def test_the_cli_gives_exit_2_and_one_line_for_a_bad_suite(tmp_path, capsys):
    path = tmp_path / "suite.yaml"
    path.write_text(BAD["bad level value"][0])
    assert main(["eval", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "guidance.N" in lines[0] and "Traceback" not in err
    assert not (tmp_path / "out").exists()
    assert main(["eval", "smokey"]) == 2
    assert "smoke" in capsys.readouterr().err
