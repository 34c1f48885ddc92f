"""`pbtrack paper` reproduces the paper's obstacle-free experiments (Ex. 1, 2, 4, 5)."""

import json
import math

import pytest

from pbtrack.paper import run_paper

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    rows = run_paper(out)
    return out, {(row.experiment.split("/")[-1], row.label): row for row in rows}


EX1 = {"N = 2": 0.0, "N = 3": 0.0, "N = 4": 0.0, "N = 5.5": 80.0, "N = 6": 72.0, "N = 7": 60.0}


@pytest.mark.parametrize(("label", "final_deg"), EX1.items())
def test_ex1_final_los(paper, label, final_deg):
    row = paper[1][("ex1_stationary", label)]
    assert row.captured
    # the paper's values: 0 turning left, 2π/(N − 1) turning right
    assert final_deg == pytest.approx(
        0.0 if row.nav_constant <= 4 else 360 / (row.nav_constant - 1)
    )
    assert math.degrees(row.final_los) == pytest.approx(final_deg, abs=1.0)


EX2 = ["c = π/3", "c = π/4", "c = π/5", "c = 5π/6", "c = 3π/4", "c = 2π/3"]


@pytest.mark.parametrize("label", EX2)
def test_ex2_ends_at_its_stable_equilibrium(paper, label):
    row = paper[1][("ex2_stationary_c", label)]
    assert row.captured
    phi = 2.0 * row.final_los + row.c  # K σ + c with K = 2
    nearest_even = 2 * math.pi * round(phi / (2 * math.pi))
    assert math.degrees(phi - nearest_even) / 2.0 == pytest.approx(0.0, abs=1.0)  # in σ, degrees
    assert math.degrees(row.final_los - row.predicted_final_los) == pytest.approx(0.0, abs=1.0)


@pytest.mark.parametrize("label", list(EX1) + EX2)
def test_stationary_paths_follow_the_closed_form(paper, label):
    experiment = "ex1_stationary" if label in EX1 else "ex2_stationary_c"
    row = paper[1][(experiment, label)]
    assert row.closed_form_deviation < 0.005  # within 0.5 % of r0 of (31)


def test_left_and_right_turns_are_those_of_the_paper(paper):
    # Ex. 1: N = 2, 3, 4 reach the goal turning left, 5.5, 6, 7 turning right; Ex. 2 likewise
    # for c = π/3, π/4, π/5 (left detours) and 5π/6, 3π/4, 2π/3 (right).
    rows = paper[1]
    for label in ("N = 2", "N = 3", "N = 4"):
        assert rows[("ex1_stationary", label)].final_los < math.radians(45)
    for label in ("N = 5.5", "N = 6", "N = 7"):
        assert rows[("ex1_stationary", label)].final_los > math.radians(45)
    for label in EX2[:3]:
        assert rows[("ex2_stationary_c", label)].final_los < math.radians(45)
    for label in EX2[3:]:
        assert rows[("ex2_stationary_c", label)].final_los > math.radians(45)


def test_moving_goals_of_ex4_and_ex5_are_caught(paper):
    rows = [row for key, row in paper[1].items() if key[0] in ("ex4_line", "ex5_circle")]
    assert len(rows) == 8
    assert all(row.captured for row in rows), [r.label for r in rows if not r.captured]


def test_paper_writes_its_report_and_figures(paper):
    out, rows = paper
    for name in (
        "ex1_stationary",
        "ex2_stationary_c",
        "ex3_obstacle_los",
        "ex4_line",
        "ex5_circle",
        "ex6_obstacle_moving",
    ):
        assert (out / f"{name}.png").stat().st_size > 10_000
    report = (out / "paper.md").read_text()
    assert report.count("| N = 3 |") >= 2 and "c = 5π/6" in report
    data = json.loads((out / "paper.json").read_text())
    assert len(data["runs"]) == len(rows) == 26
    assert (out / "ex1_stationary" / "N_5.5" / "trajectory.csv").is_file()


def test_a_run_caught_before_its_los_converges_ends_where_31_reaches_the_radius(paper):
    """Ex. 3's run A (N = 1.38, K = 0.38) ends 9.5° from its equilibrium: not an error, for
    (31) puts the LOS there at the 0.5 m capture radius; the report says so beside it."""
    out, rows = paper
    (row,) = [r for key, r in rows.items() if key[0] == "ex3_obstacle_los" and r.nav_constant < 2]
    assert math.degrees(row.final_los_error) == pytest.approx(9.5, abs=0.2)
    assert math.degrees(row.final_los - row.los_at_capture) == pytest.approx(0.0, abs=0.2)
    for key in (("ex1_stationary", "N = 2"), ("ex1_stationary", "N = 3")):
        done = rows[key]
        assert math.degrees(done.final_los - done.los_at_capture) == pytest.approx(0.0, abs=0.01)
    assert "(31) at the capture radius [°]" in (out / "paper.md").read_text()
