"""Hostile input and injected faults, each run in-process through ``pbtrack.cli.main``.

A user's mistake gets exit status 2 and one line on stderr; a failure of the environment
(disk full, permission denied) one line and exit 1; never a traceback, nothing half-written
and nothing that was there before changed. ``python tests/test_hostile.py`` prints the
table's counts by class and expected exit status, and which cases are not handled.
"""

from __future__ import annotations

import errno
import io
import json
import os
import sys
from collections import Counter
from collections.abc import Callable
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from pbtrack.cli import main

GOOD = """\
robot: {x: 0.0, y: 0.0, yaw: aligned}
goal: {x: 5.0, y: 5.0, motion: {type: stationary}}
guidance: {N: 3.0, c: 0.0}
"""
"""A valid scenario that runs in a moment (kinematic, oracle)."""

SHORT = ["--set", "world.duration=0.5"]
"""Makes a run of GOOD end at once, for the cases that must get as far as writing."""

SUITE = """\
seeds: 2
blocks:
  - name: b
    base: paper/ex1_stationary
    factors:
      guidance.N: [2.0, 3.0]
"""


@dataclass(frozen=True)
class Case:
    id: str
    kind: str  # the class of hostile input, for the counts table
    argv: list[str]  # "s.yaml" is the scenario file, "suite.yaml" the suite file
    code: int  # the exit status expected
    words: tuple[str, ...] = ()  # the message holds each
    files: dict[str, str | bytes] = field(default_factory=dict)
    fault: Callable[[pytest.MonkeyPatch, Path], None] | None = None


def scenario(id, kind, text, argv=("validate", "s.yaml"), words=(), code=2, **kw):
    return Case(id, kind, list(argv), code, tuple(words), {"s.yaml": text}, **kw)


def override(id, kind, sets, words=(), code=2, base=GOOD):
    argv = ["validate", "s.yaml"] + [a for s in sets for a in ("--set", s)]
    return Case(id, kind, argv, code, tuple(words), {"s.yaml": base})


def suite(id, text, argv=("validate", "suite.yaml"), words=(), code=2):
    return Case(id, "suite", list(argv), code, tuple(words), {"suite.yaml": text})


def with_(section: str) -> str:
    return GOOD + section + "\n"


CIRCLE = GOOD.replace("{type: stationary}", "{type: circle, center: [1.0, 1.0], speed: 0.5}")
VARIANTS = "experiment:\n  title: t\n  variants:\n"
BOMB = "".join(
    f"{c}: &{c} [{', '.join([f'*{p}'] * 9)}]\n" for p, c in zip("abcdefg", "bcdefgh", strict=True)
)

CASES: list[Case] = [
    # YAML: syntax, structure, bounds
    scenario("empty file", "yaml", "", words=["empty"]),
    scenario("only a comment", "yaml", "# nothing\n", words=["empty"]),
    scenario("a list, not a mapping", "yaml", "- a\n- b\n", words=["mapping"]),
    scenario("a bare string", "yaml", "hello\n", words=["mapping"]),
    scenario("unclosed bracket", "yaml", "robot: {x: [1, 2\n", words=["not valid YAML", "line"]),
    scenario("tab indentation", "yaml", "robot:\n\tx: 1\n", words=["not valid YAML"]),
    scenario("repeated section", "yaml", GOOD + "robot: {x: 1.0}\n", words=["repeated", "line"]),
    scenario(
        "repeated key", "yaml", "world: {duration: 1.0, duration: 2.0}\n", words=["'duration'"]
    ),
    scenario("nested 5000 deep", "yaml", "a: " + "[" * 5000 + "]" * 5000, words=["nested"]),
    scenario(
        "nested mappings deep",
        "yaml",
        "a:\n" + "".join(" " * i + f"k{i}:\n" for i in range(1, 200)),
        words=["nested"],
    ),
    scenario("self-referencing alias", "yaml", "a: &x [1, *x]\n", words=["alias"]),
    scenario(
        "billion laughs", "yaml", "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + BOMB, words=["expands"]
    ),
    scenario(
        "alias bomb in a variant",
        "yaml",
        GOOD
        + "a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
        + "".join(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]\n" for i in range(1, 8))
        + VARIANTS
        + "    - {label: boom, set: {guidance.law_options: *a7}}\n",
        words=["expands"],
    ),
    scenario("undefined alias", "yaml", "a: *nothing\n", words=["not valid YAML"]),
    scenario(
        "python object tag", "yaml", "a: !!python/object:os.system ls\n", words=["not valid YAML"]
    ),
    scenario("impossible date", "yaml", "description: 2024-13-40\n", words=["not valid YAML"]),
    scenario("numeric key", "yaml", "1: 2\n", words=["not text"]),
    scenario("boolean key (on:)", "yaml", "on: 1\n", words=["not text"]),
    scenario("list as a key", "yaml", "? [1, 2]\n: 3\n", words=["not text"]),
    scenario("two documents", "yaml", GOOD + "---\n" + GOOD, words=["not valid YAML"]),
    scenario("binary file", "yaml", bytes(range(256)) * 4, words=["UTF-8"]),
    scenario("NUL bytes", "yaml", "robot: {x: 1}\x00\n", words=["not valid YAML"]),
    scenario("huge file", "yaml", "# " + "x" * 4_100_000 + "\n", words=["longer"]),
    scenario(
        "unicode section name", "yaml", GOOD + "rob\u00f6t: {x: 1.0}\n", words=["unknown key"]
    ),
    # types
    scenario(
        "quoted number", "types", GOOD.replace("x: 5.0", "x: '5.0'"), words=["goal.x", "number"]
    ),
    scenario(
        "boolean for a number",
        "types",
        with_("world: {duration: yes}"),
        words=["world.duration", "number"],
    ),
    scenario(
        "null for a number", "types", with_("world: {duration: null}"), words=["world.duration"]
    ),
    scenario(
        "number for a bool",
        "types",
        with_("perception: {detection_window: 1}"),
        words=["perception.detection_window"],
    ),
    scenario("string for a section", "types", with_("world: fast"), words=["world"]),
    scenario("list for a section", "types", with_("world: [1, 2]"), words=["world"]),
    scenario("float for an int", "types", with_("camera: {width: 320.5}"), words=["camera.width"]),
    scenario(
        "huge int for a float",
        "types",
        with_("world: {duration: " + "9" * 400 + "}"),
        words=["world.duration"],
    ),
    scenario(
        "colour of two",
        "types",
        GOOD.replace("motion:", "color: [1.0, 0.0], motion:"),
        words=["goal.color"],
    ),
    scenario(
        "colour of four",
        "types",
        GOOD.replace("motion:", "color: [1, 0, 0, 1], motion:"),
        words=["goal.color"],
    ),
    scenario(
        "point of three",
        "types",
        GOOD.replace("{type: stationary}", "{type: circle, center: [1, 1, 1], speed: 0.5}"),
        words=["goal.motion.center"],
    ),
    scenario(
        "unknown key",
        "types",
        with_("world: {durration: 1.0}"),
        words=["world.durration", "did you mean"],
    ),
    scenario(
        "unknown section", "types", with_("guidence: {N: 3.0}"), words=["guidence", "guidance"]
    ),
    scenario(
        "unknown motion type",
        "types",
        GOOD.replace("type: stationary", "type: teleport"),
        words=["teleport"],
    ),
    scenario(
        "motion without a type",
        "types",
        GOOD.replace("{type: stationary}", "{speed: 1.0}"),
        words=["type"],
    ),
    scenario(
        "abbreviated key",
        "types",
        GOOD.replace(
            "{type: stationary}", "{type: sinusoid, heading: 0, speed: 0.5, amp: 1, period: 5}"
        ),
        words=["goal.motion.amp", "amplitude"],
    ),
    scenario(
        "unknown law",
        "types",
        with_("").replace("N: 3.0", "law: magic, N: 3.0"),
        words=["guidance.law"],
    ),
    # bounds: not finite, not physical
    scenario(
        "NaN duration",
        "bounds",
        with_("world: {duration: .nan}"),
        words=["world.duration", "finite"],
    ),
    scenario(
        "infinite duration", "bounds", with_("world: {duration: .inf}"), words=["world.duration"]
    ),
    scenario(
        "duration 1e308", "bounds", with_("world: {duration: 1.0e+308}"), words=["world.duration"]
    ),
    scenario(
        "duration of a year",
        "bounds",
        with_("world: {duration: 31536000.0}"),
        words=["world.duration", "86400"],
    ),
    scenario(
        "too many ticks",
        "bounds",
        with_("world: {duration: 86400.0, control_hz: 1000, physics_hz: 1000}"),
        words=["world.duration", "ticks"],
    ),
    scenario(
        "zero duration", "bounds", with_("world: {duration: 0.0}"), words=["world.duration", "> 0"]
    ),
    scenario(
        "infinite LOS noise",
        "bounds",
        with_("perception: {los_noise: .inf}"),
        words=["perception.los_noise"],
    ),
    scenario(
        "NaN LOS noise",
        "bounds",
        with_("perception: {los_noise: .nan}"),
        words=["perception.los_noise"],
    ),
    scenario(
        "infinite accel noise",
        "bounds",
        with_("perception: {los_accel_noise: .inf}"),
        words=["perception.los_accel_noise"],
    ),
    scenario(
        "NaN colour",
        "bounds",
        GOOD.replace("motion:", "color: [.nan, 0, 0], motion:"),
        words=["goal.color.0"],
    ),
    scenario(
        "robot at 1e300 m/s",
        "bounds",
        GOOD.replace(
            "yaw: aligned", "yaw: aligned, actuation: dynamic, speed: 1.0e+300, max_speed: 1.0e+300"
        ),
        words=["robot.speed", "20"],
    ),
    scenario(
        "robot accel 1e300",
        "bounds",
        GOOD.replace("yaw: aligned", "yaw: aligned, max_accel: 1.0e+300"),
        words=["robot.max_accel"],
    ),
    scenario(
        "goal at 1e300 m/s",
        "bounds",
        GOOD.replace("{type: stationary}", "{type: line, heading: 0, speed: 1.0e+300}"),
        words=["goal.motion.speed"],
    ),
    scenario("goal far away", "bounds", GOOD.replace("x: 5.0", "x: 1.0e+12"), words=["goal.x"]),
    scenario(
        "negative camera rate", "bounds", with_("camera: {rate_hz: -15}"), words=["camera.rate_hz"]
    ),
    scenario("zero lidar rate", "bounds", with_("lidar: {rate_hz: 0}"), words=["lidar.rate_hz"]),
    scenario("huge image", "bounds", with_("camera: {width: 100000}"), words=["camera.width"]),
    scenario("negative seed", "bounds", with_("seed: -1"), words=["seed"]),
    scenario("seed 2**63", "bounds", with_(f"seed: {2**63}"), words=["seed"]),
    scenario(
        "mean segment 1e-9",
        "bounds",
        GOOD.replace("{type: stationary}", "{type: random, speed: 0.5, mean_segment: 1.0e-9}"),
        words=["goal.motion.mean_segment"],
    ),
    scenario(
        "angle pi/0", "bounds", GOOD.replace("c: 0.0", "c: pi/0"), words=["guidance.c", "zero"]
    ),
    scenario(
        "angle pie/3", "bounds", GOOD.replace("c: 0.0", "c: pie/3"), words=["guidance.c", "angle"]
    ),
    scenario(
        "angle 1e999deg", "bounds", GOOD.replace("c: 0.0", "c: 1e999deg"), words=["guidance.c"]
    ),
    scenario("angle '.*pi'", "bounds", GOOD.replace("c: 0.0", "c: '.*pi'"), words=["guidance.c"]),
    scenario(
        "N below one", "bounds", GOOD.replace("N: 3.0", "N: 0.5"), words=["guidance.N", "≥ 1"]
    ),
    scenario(
        "too many obstacles",
        "bounds",
        with_(
            "obstacles: [" + ", ".join(["{type: cylinder, x: 9, y: 9, radius: 0.1}"] * 1001) + "]"
        ),
        words=["obstacles"],
    ),
    # cross-section checks
    scenario(
        "circle centred on the start",
        "cross",
        GOOD.replace("{type: stationary}", "{type: circle, center: [5.0, 5.0], speed: 0.5}"),
        words=["goal.motion.center", "radius"],
    ),
    scenario(
        "zero-length waypoint loop",
        "cross",
        GOOD.replace(
            "{type: stationary}", "{type: waypoints, points: [[5.0, 5.0]], speed: 0.5, loop: true}"
        ),
        words=["goal.motion.points.0"],
    ),
    scenario(
        "repeated waypoints",
        "cross",
        GOOD.replace(
            "{type: stationary}", "{type: waypoints, points: [[6, 6], [6, 6]], speed: 0.5}"
        ),
        words=["goal.motion.points.1", "repeats"],
    ),
    scenario(
        "loop closing on itself",
        "cross",
        GOOD.replace(
            "{type: stationary}",
            "{type: waypoints, points: [[6, 6], [5, 5]], speed: 0.5, loop: true}",
        ),
        words=["goal.motion.loop"],
    ),
    scenario(
        "through point beyond the start",
        "cross",
        GOOD.replace("c: 0.0", "c: 0.0, through_point: [-5.0, -5.0]"),
        words=["guidance.through_point", "nearer"],
    ),
    scenario(
        "unreachable through point",
        "cross",
        GOOD.replace("c: 0.0", "c: 0.0, through_point: [1.0, 1.0]"),
        words=["guidance.through_point", "(33)"],
    ),
    scenario(
        "min_area beyond the image",
        "cross",
        with_("perception: {min_area: 80000}"),
        words=["perception.min_area"],
    ),
    scenario(
        "near beyond far",
        "cross",
        with_("camera: {near: 10.0, far: 5.0}"),
        words=["camera.near", "far"],
    ),
    scenario(
        "near equal to far", "cross", with_("camera: {near: 5.0, far: 5.0}"), words=["camera.near"]
    ),
    scenario(
        "reversed field range",
        "cross",
        with_("obstacle_field: {count: 3, x: [10, 0], y: [0, 10]}"),
        words=["obstacle_field.x", "min ≤ max"],
    ),
    scenario(
        "min_size above max_size",
        "cross",
        with_("obstacle_field: {count: 3, x: [0, 10], y: [0, 10], min_size: 2.0, max_size: 1.0}"),
        words=["obstacle_field.max_size"],
    ),
    scenario(
        "rates do not divide",
        "cross",
        with_("world: {physics_hz: 240, control_hz: 70}"),
        words=["world.control_hz", "divide"],
    ),
    scenario(
        "speed above its limit",
        "cross",
        GOOD.replace("yaw: aligned", "yaw: aligned, speed: 1.5"),
        words=["robot.max_speed"],
    ),
    scenario(
        "window without detection window",
        "cross",
        with_("perception: {detection_window: false}"),
        words=["camera.render_window"],
    ),
    # names
    scenario("name of 250 characters", "names", with_("name: " + "a" * 250), words=["name", "100"]),
    scenario("name with NUL", "names", with_('name: "a\\0b"'), words=["name"]),
    scenario("name with a backslash", "names", with_('name: "a\\\\b"'), words=["name"]),
    scenario("name with a newline", "names", with_('name: "a\\nb"'), words=["name"]),
    scenario("name with an escape", "names", with_('name: "a\\eb"'), words=["name"]),
    scenario("name as a number", "names", with_("name: 12"), words=["name"]),
    scenario(
        "description of 20000", "names", with_("description: " + "d" * 20000), words=["description"]
    ),
    # experiments
    scenario(
        "variant without label",
        "experiment",
        GOOD + VARIANTS + "    - {set: {guidance.N: 2.0}}\n",
        words=["label", "missing"],
    ),
    scenario(
        "variant with an empty label",
        "experiment",
        GOOD + VARIANTS + "    - {label: '', set: {}}\n",
        words=["label"],
    ),
    scenario(
        "duplicate variant labels",
        "experiment",
        GOOD + VARIANTS + "    - {label: a, set: {}}\n    - {label: a, set: {}}\n",
        words=["labels must differ"],
    ),
    scenario(
        "variant out of bounds",
        "experiment",
        GOOD + VARIANTS + "    - {label: a, set: {guidance.N: 0.5}}\n",
        words=["experiment.variants.0", "guidance.N"],
    ),
    scenario(
        "variant unknown key",
        "experiment",
        GOOD + VARIANTS + "    - {label: a, set: {guidance.NN: 2}}\n",
        words=["guidance.NN", "unknown key"],
    ),
    scenario(
        "variant through a value",
        "experiment",
        GOOD + VARIANTS + "    - {label: a, set: {guidance.N.x: 2}}\n",
        words=["not a section"],
    ),
    scenario(
        "variant set not a mapping",
        "experiment",
        GOOD + VARIANTS + "    - {label: a, set: [1]}\n",
        words=["experiment.variants.0.set"],
    ),
    scenario(
        "no variants",
        "experiment",
        GOOD + "experiment: {title: t, variants: []}\n",
        words=["experiment.variants"],
    ),
    scenario(
        "run a variant-bad scenario",
        "experiment",
        GOOD + VARIANTS + "    - {label: a, set: {guidance.N: 0.5}}\n",
        argv=["run", "s.yaml"],
        words=["experiment.variants.0"],
    ),
    # overrides
    override(
        "--set through a list into a scalar", "overrides", ["goal.color.0.x=1"], ["goal.color"]
    ),
    override("--set through a number", "overrides", ["goal.x.y=1"], ["goal.x", "not a section"]),
    override("--set without =", "overrides", ["guidance.N"], ["KEY=VALUE"]),
    override("--set empty key", "overrides", ["=3"], ["KEY=VALUE"]),
    override("--set empty part", "overrides", ["guidance..N=3"], ["empty part"]),
    override(
        "--set unknown key",
        "overrides",
        ["guidance.NN=4"],
        ["guidance.NN", "unknown key", "command line"],
    ),
    override("--set bad YAML value", "overrides", ["guidance.N=[1,"], ["cannot read"]),
    override(
        "--set nested value", "overrides", ["guidance.N=" + "[" * 100 + "]" * 100], ["cannot read"]
    ),
    override(
        "--set camera rate",
        "overrides",
        ["camera.rate_hz=7"],
        ["camera.rate_hz", "divide", "command line"],
    ),
    override(
        "--set index beyond the list",
        "overrides",
        ["obstacles.5.radius=1"],
        ["obstacles.5", "command line"],
    ),
    override("--set negative index", "overrides", ["goal.color.-1=1"], ["goal.color.-1"]),
    override(
        "--set motion type alone",
        "overrides",
        ["goal.motion.type=line"],
        ["goal.motion.center", "goal.motion={type: line"],
        base=CIRCLE,
    ),
    override("--set angle pi/0", "overrides", ["guidance.c=pi/0"], ["guidance.c", "command line"]),
    override("--set inf", "overrides", ["perception.los_noise=.inf"], ["perception.los_noise"]),
    override("--set a section to a number", "overrides", ["goal=3"], ["goal", "command line"]),
    Case(
        "--seed too big",
        "overrides",
        ["validate", "s.yaml", "--set", f"seed={2**64}"],
        2,
        ("seed",),
        {"s.yaml": GOOD},
    ),
    Case(
        "bundled scenario named by name",
        "overrides",
        ["validate", "chase_vision", "--set", "guidance.N=0"],
        2,
        ("pbtrack: chase_vision: guidance.N",),
    ),
    # files and commands
    Case("missing file", "files", ["validate", "nothing.yaml"], 2, ("no such file",)),
    Case(
        "misspelt bundled name", "files", ["validate", "paper/ex1_stationry"], 2, ("did you mean",)
    ),
    Case("a folder", "files", ["validate", "adir"], 2, ("folder",), {"adir/x": "a: 1\n"}),
    Case("/dev/null", "files", ["validate", "/dev/null"], 2, ("not a file",)),
    Case("a name too long for the file system", "files", ["validate", "x" * 5000], 2, ()),
    Case("run a name too long for the file system", "files", ["run", "x" * 5000], 2, ()),
    Case(
        "a suite given to run",
        "files",
        ["run", "suite.yaml"],
        2,
        ("suite", "pbtrack eval"),
        {"suite.yaml": SUITE},
    ),
    Case(
        "a bundled suite given to run", "files", ["run", "standard"], 2, ("suite", "pbtrack eval")
    ),
    Case(
        "a scenario given to eval",
        "files",
        ["eval", "s.yaml", "--out", "o"],
        2,
        ("scenario", "pbtrack run"),
        {"s.yaml": GOOD},
    ),
    Case(
        "a bundled scenario given to eval",
        "files",
        ["eval", "chase_vision", "--out", "o"],
        2,
        ("scenario", "pbtrack run"),
    ),
    Case(
        "--video without vision",
        "files",
        ["run", "s.yaml", "--video", "--out", "o"],
        2,
        ("perception.mode",),
        {"s.yaml": GOOD},
    ),
    # suites
    suite("suite seeds 1e9", SUITE.replace("seeds: 2", "seeds: 1000000000"), words=["seeds"]),
    suite(
        "suite of a million cells",
        SUITE.replace(
            "[2.0, 3.0]",
            "["
            + ", ".join(str(1 + i / 1000) for i in range(1000))
            + "]\n      guidance.heading_gain: ["
            + ", ".join(str(1 + i / 100) for i in range(1000))
            + "]",
        ),
        words=["episodes", "100000"],
    ),
    suite("suite first_seed overflows", SUITE + f"first_seed: {2**63 - 1}\n", words=["first_seed"]),
    suite(
        "suite duplicate factor values",
        SUITE.replace("[2.0, 3.0]", "[2.0, 2.0]"),
        words=["levels must differ"],
    ),
    suite(
        "suite duplicate values 2 and 2.0",
        SUITE.replace("[2.0, 3.0]", "[2, 2.0]"),
        words=["levels must differ"],
    ),
    suite(
        "suite reversed uniform",
        SUITE.replace(
            "factors:\n      guidance.N: [2.0, 3.0]",
            "samples: {count: 2, factors: {guidance.N: {uniform: [5, 1]}}}",
        ),
        words=["uniform"],
    ),
    suite(
        "suite NaN uniform",
        SUITE.replace(
            "factors:\n      guidance.N: [2.0, 3.0]",
            "samples: {count: 2, factors: {guidance.N: {uniform: [.nan, 1]}}}",
        ),
        words=["uniform"],
    ),
    suite(
        "suite bad level value",
        SUITE.replace("[2.0, 3.0]", "[2.0, 0.5]"),
        words=["blocks.0", "guidance.N"],
    ),
    suite(
        "suite unknown base",
        SUITE.replace("paper/ex1_stationary", "paper/ex9"),
        words=["blocks.0.base"],
    ),
    suite("suite without blocks", "seeds: 2\n", ["eval", "suite.yaml", "--out", "o"], ["blocks"]),
    suite("suite duplicate block names", SUITE + SUITE.split("blocks:\n")[1], words=["blocks"]),
    suite("suite repeated key", SUITE + "seeds: 3\n", words=["repeated"]),
    suite(
        "suite experiment of a plain base",
        SUITE.replace("guidance.N: [2.0, 3.0]", "runs: experiment").replace(
            "paper/ex1_stationary", "regulate_stationary"
        ),
        words=["experiment"],
    ),
    suite(
        "eval a bad suite",
        SUITE.replace("[2.0, 3.0]", "[2.0, 0.5]"),
        argv=["eval", "suite.yaml", "--out", "o"],
        words=["guidance.N"],
    ),
]


def _fault_replace(monkeypatch, tmp_path):
    def full(src, dst, *a, **k):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dst))

    monkeypatch.setattr(os, "replace", full)


def _fault_mkdir(monkeypatch, tmp_path):
    def denied(path, *a, **k):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))

    monkeypatch.setattr(os, "mkdir", denied)


def _fault_read(monkeypatch, tmp_path):
    real_open = Path.open

    def denied(self, *a, **k):
        if self.name == "s.yaml":
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(self))
        return real_open(self, *a, **k)

    monkeypatch.setattr(Path, "open", denied)


OUTPUT_CASES = [
    Case(
        "--out an existing run folder",
        "output",
        ["run", "s.yaml", "--out", "old", *SHORT],
        2,
        ("old",),
        {"s.yaml": GOOD, "old/metrics.json": "{}"},
    ),
    Case("--out empty", "output", ["run", "s.yaml", "--out", "", *SHORT], 2, (), {"s.yaml": GOOD}),
    Case(
        "--out the current folder",
        "output",
        ["run", "s.yaml", "--out", ".", *SHORT],
        2,
        (),
        {"s.yaml": GOOD},
    ),
    Case(
        "--out an existing file",
        "output",
        ["run", "s.yaml", "--out", "s.yaml", *SHORT],
        2,
        ("file",),
        {"s.yaml": GOOD},
    ),
    Case(
        "--out under a file",
        "output",
        ["run", "s.yaml", "--out", "s.yaml/x", *SHORT],
        2,
        ("s.yaml/x", "file"),
        {"s.yaml": GOOD},
    ),
    Case(
        "--out under /proc",
        "output",
        ["run", "s.yaml", "--out", "/proc/pbtrack-out", *SHORT],
        2,
        ("/proc/pbtrack-out",),
        {"s.yaml": GOOD},
    ),
    Case(
        "disk full while writing",
        "environment",
        ["run", "s.yaml", "--out", "o", *SHORT],
        1,
        ("space",),
        {"s.yaml": GOOD},
        fault=_fault_replace,
    ),
    Case(
        "permission denied making the folder",
        "output",
        ["run", "s.yaml", "--out", "o/p", *SHORT],
        2,
        ("ermission",),
        {"s.yaml": GOOD},
        fault=_fault_mkdir,
    ),
    Case(
        "scenario file unreadable",
        "environment",
        ["validate", "s.yaml"],
        1,
        ("s.yaml", "ermission"),
        {"s.yaml": GOOD},
        fault=_fault_read,
    ),
    Case(
        "eval --workers 0",
        "output",
        ["eval", "suite.yaml", "--out", "o", "--workers", "0"],
        2,
        ("--workers",),
        {"suite.yaml": SUITE},
    ),
    Case(
        "eval --resume without suite.json",
        "output",
        ["eval", "suite.yaml", "--out", "o", "--resume"],
        2,
        ("suite.json",),
        {"suite.yaml": SUITE, "o/results.jsonl": ""},
    ),
    Case(
        "eval --out under /proc",
        "output",
        ["eval", "suite.yaml", "--out", "/proc/pbtrack-eval"],
        2,
        ("/proc/pbtrack-eval", "--out"),
        {"suite.yaml": SUITE},
    ),
    Case(
        "eval --resume a folder that does not exist",
        "output",
        ["eval", "suite.yaml", "--out", "nothere", "--resume"],
        2,
        ("nothere", "nothing to resume"),
        {"suite.yaml": SUITE},
    ),
    Case(
        "eval --retry-failed without --resume",
        "output",
        ["eval", "suite.yaml", "--out", "o", "--retry-failed"],
        2,
        ("--resume",),
        {"suite.yaml": SUITE},
    ),
    Case(
        "eval --executor ray unreachable",
        "output",
        ["eval", "suite.yaml", "--out", "o", "--executor", "ray", "--address", "127.0.0.1:1"],
        2,
        (),
        {"suite.yaml": SUITE},
    ),
    Case(
        "report on a folder without results",
        "output",
        ["report", "empty"],
        2,
        ("results.jsonl",),
        {"empty/x.txt": "x"},
    ),
    Case(
        "report with a corrupt line",
        "output",
        ["report", "r"],
        2,
        ("results.jsonl",),
        {"r/results.jsonl": '{"id": "a"}\nnot json\n{"id": "b"}\n', "r/suite.json": "{}"},
    ),
    Case(
        "report with a cut UTF-8 middle line",
        "output",
        ["report", "r"],
        2,
        (),
        {"r/results.jsonl": b'{"id": "\xc3\n{"id": "b"}\n'},
    ),
    Case(
        "report with a corrupt suite.json",
        "output",
        ["report", "r"],
        2,
        (),
        {"r/results.jsonl": "", "r/suite.json": "{not json"},
    ),
    Case(
        "paper unknown experiment",
        "output",
        ["paper", "--experiment", "paper/ex9", "--out", "p"],
        2,
        ("paper/ex9",),
    ),
    Case(
        "paper bad --set",
        "output",
        ["paper", "--set", "guidance.N=0", "--out", "p"],
        2,
        ("guidance.N",),
    ),
]


def _fifo(at: str) -> Callable[[pytest.MonkeyPatch, Path], None]:
    def make(monkeypatch: pytest.MonkeyPatch, root: Path) -> None:
        (root / at).parent.mkdir(parents=True, exist_ok=True)
        os.mkfifo(root / at)

    return make


def _record(**metrics: object) -> str:
    record = {"id": "b/seed=0", "block": "b", "cell": {}, "seed": 0, "status": "ok"}
    return json.dumps({**record, "metrics": {"captured": False, **metrics}}) + "\n"


COLLIDING = """\
seeds: 1
blocks:
  - name: b
    base: paper/ex1_stationary
    factors:
      a: {"p,b=q": {guidance.N: 2.0}, "p": {guidance.N: 3.0}}
      b: {"r": {}, "q,b=r": {guidance.N: 4.0}}
"""
SHORT_GOOD = {"s.yaml": GOOD}

HUNT_CASES: list[Case] = [
    Case("argument of the wrong type", "files", ["run", "s.yaml", "--seed", "abc"], 2,
         ("--seed", "invalid int"), SHORT_GOOD),
    Case("no command at all", "files", [], 2, ("COMMAND",)),
    Case("an unknown option", "files", ["run", "s.yaml", "--bogus"], 2, ("--bogus",), SHORT_GOOD),
    Case("eval --workers 100000", "output", ["eval", "suite.yaml", "--workers", "100000"], 2,
         ("--workers", "≤"), {"suite.yaml": SUITE}),
    Case("eval --address without ray", "output",
         ["eval", "suite.yaml", "--address", "10.255.255.1:6379", "--out", "o"], 2,
         ("--executor ray",), {"suite.yaml": SUITE}),
    Case("run --out inside a run's folder", "output", ["run", "s.yaml", "--out", "r1/sub"], 2,
         ("inside", "metrics.json"), {"s.yaml": GOOD, "r1/metrics.json": "{}"}),
    Case("eval --out inside an eval folder", "output",
         ["eval", "suite.yaml", "--out", "ev/inner"], 2, ("inside", "suite.json"),
         {"suite.yaml": SUITE, "ev/suite.json": "{}"}),
    Case("run --out of 300 characters", "output", ["run", "s.yaml", "--out", "x" * 300], 2,
         ("too long",), SHORT_GOOD),
    Case("results.jsonl a FIFO", "output", ["report", "r"], 2, ("regular file",),
         fault=_fifo("r/results.jsonl")),
    Case("suite.json a FIFO on resume", "output",
         ["eval", "suite.yaml", "--out", "r", "--resume"], 2, ("regular file",),
         {"suite.yaml": SUITE, "r/results.jsonl": ""}, fault=_fifo("r/suite.json")),
    Case("a metric that is not a number", "output", ["report", "r"], 2, ("not a number",),
         {"r/results.jsonl": _record(los_rmse_in_view_deg="abc")}),
    Case("a metric that is not finite", "output", ["report", "r"], 2, ("not finite",),
         {"r/results.jsonl": _record(min_clearance=float("nan"))}),
    Case("--video at an odd image size", "cross",
         ["run", "s.yaml", "--video", "--set", "perception.mode=vision",
          "--set", "camera.width=17"], 2, ("even",), SHORT_GOOD),
    Case("the robot starts inside an obstacle", "cross", ["validate", "s.yaml"], 2,
         ("obstacles.0", "robot's start"),
         {"s.yaml": with_("obstacles: [{type: cylinder, x: 0.2, y: 0.0, radius: 0.5}]")}),
    Case("a field that cannot be placed", "cross", ["validate", "s.yaml"], 2,
         ("obstacle_field", "could not place"),
         {"s.yaml": with_("obstacle_field: {count: 500, x: [0, 1], y: [0, 1], spacing: 10}")}),
    Case("a variant overridden wrong", "experiment",
         ["validate", "paper/ex1_stationary", "--set",
          "experiment.variants.0.set.guidance.N=0.5"], 2, ("variants.0", "guidance.N")),
    Case("suite levels whose ids collide", "suite", ["validate", "suite.yaml"], 2,
         ("two episodes",), {"suite.yaml": COLLIDING}),
    Case("paper with a law its variants contradict", "experiment",
         ["paper", "--experiment", "paper/ex4_line", "--set", "guidance.law=pure_pursuit",
          "--out", "o"], 2, ("guidance.N", "variant 'N = 3' sets it")),
    Case("eval --out the current folder", "output", ["eval", "suite.yaml", "--out", ""], 2,
         ("current folder",), {"suite.yaml": SUITE}),
    Case("eval --address empty", "output",
         ["eval", "suite.yaml", "--executor", "ray", "--address", "", "--out", "o"], 2,
         ("--address", "HOST:PORT"), {"suite.yaml": SUITE}),
    Case("eval --address with a port out of range", "output",
         ["eval", "suite.yaml", "--executor", "ray", "--address", "127.0.0.1:99999", "--out",
          "o"], 2, ("--address", "1–65535"), {"suite.yaml": SUITE}),
    Case("a number YAML reads as text", "overrides",
         ["validate", "s.yaml", "--set", "world.duration=1e9"], 2,
         ("world.duration", "YAML reads 1e9 as text: write 1.0e+9"), SHORT_GOOD),
    Case("a small number YAML reads as text", "overrides",
         ["validate", "s.yaml", "--set", "world.duration=-2e-3"], 2,
         ("write -2.0e-3",), SHORT_GOOD),
    Case("report on a folder that does not exist", "output", ["report", "nothere"], 2,
         ("nothere", "does not exist")),
    Case("a misspelt command", "files", ["rn", "s.yaml"], 2, ("invalid choice: 'rn'",),
         SHORT_GOOD),
    Case("a wrong argument of a command", "files", ["run", "s.yaml", "--seed", "x"], 2,
         ("pbtrack: run: argument --seed",), SHORT_GOOD),
    Case("a 5000-character key", "overrides", ["validate", "s.yaml", "--set", "a" * 5000 + "=1"],
         2, ("unknown key",), SHORT_GOOD),
]  # fmt: skip

ALL = CASES + OUTPUT_CASES + HUNT_CASES


def _snapshot(root: Path) -> dict[str, tuple[int, int]]:
    """Every file below ``root`` with its size and modification time; empty folders are not
    results and are left out."""
    return {
        str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
        for p in root.rglob("*")
        if p.is_file() or p.is_symlink()
    }


def run_case(case: Case, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[int, str, str]:
    """Run one case in ``tmp_path``; (exit status, stderr, what changed there)."""
    for name, content in case.files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    before = _snapshot(tmp_path)
    if case.fault is not None:
        case.fault(monkeypatch, tmp_path)
    err, out = io.StringIO(), io.StringIO()
    with redirect_stderr(err), redirect_stdout(out):
        try:
            code = main(case.argv)
        except SystemExit as exc:  # argparse's own usage errors
            code = exc.code if isinstance(exc.code, int) else 2
        except BaseException as exc:
            import traceback

            traceback.print_exc(file=err)
            code = f"raised {type(exc).__name__}"
    monkeypatch.undo()
    after = _snapshot(tmp_path)
    changed = sorted(set(after.items()) ^ set(before.items()))
    return code, err.getvalue(), ", ".join(name for name, _ in changed)


def problems(case: Case, code, stderr: str, changed: str) -> list[str]:
    found = []
    lines = stderr.strip().splitlines()
    if code != case.code:
        found.append(f"exit {code}, expected {case.code}")
    if "Traceback" in stderr:
        found.append("traceback")
    if len(lines) != 1:
        found.append(f"{len(lines)} lines on stderr")
    found += [f"no {word!r}" for word in case.words if lines and word not in stderr]
    if changed:
        found.append(f"changed: {changed}")
    return found


@pytest.mark.parametrize("case", ALL, ids=[c.id for c in ALL])
def test_hostile_input_gets_one_line_and_the_right_exit_status(case, tmp_path, monkeypatch):
    code, stderr, changed = run_case(case, tmp_path, monkeypatch)
    assert not problems(case, code, stderr, changed), stderr[-2000:]


def test_a_wrong_command_is_said_with_one_prefix(tmp_path, monkeypatch):
    """``pbtrack rn`` once said ``pbtrack: pbtrack: …``."""
    code, stderr, _ = run_case(Case("rn", "files", ["rn"], 2), tmp_path, monkeypatch)
    assert code == 2 and stderr.startswith("pbtrack: argument COMMAND: invalid choice: 'rn'")


def test_the_table_is_long_enough():
    assert len(ALL) >= 110
    assert len({c.id for c in ALL}) == len(ALL)


def _counts() -> None:  # pragma: no cover (run by hand)
    import tempfile

    results = []
    for case in ALL:
        with tempfile.TemporaryDirectory() as folder:
            patch = pytest.MonkeyPatch()
            try:
                code, stderr, changed = run_case(case, Path(folder), patch)
            finally:
                patch.undo()
            os.chdir(Path(__file__).parent)
            results.append((case, problems(case, code, stderr, changed)))
    by_kind, by_code = Counter(), Counter()
    for case, found in results:
        by_kind[case.kind, not found] += 1
        by_code[case.code, not found] += 1
    print(f"{'class':<12} {'cases':>5} {'handled':>7} {'not':>4}")
    for kind in dict.fromkeys(c.kind for c in ALL):
        ok, bad = by_kind[kind, True], by_kind[kind, False]
        print(f"{kind:<12} {ok + bad:>5} {ok:>7} {bad:>4}")
    for code in sorted({c.code for c in ALL}):
        ok, bad = by_code[code, True], by_code[code, False]
        print(f"exit {code:<7} {ok + bad:>5} {ok:>7} {bad:>4}")
    handled = sum(not found for _, found in results)
    print(f"{'total':<12} {len(ALL):>5} {handled:>7} {len(ALL) - handled:>4}")
    for case, found in results:
        if found:
            print(f"NOT HANDLED {case.id}: {'; '.join(found)}")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_counts())
