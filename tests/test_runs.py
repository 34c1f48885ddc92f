"""Single runs through the CLI and the library: outputs, determinism, regulation, (33)."""

import csv
import json
import math

import pytest
import yaml
from conftest import run_cli

from pbtrack.analysis import distance_to_path
from pbtrack.guidance.closed_form import solve_through_point
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

REQUIRED_COLUMNS = [
    "t",
    "mode",
    "robot_x",
    "robot_y",
    "robot_yaw",
    "goal_x",
    "goal_y",
    "range_true",
    "los_true",
    "los_est",
    "los_rate_est",
    "N",
    "c",
    "detected",
    "min_clearance",
]
REQUIRED_METRICS = [
    "captured",
    "capture_time",
    "min_range",
    "path_length",
    "collisions",
    "min_clearance",
    "los_rmse_in_view_deg",
    "detection_rate",
    "final_los",
    "wall_time_s",
    "realtime_factor",
]


def test_run_writes_the_contracted_outputs(tmp_path):
    out = tmp_path / "run"
    done = run_cli("run", "paper/ex1_stationary", "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert "caught the goal" in done.stdout
    assert {p.name for p in out.iterdir()} == {
        "scenario.yaml",
        "trajectory.csv",
        "metrics.json",
        "path.png",
    }
    with (out / "trajectory.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert set(REQUIRED_COLUMNS) <= set(rows[0])
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(REQUIRED_METRICS) <= set(metrics)
    assert metrics["captured"] is True
    # the run's last row is the capture: range within the capture radius, at capture_time
    assert float(rows[-1]["range_true"]) <= 0.1
    assert float(rows[-1]["t"]) == pytest.approx(metrics["capture_time"])
    # path length is the sum of the steps, and at 1 m/s it equals the elapsed time
    assert metrics["path_length"] == pytest.approx(metrics["capture_time"], rel=1e-3)
    resolved = yaml.safe_load((out / "scenario.yaml").read_text())
    assert resolved["guidance"]["N"] == 3.0 and resolved["world"]["physics_hz"] == 240


def test_same_seed_gives_identical_trajectory_bytes(tmp_path):
    outputs = []
    for i, seed in enumerate((11, 11, 12)):
        out = tmp_path / f"run{i}"
        done = run_cli("run", "chase_random", "--seed", str(seed), "--out", str(out))
        assert done.returncode == 0, done.stderr
        outputs.append((out / "trajectory.csv").read_bytes())
    assert outputs[0] == outputs[1]
    assert outputs[0] != outputs[2]  # the seed does steer the goal


def test_set_overrides_reach_the_run(tmp_path):
    out = tmp_path / "run"
    done = run_cli(
        "run",
        "paper/ex1_stationary",
        "--out",
        str(out),
        "--set",
        "guidance.N=6",
        "--set",
        "world.duration=90",
    )
    assert done.returncode == 0, done.stderr
    resolved = yaml.safe_load((out / "scenario.yaml").read_text())
    assert resolved["guidance"]["N"] == 6 and resolved["world"]["duration"] == 90
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["final_los_deg"] == pytest.approx(72.0, abs=1.0)


def test_scenarios_command_lists_every_bundled_scenario():
    done = run_cli("scenarios")
    assert done.returncode == 0
    names = [line.split()[0] for line in done.stdout.splitlines()]
    assert "paper/ex1_stationary" in names and "chase_random" in names


def test_heading_regulation_reaches_the_wanted_c_before_pn(world):
    scenario = load_scenario("regulate_stationary")
    result = run_scenario(scenario, world)
    modes = list(result.trajectory["mode"])
    switch = modes.index("navigate")
    assert (
        switch > 10 and set(modes[:switch]) == {"regulate"} and set(modes[switch:]) == {"navigate"}
    )
    assert all(v == 0.0 for v in result.trajectory["speed_cmd"][:switch])  # turned in place
    tolerance = scenario.guidance.regulation_tolerance
    assert result.metrics["c_at_pn_start"] == pytest.approx(math.pi / 4, abs=tolerance)
    # and the run then ends where (28) says for c = π/4: σ = −π/8
    assert result.metrics["final_los_deg"] == pytest.approx(-22.5, abs=1.0)


@pytest.mark.parametrize(
    ("point", "c"), [((5.9, 15.0), 0.0), ((14.0, 8.0), 0.0), ((0.0, 12.0), "pi/4")]
)
def test_through_point_solver_n_passes_through_its_point(world, point, c):
    scenario = load_scenario("paper/ex1_stationary", {"guidance.c": c})
    goal = (scenario.goal.x, scenario.goal.y)
    r0 = math.hypot(goal[0] - scenario.robot.x, goal[1] - scenario.robot.y)
    los0 = math.atan2(goal[1] - scenario.robot.y, goal[0] - scenario.robot.x)
    range_a = math.hypot(goal[0] - point[0], goal[1] - point[1])
    los_a = math.atan2(goal[1] - point[1], goal[0] - point[0])
    roots = solve_through_point(r0, los0, range_a, los_a, scenario.guidance.c)  # (33)
    assert roots, "no N passes through the point"
    for n in roots:
        result = run_scenario(
            load_scenario("paper/ex1_stationary", {"guidance.c": c, "guidance.N": n}), world
        )
        assert distance_to_path(result.trajectory, *point) < 0.05
        assert result.metrics["captured"]
