"""The resolve step: a validated scenario made ready to run, once, when it is loaded.

The schema (:mod:`pbtrack.config`) only validates; what needs more than one section or more
than the schema happens here, after it:

- under ``world.appearance: randomize``, the appearance keys not written are drawn from the
  seed and written in (the scenario is validated again with them);
- every plug-in the scenario names (a detector, a guidance law, a goal motion) is found in
  the registry and built once, to check it (:mod:`pbtrack.plugins`);
- a ``guidance.through_point`` must have a root of (33) from the starts.

:func:`load_scenario` and :func:`build_scenario` read, override, validate and resolve.
"""

from __future__ import annotations

import colorsys
import functools
import inspect
import math
from collections.abc import Iterable, Mapping
from copy import deepcopy
from pathlib import Path
from typing import Any

import numpy as np

from pbtrack import plugins, streams
from pbtrack.angles import los_angle
from pbtrack.config import load
from pbtrack.config.appearance import randomized
from pbtrack.config.draws import Choice, Uniform, draw
from pbtrack.config.goal import FleeWhenCloseMotion
from pbtrack.config.schema import KeyedError, Scenario, UserMotion
from pbtrack.errors import ScenarioError
from pbtrack.goal.factory import build_motion, make_goal_motion
from pbtrack.goal.reactive import takes_pursuer
from pbtrack.guidance.closed_form import through_point_n


def load_scenario(
    name_or_path: str | Path,
    overrides: Iterable[str] | Mapping[str, Any] = (),
    seed: int | None = None,
    *,
    vary_start: bool = False,
    starts: Mapping[str, Uniform | Choice] | None = None,
) -> Scenario:
    """Read, override, validate and resolve a scenario.

    Args:
        name_or_path: a file path or a bundled scenario name.
        overrides: ``KEY=VALUE`` strings (as given to ``--set``) or a mapping of dotted keys.
        seed: replaces the scenario's seed when given.
        vary_start: draw the start from the seed (:func:`start_ranges`, or ``starts``), as a
            suite's ``per_seed`` draws it; keys set in ``overrides`` keep their values.
        starts: the ranges to draw from, in place of the scenario's own.

    Raises:
        ScenarioError: naming the file, the dotted key and the problem.
    """
    path = load.resolve_scenario_path(str(name_or_path))
    source = load.source_name(str(name_or_path), path)
    data = load.read_scenario_mapping(path, source)
    name = load.default_name(path)
    pairs = (
        dict(overrides)
        if isinstance(overrides, Mapping)
        else dict(load.parse_override(text) for text in overrides)
    )
    # as given: --set's strings, not a suite's mapping, have their law keys said
    own = build_scenario(deepcopy(data), source, overrides, seed, default_name=name)
    if not vary_start and not own.per_seed:
        return own
    laws = starts if starts is not None else start_ranges(own)
    varied = _varied(data, source, pairs, own, laws, name)  # a per_seed's keys checked too
    return varied if vary_start else own


def _varied(
    data: dict[str, Any],
    source: str,
    pairs: dict[str, Any],
    own: Scenario,
    laws: Mapping[str, Uniform | Choice],
    name: str,
) -> Scenario:
    """``own`` with its start drawn from ``laws`` at its seed; a draw's key that is no key
    of the scenario, or no value it takes, is named as the ``per_seed`` key it is."""
    rng = np.random.default_rng([own.seed, streams.SUITE_STARTS])  # a suite's first draw
    refused: ScenarioError | None = None
    for _ in range(START_TRIES):  # a start inside an obstacle is drawn again
        drawn = draw(laws, rng)
        try:  # the draw first: a key the caller sets keeps the caller's value
            return build_scenario(deepcopy(data), source, {**drawn, **pairs}, own.seed, name)
        except ScenarioError as exc:
            refused = exc
            key = exc.key or ""
            named = [k for k in drawn if key == k or f"{key}.".startswith(f"{k}.")]
            named += [k for k in drawn if k.startswith(f"{key}.")]  # a section it breaks
            if named:  # the same on every draw: say so now, as the per_seed key it is
                problem = exc.problem.removesuffix(load.CLI_SUFFIX)
                where = key if key.startswith(named[0]) else named[0]
                raise ScenarioError(source, f"per_seed.{where}", problem) from None
    assert refused is not None
    raise refused


START_TRIES = 20
"""Draws of a varied start before its last error is raised (a start in an obstacle)."""


START_YAW = 0.5
"""The default varied start turns the robot's heading (and the goal's) within ± this [rad]."""
START_SHIFT = 2.0
"""... and moves the goal's start within ± this in x and in y [m]."""


def start_ranges(scenario: Scenario) -> dict[str, Uniform | Choice]:
    """The ranges a varied start of ``scenario`` draws from: its own ``per_seed``, or where
    it declares none, ``START_YAW`` and ``START_SHIFT`` about its own start: the robot's
    heading (unless ``aligned``), the goal's position, and the goal's heading where its
    motion has one."""
    if scenario.per_seed:
        return dict(scenario.per_seed)

    def about(value: float, half: float) -> Uniform:
        return Uniform(uniform=[value - half, value + half])

    ranges: dict[str, Uniform | Choice] = {}
    if scenario.robot.yaw != "aligned":
        ranges["robot.yaw"] = about(float(scenario.robot.yaw), START_YAW)
    ranges["goal.x"] = about(scenario.goal.x, START_SHIFT)
    ranges["goal.y"] = about(scenario.goal.y, START_SHIFT)
    heading = getattr(scenario.goal.motion, "heading", None)
    if isinstance(heading, float):
        ranges["goal.motion.heading"] = about(heading, START_YAW)
    return ranges


def checked(data: Mapping[str, Any], source: str, overridden: Iterable[str] = ()) -> Scenario:
    """Validate and resolve a raw mapping; the first problem becomes a ScenarioError."""
    overridden = list(overridden)
    scenario = load.validate_scenario(data, source, overridden)
    try:
        return resolve(scenario)
    except KeyedError as exc:
        raise load.scenario_error(source, exc.key, exc.problem, overridden) from None


def resolve(scenario: Scenario) -> Scenario:
    """``scenario`` ready to run: its appearance drawn where asked, its plug-ins checked.

    Raises:
        KeyedError: naming the dotted key and the problem.
    """
    if scenario.world.appearance == "randomize":
        scenario = Scenario.model_validate(randomized(scenario))
    _check_motion(scenario)
    _check_law(scenario)
    _check_detector(scenario)
    _check_goal_seen(scenario)
    _check_through_point(scenario)
    return scenario


def _check_motion(scenario: Scenario) -> None:
    """A user's goal motion, or a user's base of ``flee_when_close``, is built once: it
    must make a motion, and a base must follow a fixed path (not react to the robot)."""
    motion, key = scenario.goal.motion, "goal.motion"
    if isinstance(motion, FleeWhenCloseMotion):
        motion, key = motion.base, "goal.motion.base"
    if isinstance(motion, UserMotion):
        try:
            made = build_motion(motion.type, (scenario.goal.x, scenario.goal.y), motion.options)
        except ValueError as exc:
            raise KeyedError(f"{key}.type", str(exc)) from None
        if key.endswith("base") and made.reactive:
            raise KeyedError(
                f"{key}.type", f"{motion.type!r} reacts to the robot: a base follows a fixed path"
            )


def _check_goal_seen(scenario: Scenario) -> None:
    """Under ``vision``: pbtrack's own detector can see the goal's colour (saturated and
    bright enough for its thresholds), and the goal moves no faster than the tracker
    expects."""
    perception, goal = scenario.perception, scenario.goal
    if perception.mode != "vision":
        return
    speed = _top_speed(scenario)
    if speed > perception.goal_max_speed:
        raise KeyedError(
            "perception.goal_max_speed",
            f"the goal moves at up to {speed:.3g} m/s (goal.motion), faster than this "
            f"{perception.goal_max_speed:g} m/s: raise it",
        )
    if perception.detector != "hsv_blob":
        return
    _, saturation, value = colorsys.rgb_to_hsv(*goal.color)  # OpenCV's S and V, over 255
    least = {}
    for name in ("min_saturation", "min_value"):
        key, level = f"perception.{name}", getattr(perception, name)
        if name in perception.detector_options:
            key, level = f"perception.detector_options.{name}", perception.detector_options[name]
            if isinstance(level, bool) or not isinstance(level, int) or not 0 <= level <= 255:
                raise KeyedError(key, f"must be an integer from 0 to 255 (got {level!r})")
        least[name] = (key, level)
    seen = {"min_saturation": round(255 * saturation), "min_value": round(255 * value)}
    for name, (key, level) in least.items():
        if seen[name] < level:
            raise KeyedError(
                "goal.color",
                f"hsv_blob cannot see {list(goal.color)}: its saturation {seen['min_saturation']}"
                f" and value {seen['min_value']} (of 255) must reach {key} ({level}); give the "
                "goal a saturated colour, or a detector of your own",
            )


def _top_speed(scenario: Scenario) -> float:
    """The goal's fastest speed over the run [m/s], from its positions every 50 ms (a weave
    moves faster than its mean speed; a user's motion is measured the same way)."""
    motion = make_goal_motion(
        scenario.goal, np.random.default_rng(scenario.seed), scenario.world.duration
    )
    if takes_pursuer(motion):  # its path is not known in advance: its own top speed
        return float(getattr(motion, "top_speed", None) or 0.0)
    dt = 0.05
    path = np.array(
        [motion.state(k * dt)[:2] for k in range(int(scenario.world.duration / dt) + 1)]
    )
    steps = np.hypot(*np.diff(path, axis=0).T) / dt
    return float(np.max(steps)) if steps.size else 0.0


def _check_law(scenario: Scenario) -> None:
    guidance = scenario.guidance
    if plugins.is_built_in("law", guidance.law):
        return
    try:
        plugins.build("law", guidance.law, guidance.law_options, "yaw_rate")
    except ValueError as exc:
        raise KeyedError("guidance.law", str(exc)) from None


def _check_detector(scenario: Scenario) -> None:
    perception = scenario.perception
    own = perception.detector == "hsv_blob" and plugins.is_built_in("detector", "hsv_blob")
    if own and perception.detector_options:
        known = inspect.signature(plugins.resolve("detector", "hsv_blob")).parameters
        for key in perception.detector_options:
            if key not in known:
                raise KeyedError(
                    f"perception.detector_options.{key}",
                    f"unknown option of 'hsv_blob' (it takes {', '.join(known)})",
                )
    if not own or perception.detector_options:
        try:
            plugins.build("detector", perception.detector, perception.detector_options, "detect")
        except ValueError as exc:
            raise KeyedError("perception.detector", str(exc)) from None


def _check_through_point(scenario: Scenario) -> None:
    """(33) must have a root, from the robot's and goal's starts; otherwise the run would
    fail at its first tick."""
    point = scenario.guidance.through_point
    if point is None:
        return
    robot, goal = (scenario.robot.x, scenario.robot.y), (scenario.goal.x, scenario.goal.y)
    problem = _through_point_problem(robot, goal, point, scenario.guidance.c or 0.0)
    if problem:
        raise KeyedError("guidance.through_point", f"{problem} (got {list(point)})")


build_scenario = functools.partial(load.build_scenario, validate=checked)
"""``build_scenario(data, source, overrides=(), seed=None, default_name="")``: override
(in place), validate and resolve a scenario's raw mapping, as read from ``source``."""


@functools.lru_cache(maxsize=256)
def _through_point_problem(
    robot: tuple[float, float], goal: tuple[float, float], point: tuple[float, float], c: float
) -> str | None:
    """Why PN from ``robot`` cannot be steered through ``point`` on its way to a stationary
    goal at ``goal`` by (33), or None when it can (the same inputs as the run's solver)."""
    range0, los0 = math.dist(robot, goal), los_angle(*robot, *goal)
    if math.dist(point, goal) >= range0:
        return "must be nearer the goal than the robot's start"
    if through_point_n(range0, los0, point, goal, c) is None:
        return "no N ≥ 1 takes PN through that point (33)"
    return None
