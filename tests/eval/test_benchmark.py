"""The benchmark suite, a user's row in place of its baselines, and the leaderboard."""

from __future__ import annotations

import csv
import json

import pytest
from conftest import run_cli

from pbtrack.cli import main
from pbtrack.errors import ScenarioError
from pbtrack.eval.leaderboard import entries, markdown
from pbtrack.eval.suite import ROW_FACTOR, load_suite

SPLITS = ["single", "distracted", "ambiguous", "occluded"]
BASELINES = ["default", "no_association", "threshold", "pure_pursuit"]
SEEDS = {"single": 20, "distracted": 20, "ambiguous": 40, "occluded": 20}
"""Seeds per split: the ambiguous split, where the rows lie closest, has twice as many."""


def test_the_benchmark_has_its_splits_and_baselines_on_varied_starts():
    suite = load_suite("benchmark")
    assert list(dict.fromkeys(e.block for e in suite.episodes)) == SPLITS
    rows = list(dict.fromkeys(e.cell[ROW_FACTOR] for e in suite.episodes))
    assert rows == BASELINES
    assert len(suite.episodes) == len(BASELINES) * sum(SEEDS.values())
    for split, seeds in SEEDS.items():
        ran = {e.seed for e in suite.episodes if e.block == split}
        assert ran == set(range(1000, 1000 + seeds))
    first = [e for e in suite.episodes if e.block == "single" and e.cell[ROW_FACTOR] == "default"]
    starts = {(e.overrides["goal.x"], e.overrides["goal.y"]) for e in first}
    assert len(starts) == 20  # each seed its own start
    assert all(e.overrides["camera.preset"] == "realistic" for e in suite.episodes)
    by_split = {e.block: e.overrides for e in suite.episodes}
    assert "world.decoys" in by_split["ambiguous"]
    assert by_split["ambiguous"]["world.decoys"]["around"] == "goal"
    assert "obstacle_field" in by_split["occluded"]


def test_a_users_row_replaces_the_baselines():
    suite = load_suite(
        "benchmark", row=("mine", {"perception.detector": "threshold", "guidance.law": "pn"})
    )
    assert {e.cell[ROW_FACTOR] for e in suite.episodes} == {"mine"}
    assert len(suite.episodes) == sum(SEEDS.values())
    assert all(e.overrides["perception.detector"] == "threshold" for e in suite.episodes)
    with pytest.raises(ScenarioError, match="no `tracker` factor"):
        load_suite("smoke", row=("mine", {"guidance.law": "pn"}))


def _record(split, row, captured, collisions=0, **metrics):
    return {
        "block": split,
        "cell": {ROW_FACTOR: row},
        "status": "ok",
        "metrics": {
            "captured": captured,
            "collisions": collisions,
            "capture_time": 10.0 if captured else None,
            "tracking_rate": 0.9,
            "wrong_target_fraction": 0.0,
            **metrics,
        },
    }


def test_success_is_a_capture_without_collision_with_wilsons_interval():
    records = [_record("a", "x", True) for _ in range(8)]
    records += [_record("a", "x", True, collisions=2), _record("a", "x", False)]
    records += [{**_record("a", "x", True), "status": "failed"}]  # not finished: left out
    (entry,) = entries(records)
    assert (entry.episodes, entry.successes) == (10, 8)
    assert entry.capture_rate == pytest.approx(0.9)
    assert entry.collision_rate == pytest.approx(0.1)
    # Wilson's 95 % interval for 8 of 10: [0.490, 0.943]
    assert (entry.ci_low, entry.ci_high) == pytest.approx((0.4902, 0.9433), abs=1e-3)
    assert "8/10 [49 %–94 %]" in markdown([entry])


def test_eval_scores_a_users_row_and_the_leaderboard_ranks_it(tmp_path):
    suite = tmp_path / "mini.yaml"
    suite.write_text(
        "seeds: 1\n"
        "set: {world.duration: 3.0, goal.x: 3.0, goal.y: 1.0, goal.motion.speed: 0.2}\n"
        "blocks:\n"
        "  - {name: near, base: chase_vision, factors: {tracker: {default: {}}}}\n"
        "  - {name: also, base: chase_vision, factors: {tracker: {default: {}}}}\n"
    )
    base = run_cli("eval", str(suite), "--workers", "1", "--out", str(tmp_path / "base"))
    assert base.returncode == 0, base.stderr
    mine = run_cli(
        "eval", str(suite), "--workers", "1", "--out", str(tmp_path / "mine"),
        "--detector", "threshold", "--law", "pure_pursuit", "--row", "plain",
    )  # fmt: skip
    assert mine.returncode == 0, mine.stderr
    records = [json.loads(line) for line in (tmp_path / "mine" / "results.jsonl").open()]
    assert {r["cell"][ROW_FACTOR] for r in records} == {"plain"}
    assert {r["overrides"]["guidance.law"] for r in records} == {"pure_pursuit"}
    board = run_cli(
        "leaderboard", str(tmp_path / "base"), str(tmp_path / "mine"), "--out", str(tmp_path)
    )
    assert board.returncode == 0, board.stderr
    table = list(csv.DictReader((tmp_path / "leaderboard.csv").open()))
    assert {(r["split"], r["row"]) for r in table} == {
        (s, r) for s in ("near", "also") for r in ("default", "plain")
    }
    assert (tmp_path / "leaderboard.png").stat().st_size > 0
    assert "| plain |" in (tmp_path / "leaderboard.md").read_text()


@pytest.mark.parametrize(
    ("args", "said"),
    [
        (["eval", "smoke", "--out", "x", "--row", "mine"], "--row"),
        (["eval", "smoke", "--out", "y", "--law", "pn"], "no `tracker` factor"),
        (["leaderboard", "."], "results.jsonl"),
    ],
)
def test_bad_row_options_are_one_line(tmp_path, monkeypatch, capsys, args, said):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and said in err
    assert list(tmp_path.iterdir()) == []
