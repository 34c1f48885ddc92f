"""``pbtrack/Track-v0``: the tracking world as a Gymnasium environment.

The environment is pbtrack's :class:`~pbtrack.env.episode.Episode` with pbtrack's own
onboard stack beside it (a :class:`~pbtrack.tracker.tracker.Tracker`). The stack does what
the robot does whatever drives it: it points the camera head (unless the policy does,
``control_head=True``), estimates the goal (the ``estimate`` observation), and claims the
capture or the loss exactly as in ``pbtrack run``, so a learned policy and PN end their
episodes by the same rules and are scored by the same metrics. The policy's action replaces
only the stack's speed and yaw rate (and the head's rates with ``control_head``).

The stack's own action is in ``info["tracker_action"]`` at every step: fed back, it drives
the robot with the stack's command exactly, so PN through the environment is ``pbtrack
run`` bit for bit (scaling a command into [-1, 1] in float32 and back would change its last
bits).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec

from pbtrack import streams
from pbtrack.angles import wrap_to_pi
from pbtrack.config.load import CLI_SUFFIX
from pbtrack.config.schema import Scenario
from pbtrack.env.episode import Episode
from pbtrack.env.types import Command, Observation
from pbtrack.errors import ScenarioError
from pbtrack.gym.arguments import (
    REWARDS,
    SPACES_ARE_FIXED,
    as_strings,
    check_arguments,
    check_drawn,
    check_overrides,
    check_starts,
    episode_overrides,
    fixed_values,
    unless_set,
)
from pbtrack.gym.observations import Observations, chosen_keys
from pbtrack.gym.rewards import (
    FOLLOW_DISTANCE,
    Reward,
    StepOutcome,
    capture_terms,
    follow_terms,
)
from pbtrack.output.topview import TopDown, estimated_goal
from pbtrack.resolve import load_scenario
from pbtrack.sensors.lidar import Lidar
from pbtrack.sim.runner import Run, RunResult, fitted_circles
from pbtrack.world import World

TERMINAL = ("captured", "false_capture", "lost", "escaped", "collision")
"""End reasons that terminate an episode; ``timeout`` (``world.duration``) truncates it."""
_LIDAR_STREAM = streams.GYM_LIDAR
"""The random stream of the lidar the environment adds under the oracle."""


class TrackEnv(gym.Env[dict[str, np.ndarray], np.ndarray]):
    """A scenario of pbtrack as a Gymnasium environment.

    Args:
        scenario: a bundled scenario's name or a scenario file's path.
        overrides: dotted keys to override, as ``--set`` gives them
            (``{"camera.width": 84, "camera.height": 84}``).
        reward: ``capture``, ``follow`` (see :mod:`pbtrack.gym.rewards`), or a callable
            taking a :class:`~pbtrack.gym.rewards.StepOutcome`.
        follow_distance: the range that ``follow`` rewards holding [m].
        observations: the observation's keys, of ``image``, ``depth``, ``lidar``, ``state``
            and ``estimate`` (None: ``image`` and ``state`` under vision, ``state`` and
            ``estimate`` under the oracle, and ``lidar`` where there are obstacles). Without
            ``image`` or ``depth`` the camera renders only what pbtrack's tracker needs (a
            window of the image while tracking): 6.7× faster at 320×240.
        normalize: ``lidar``, ``state`` and ``estimate`` scaled into [-1, 1] (see the
            documentation); False gives them in metres, radians and seconds.
        depth: the depth image as ``dm`` (uint8 decimetres, 255 = 25.5 m or farther: a CNN
            policy's input), ``mm`` (uint16 millimetres) or ``m`` (float32 metres).
        starts: ``drawn``: each reset draws the start from its seed (the scenario's
            ``per_seed``, or its default ranges); ``scenario``: the scenario's own start; or
            the ranges to draw from (dotted keys to ``{uniform: [low, high]}`` or
            ``{choice: [...]}``).
        control_head: the action has the head's pan rate (and tilt rate, where the head
            tilts) after speed and yaw rate; otherwise pbtrack's head controller points it.
        end_on_collision: a new contact with an obstacle ends the episode.
        render_mode: ``rgb_array`` or None.
        render_view: what ``render()`` shows: ``topdown`` or ``onboard`` (vision only).
        record: keep the trajectory and give the run's metrics (those of ``pbtrack run``) in
            the last step's ``info["metrics"]``; False saves the recording's cost.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 60}  # noqa: RUF012
    """``render_fps``: a frame a step; the default ``world.control_hz`` (an instance has its
    scenario's)."""

    def __init__(
        self,
        scenario: str | Path = "chase_vision",
        overrides: Mapping[str, Any] | Sequence[str] | None = None,
        observations: Sequence[str] | None = None,
        normalize: bool = True,
        depth: str = "dm",
        starts: str | Mapping[str, Any] = "drawn",
        reward: str | Reward = "capture",
        follow_distance: float = FOLLOW_DISTANCE,
        control_head: bool = False,
        end_on_collision: bool = True,
        render_mode: str | None = None,
        render_view: str = "topdown",
        record: bool = True,
    ) -> None:
        flags = {"control_head": control_head, "normalize": normalize, "record": record}
        flags["end_on_collision"] = end_on_collision
        check_arguments(reward, follow_distance, render_mode, render_view, flags)
        check_overrides(overrides)
        self._starts = check_starts(starts)
        self._source = str(scenario)
        self._overrides: Mapping[str, Any] | tuple[str, ...] = (
            dict(overrides) if isinstance(overrides, Mapping) else tuple(overrides or ())
        )
        self.scenario: Scenario = self._scenario_for(observations)
        s = self.scenario
        self.vision, onboard = s.perception.mode == "vision", render_view == "onboard"
        for wants, what in ((control_head, "control_head"), (onboard, "render_view onboard")):
            if wants and not self.vision:
                raise ValueError(f"{what} needs a camera (perception.mode: vision)")
        self._reward, self._follow_distance = reward, float(follow_distance)
        self.control_head = control_head
        self.render_mode, self.render_view = render_mode, render_view
        self._record, self._end_on_collision = record, end_on_collision
        self.normalize = normalize
        """Whether ``lidar``, ``state`` and ``estimate`` are scaled into [-1, 1]."""
        self.observation_keys = keys = chosen_keys(s, observations)
        """The observation's keys (the ``Dict`` holds them sorted)."""
        self._obs = Observations(s, keys, normalize, depth)
        self._has_depth = "depth" in keys
        self._has_image = "image" in keys or self._has_depth  # whole frames rendered
        self._has_estimate = "estimate" in keys
        self._has_lidar, self._tilts = "lidar" in keys, self.vision and s.camera.tilt_rate > 0.0
        self.metadata = {**self.metadata, "render_fps": s.world.control_hz}
        self.dt = 1.0 / s.world.control_hz
        self.max_episode_steps = round(s.world.duration * s.world.control_hz) + 1
        """Steps in an episode that runs to ``world.duration`` (truncated at the last)."""
        self._fixed = fixed_values(s)
        check_drawn(self._starts, s)
        self._spec: EnvSpec | None = None
        self._limits = self._action_limits()
        self.action_space = spaces.Box(-1.0, 1.0, (len(self._limits),), np.float32)
        self.observation_space = self._obs.space
        self._world: World | None = None
        self._run: Run | None = None
        self._episode: Episode | None = None  # the run's
        self.result: RunResult | None = None
        """The last finished episode's result (with ``record``): what ``pbtrack run`` gives."""

    def _scenario_for(self, observations: Sequence[str] | None) -> Scenario:
        """The scenario; where the whole image is observed, the tracker detects in it
        (``camera.render_window: false``) rather than rendering a window of its own first,
        unless the caller sets the key: one render a frame, not two."""
        scenario = load_scenario(self._source, self._overrides)
        whole = {"image", "depth"} & set(chosen_keys(scenario, observations))
        if not whole or not scenario.camera.render_window:
            return scenario
        overrides = unless_set(self._overrides, "camera.render_window", False)
        if overrides is None:  # the caller's own
            return scenario
        self._overrides = overrides
        return load_scenario(self._source, overrides)

    @property  # type: ignore[override]
    def spec(self) -> EnvSpec:
        """The registration's spec (one of this environment's own when made directly), with
        ``max_episode_steps`` the scenario's horizon."""
        spec = self._spec or EnvSpec(id="pbtrack/Track-v0", entry_point="pbtrack.gym.env:TrackEnv")
        if spec.max_episode_steps == self.max_episode_steps:
            return spec
        return dataclasses.replace(spec, max_episode_steps=self.max_episode_steps)

    @spec.setter
    def spec(self, value: EnvSpec | None) -> None:
        self._spec = value

    def __getstate__(self) -> dict[str, Any]:
        """Copied or pickled before its first reset (or after ``close``), the environment
        is made again from its arguments; once reset, it holds a PyBullet world, which does
        not copy: a clear error at once."""
        if self._world is not None:
            raise TypeError(
                "a TrackEnv cannot be copied or pickled once reset (its PyBullet world lives "
                "in this process): make another with gymnasium.make(...) and reset it with "
                "the same seed"
            )
        return self.__dict__.copy()

    @property
    def world(self) -> World | None:
        """The PyBullet world of this environment (one client, built on the first reset)."""
        return self._world

    # -- spaces --------------------------------------------------------------------------
    def _action_limits(self) -> np.ndarray:
        s = self.scenario
        limits = [s.robot.max_speed, s.robot.max_yaw_rate]
        if self.control_head:
            limits.append(s.camera.pan_rate)
            if self._tilts:
                limits.append(s.camera.tilt_rate)
        return np.array(limits, dtype=np.float64)

    # -- the episode ---------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode: of ``seed`` when given, of a seed drawn from ``np_random``
        otherwise (fresh from the operating system's entropy until a seed is given), its
        start drawn from that seed (``starts``).

        ``options``: ``{"overrides": {...}}``, dotted keys for this episode alone (after
        the draw; not those that make the spaces or the horizon, ``FIXED_KEYS``)."""
        if seed is not None and (
            isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63
        ):
            raise ValueError(f"seed must be an integer in [0, 2**63), got {seed!r}")
        extra = episode_overrides(options)
        super().reset(seed=seed)
        episode_seed = seed if seed is not None else int(self.np_random.integers(2**63))
        self.scenario = self._episode_scenario(episode_seed, extra)
        if self._run is not None:
            self._run.close()
        if self._world is None:
            self._world = World()
        scenario = self.scenario
        onboard = self.render_mode is not None and self.render_view == "onboard"
        self._run = run = Run(
            scenario,
            self._world,
            whole_frames=self._has_image or onboard,  # whole images to show
            record=self._record,
            end_on_collision=self._end_on_collision,
        )
        observation = run.reset()
        self._episode = episode = run.episode
        assert run.own is not None
        self._tracker = run.own
        self._own_lidar = (
            Lidar(
                self._world, scenario.lidar, np.random.default_rng([scenario.seed, _LIDAR_STREAM])
            )
            if self._has_lidar and episode.lidar is None
            else None
        )
        shape = (scenario.camera.height, scenario.camera.width)
        self._image = np.zeros((*shape, 3), np.uint8)
        self._depth = self._obs.empty_depth(shape) if self._has_depth else None
        self._ranges = self._obs.lidar(np.full(scenario.lidar.rays, scenario.lidar.range))
        self._ended: str | None = None
        self._topdown: TopDown | None = None
        if self.render_mode is not None and self.render_view == "topdown":
            self._topdown = TopDown(scenario)
        self.result = None
        self._act(observation)
        info = self._info(None, self._bearing(), {})
        info["rewards"] = dict.fromkeys(REWARDS, 0.0)
        return self._gym_observation(), info

    def _episode_scenario(self, seed: int, extra: Mapping[str, Any]) -> Scenario:
        """The scenario of an episode of ``seed``: its start drawn (``starts``), then
        ``extra``; checked to keep the spaces and the horizon."""
        overrides: Mapping[str, Any] | list[str] = self._overrides
        if extra:
            mapping = self._overrides if isinstance(self._overrides, Mapping) else {}
            listed = [] if isinstance(self._overrides, Mapping) else list(self._overrides)
            overrides = {**mapping, **extra} if not listed else listed + as_strings(extra)
        drawn = self._starts != "scenario"
        ranges = None if isinstance(self._starts, str) else self._starts
        try:
            scenario = load_scenario(
                self._source, overrides, seed=seed, vary_start=drawn, starts=ranges
            )
        except ScenarioError as exc:
            raise ValueError(f"reset: {str(exc).replace(CLI_SUFFIX, ' (an override)')}") from None
        changed = [k for k, v in fixed_values(scenario).items() if self._fixed[k] != v]
        if changed:
            raise ValueError(
                f"reset: options may not change {', '.join(changed)}: {SPACES_ARE_FIXED}"
            )
        return scenario

    def step(
        self, action: np.ndarray
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        episode = self._episode
        if episode is None:
            raise RuntimeError("reset() first: the environment has no episode")
        if self._ended is not None:
            raise RuntimeError(f"the episode is over ({self._ended}); reset() starts another")
        command = self._command(action)
        before = episode.truth().target.range
        collisions = episode.collisions
        run = self._run
        assert run is not None
        observation = run.step(command)
        reason = episode.end_reason if episode.done else None
        ended = episode.done
        new_collisions = episode.collisions - collisions
        if reason is None:
            self._act(observation)
            if episode.new_collision and self._end_on_collision:  # the episode's rule
                run.step(self._stack_command)  # the tick it ended on, as a run records it
                reason = episode.end_reason
        bearing = self._bearing()
        outcome = StepOutcome(
            range_before=before,
            range_after=episode.truth().target.range,
            bearing=bearing,
            dt=0.0 if ended else self.dt,
            captured=reason == "captured",
            new_collisions=new_collisions,
        )
        terms_of = {  # both rewards' terms, once: their sums are capture_reward, follow_reward
            "capture": capture_terms(outcome),
            "follow": follow_terms(outcome, self._follow_distance),
        }
        rewards = {name: math.fsum(terms.values()) for name, terms in terms_of.items()}
        if callable(self._reward):
            chosen: dict[str, float] = {}
            reward = float(self._reward(outcome))
        else:
            chosen = terms_of[self._reward]
            reward = rewards[self._reward]
        info = self._info(reason, bearing, chosen)
        info["rewards"] = rewards
        if reason is not None:
            self._ended = reason
            if self._record:
                self.result = run.result(reason)
                info["metrics"] = dict(self.result.metrics)
        terminated = reason in TERMINAL
        truncated = reason == "timeout"
        return self._gym_observation(), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None or self._episode is None:
            return None
        episode, tracker = self._episode, self._tracker
        truth = episode.truth()
        estimate = tracker.last.estimate if tracker.last is not None else None
        mode = tracker.last.mode.value if tracker.last is not None else "navigate"
        if self.render_view == "onboard":
            from pbtrack.output.video import annotate_camera

            assert tracker.vision is not None
            if tracker.vision.last_frame is None:
                return self._image.copy()
            return annotate_camera(tracker.vision.shown(), estimate, self._observation.t, mode)
        assert self._topdown is not None
        guess = estimated_goal(estimate, self._observation.odometry, truth.base)
        circles = ()
        if tracker.obstacles.last_scan is not None:  # fitted to the lidar (not the oracle's)
            circles = fitted_circles(
                tracker, self._observation.odometry, truth.base, episode.dead_reckoning is not None
            )
        return self._topdown.draw(
            truth.base, truth.goal, episode.pan, guess, self._observation.t, mode, circles
        )

    def close(self) -> None:
        if self._run is not None:
            self._run.close()
            self._run = None
            self._episode = None
        if self._world is not None:
            self._world.close()
            self._world = None

    # -- inside a step -------------------------------------------------------------------
    def _act(self, observation: Observation) -> None:
        """The onboard stack acts on the tick's observation: its command (the head, the
        claims, its own speed and yaw rate) and what the sensors have delivered."""
        tracker = self._tracker
        vision = tracker.vision
        if self.control_head and vision is not None:  # the head is where the policy put it
            vision.pan, vision.tilt = observation.pan, observation.tilt
        self._observation = observation
        if self._topdown is not None:  # the top view's paths: every tick, drawn or not
            truth = self._episode.truth()
            mode = self._tracker.last.mode.value if self._tracker.last is not None else "navigate"
            self._topdown.record(truth.base, truth.goal, mode, truth.decoys)
        self._stack_command = command = tracker.act(observation)
        tilt = observation.tilt if command.tilt is None else command.tilt
        head = (command.pan - observation.pan, tilt - observation.tilt)
        proposed = [command.speed, command.yaw_rate]
        if self.control_head:
            proposed.append(head[0] / self.dt)
            if self._tilts:
                proposed.append(head[1] / self.dt)
        proposed_array = np.array(proposed) / self._limits  # clipped as np.clip, faster
        self._tracker_action = np.minimum(np.maximum(proposed_array, -1.0), 1.0).astype(np.float32)
        frame = vision.last_frame if vision is not None and observation.frame_due else None
        if self._has_image and frame is not None:
            self._image = frame.rgb
            if self._has_depth:
                self._depth = self._obs.depth(frame.depth)
        if self._has_lidar and observation.scan_due:
            ranges = None
            if self._own_lidar is not None:
                ranges = self._own_lidar.scan().ranges
            elif tracker.obstacles.last_scan is not None:
                ranges = tracker.obstacles.last_scan.ranges
            if ranges is not None:
                self._ranges = self._obs.lidar(ranges)

    def _command(self, action: Any) -> Command:
        """The command for this tick: the policy's speed and yaw rate (its head's rates with
        ``control_head``), the stack's head and claims otherwise."""
        stack = self._stack_command
        shape = self.action_space.shape
        own = self._tracker_action
        if (  # the stack's own action given back (TrackerPolicy): the slow checks' answer
            isinstance(action, np.ndarray)
            and action.dtype == own.dtype
            and action.shape == shape
            and action.tobytes() == own.tobytes()
            and not self.control_head
        ):
            return stack
        try:
            a = np.asarray(action)
        except (TypeError, ValueError):
            a = np.asarray(None)
        if a.dtype.kind not in "biuf":
            raise ValueError(f"the action must be {shape[0]} real numbers, got {action!r}")
        if a.shape != shape:
            raise ValueError(f"the action must have shape {shape}, got {a.shape}")
        a = a.astype(np.float64)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"the action must be finite, got {a}")
        if np.array_equal(a, self._tracker_action):  # the stack's own command, exactly
            if not self.control_head:
                return stack
            return Command(stack.speed, stack.yaw_rate, stack.pan, stack.claim, stack.tilt)
        scaled = np.minimum(np.maximum(a, -1.0), 1.0) * self._limits
        pan, tilt = stack.pan, stack.tilt
        if self.control_head:
            observation = self._observation
            pan = observation.pan + float(scaled[2]) * self.dt
            tilt = observation.tilt + float(scaled[3]) * self.dt if self._tilts else None
        return Command(float(scaled[0]), float(scaled[1]), pan, stack.claim, tilt)

    def _bearing(self) -> float:
        """The goal's true bearing off the heading (off the camera's axis with
        ``control_head``) [rad]."""
        assert self._episode is not None
        truth = self._episode.truth()
        axis = truth.base.yaw + (self._episode.pan if self.control_head else 0.0)
        return wrap_to_pi(truth.target.los - axis)

    def _gym_observation(self) -> dict[str, np.ndarray]:
        observation, keys = self._observation, self.observation_keys
        parts: dict[str, np.ndarray] = {}
        if "image" in keys:
            parts["image"] = np.array(self._image, dtype=np.uint8)
        if self._has_depth:
            parts["depth"] = self._depth.copy()
        if self._has_lidar:
            parts["lidar"] = self._ranges.copy()
        if "state" in keys:
            parts["state"] = self._obs.state(observation)
        if self._has_estimate:
            last = self._tracker.last
            estimate = last.estimate if last is not None else None
            parts["estimate"] = self._obs.estimate(estimate, observation.odometry.yaw)
        return parts

    def _info(self, reason: str | None, bearing: float, terms: dict[str, float]) -> dict[str, Any]:
        assert self._episode is not None
        episode = self._episode
        truth = episode.truth()
        decision = self._tracker.last
        return {
            "t": self._observation.t,
            "range": truth.target.range,
            "los": truth.target.los,
            "bearing": bearing,
            "collisions": episode.collisions,
            "end_reason": reason,
            "mode": decision.mode.value if decision is not None else "",
            "tracker_action": self._tracker_action.copy(),
            "reward_terms": dict(terms),
        }
