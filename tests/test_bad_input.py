"""A user's mistake gets exit status 2 and one line naming the file, the key and the problem."""

import io
from contextlib import redirect_stderr, redirect_stdout

import pytest
from conftest import run_cli

from pbtrack.cli import main

GOOD = """\
robot: {x: 0.0, y: 0.0, yaw: aligned}
goal: {x: 5.0, y: 5.0, motion: {type: stationary}}
guidance: {N: 3.0, c: 0.0}
"""

# (file text or None for no file, extra CLI args, words the message must contain)
CASES = {
    "unknown key": (
        GOOD + "world: {durration: 10.0}\n",
        [],
        ["world.durration", "unknown key", "duration"],
    ),
    "misspelt section": (
        GOOD + "guidence: {N: 3.0}\n",
        [],
        ["guidence", "unknown key", "guidance"],
    ),
    "wrong type": (GOOD.replace("N: 3.0", "N: three"), [], ["guidance.N", "number"]),
    "a grey goal under vision": (
        GOOD.replace("y: 5.0,", "y: 5.0, color: [0.5, 0.5, 0.5],") + "perception: {mode: vision}\n",
        [],
        ["goal.color", "hsv_blob cannot see", "saturation 0"],
    ),
    "a weaving goal faster at its peak than the tracker expects": (
        GOOD.replace(
            "{type: stationary}",
            "{type: sinusoid, heading: 0.0, speed: 1.9, amplitude: 3.0, period: 4.0}",
        )
        + "perception: {mode: vision}\n",
        [],
        ["perception.goal_max_speed", "up to 5.08 m/s"],
    ),
    "an hsv_blob threshold that is not a number": (
        GOOD + "perception: {mode: vision, detector_options: {min_saturation: lots}}\n",
        [],
        ["perception.detector_options.min_saturation", "integer from 0 to 255"],
    ),
    "a goal faster than the tracker expects": (
        GOOD.replace("{type: stationary}", "{type: line, heading: 0.0, speed: 3.0}")
        + "perception: {mode: vision}\n",
        [],
        ["perception.goal_max_speed", "3 m/s"],
    ),
    "quoted number": (GOOD.replace("x: 5.0", "x: '5.0'"), [], ["goal.x", "number"]),
    "N below one": (GOOD.replace("N: 3.0", "N: 0.5"), [], ["guidance.N", "≥ 1"]),
    "negative speed": (GOOD, ["--set", "robot.speed=-1"], ["robot.speed", "> 0", "command line"]),
    "bad motion type": (
        GOOD.replace("type: stationary", "type: teleport"),
        [],
        ["goal.motion", "teleport"],
    ),
    "motion key missing": (
        GOOD.replace("{type: stationary}", "{type: line, heading: 0.0}"),
        [],
        ["goal.motion.speed", "missing"],
    ),
    "rates do not divide": (
        GOOD + "world: {physics_hz: 240, control_hz: 70}\n",
        [],
        ["world.control_hz", "divide"],
    ),
    "bad angle": (GOOD.replace("c: 0.0", "c: pie/3"), [], ["guidance.c", "angle"]),
    "colour out of range": (
        GOOD.replace("motion:", "color: [1.5, 0, 0], motion:"),
        [],
        ["goal.color.0", "≤ 1"],
    ),
    "missing file": (None, [], ["no such file"]),
    "not yaml": ("robot: {x: [1, 2\nguidance: ]\n", [], ["not valid YAML", "line"]),
    "empty file": ("", [], ["empty"]),
    "not a mapping": ("- just\n- a list\n", [], ["mapping"]),
    "unknown --set key": (GOOD, ["--set", "guidance.NN=4"], ["guidance.NN", "unknown key"]),
    "--set without =": (GOOD, ["--set", "guidance.N"], ["--set", "KEY=VALUE"]),
    "--set into a value": (GOOD, ["--set", "guidance.N.x=1"], ["guidance.N", "not a section"]),
    "--set bad value type": (GOOD, ["--set", "world.duration=long"], ["world.duration", "number"]),
    "unknown bundled name": (
        "BUNDLED:paper/ex1_stationry",
        [],
        ["paper/ex1_stationry", "did you mean"],
    ),
    "speed above its limit": (
        GOOD,
        ["--set", "robot.speed=1.5"],
        ["robot.max_speed", "cruise speed"],
    ),
    "camera rate does not divide": (
        GOOD,
        ["--set", "camera.rate_hz=7"],
        ["camera.rate_hz", "divide"],
    ),
    "video without vision": (GOOD, ["--video"], ["perception.mode", "vision"]),
    "unknown actuation": (
        GOOD,
        ["--set", "robot.actuation=teleport"],
        ["robot.actuation", "teleport"],
    ),
    "negative seed": (GOOD, ["--seed", "-3"], ["seed", "≥ 0"]),
    "misspelt odometry noise key": (
        GOOD.replace("yaw: aligned}", "yaw: aligned, odometry_noise: {sped: 0.02}}"),
        [],
        ["robot.odometry_noise.sped", "unknown key", "speed"],
    ),
    "negative odometry noise": (
        GOOD,
        ["--set", "robot.odometry_noise.speed=-0.1"],
        ["robot.odometry_noise.speed", "≥ 0"],
    ),
    "odometry bias out of bounds": (
        GOOD,
        ["--set", "robot.odometry_noise.yaw_rate_bias=5"],
        ["robot.odometry_noise.yaw_rate_bias", "≤ 1"],
    ),
    "exposure longer than a frame": (
        GOOD,
        ["--set", "camera.exposure=0.05", "--set", "camera.rate_hz=30"],
        ["camera.exposure", "longer than a frame"],
    ),
    "odometry noise not a section": (
        GOOD,
        ["--set", "robot.odometry_noise=0.02"],
        ["robot.odometry_noise", "dictionary"],
    ),
    "light toward nowhere": (
        GOOD + "world: {lighting: {direction: [0, 0, 0]}}\n",
        [],
        ["world.lighting.direction", "zero"],
    ),
    "ambient light above one": (
        GOOD,
        ["--set", "world.lighting.ambient=1.5"],
        ["world.lighting.ambient", "≤ 1"],
    ),
    "unknown lighting key": (
        GOOD + "world: {lighting: {intensity: 2.0}}\n",
        [],
        ["world.lighting.intensity", "unknown key"],
    ),
    "unknown ground texture": (
        GOOD + "world: {ground: {texture: stripes}}\n",
        [],
        ["world.ground.texture", "stripes", "checker"],
    ),
    "ground tiles too small": (
        GOOD,
        ["--set", "world.ground.scale=0.0"],
        ["world.ground.scale", "≥ 0.05"],
    ),
    "unknown appearance": (
        GOOD,
        ["--set", "world.appearance=random"],
        ["world.appearance", "randomize"],
    ),
    "distractor range reversed": (
        GOOD + "world: {distractors: {count: 2, x: [5.0, 1.0], y: [0.0, 4.0]}}\n",
        [],
        ["world.distractors.x", "min ≤ max"],
    ),
    "distractor colour neither goal nor RGB": (
        GOOD + "world: {distractors: {count: 2, x: [1.0, 5.0], y: [0.0, 4.0], color: blue}}\n",
        [],
        ["world.distractors.color", "'goal'", "RGB", "blue"],
    ),
    "distractors without an area": (
        GOOD + "world: {distractors: {count: 2}}\n",
        [],
        ["world.distractors.x", "missing"],
    ),
    "distractors that cannot be placed": (
        GOOD + "world: {distractors: {count: 30, x: [1.0, 2.0], y: [1.0, 2.0]}}\n",
        [],
        ["world.distractors", "could not place 30", "seed 0"],
    ),
    "window render without the detection window": (
        GOOD + "perception: {detection_window: false}\n",
        [],
        ["camera.render_window", "perception.detection_window"],
    ),
}


def _run(argv, in_process):
    """``pbtrack ARGV``: in this process through ``pbtrack.cli.main`` (quick), or as its own
    process as a user would run it; (exit status, stdout, stderr)."""
    if not in_process:
        done = run_cli(*argv)
        return done.returncode, done.stdout, done.stderr
    err, out = io.StringIO(), io.StringIO()
    with redirect_stderr(err), redirect_stdout(out):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's own usage errors
            code = exc.code
    return code, out.getvalue(), err.getvalue()


IN_A_PROCESS = ("unknown key", "negative speed", "wrong type")
"""Cases also run as a process of their own: the exit status a shell sees."""


@pytest.mark.parametrize(
    ("case", "in_process"),
    [(case, True) for case in CASES] + [(case, False) for case in IN_A_PROCESS],
    ids=[*CASES, *(f"{case} (process)" for case in IN_A_PROCESS)],
)
def test_bad_input_exits_2_with_one_line(case, in_process, tmp_path, monkeypatch):
    text, extra, words = CASES[case]
    if text is not None and text.startswith("BUNDLED:"):
        target = text.removeprefix("BUNDLED:")
    else:
        path = tmp_path / "scenario.yaml"
        if text is not None:
            path.write_text(text)
        target = str(path)
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = _run(["run", target, "--out", str(tmp_path / "out"), *extra], in_process)
    assert code == 2, (stdout, stderr)
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert "Traceback" not in stderr
    message = lines[0]
    assert target in message or "--set" in message, message
    for word in words:
        assert word in message, message
    assert not (tmp_path / "out").exists()  # nothing half-done is left behind
