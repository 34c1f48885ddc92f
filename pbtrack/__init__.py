"""pbtrack: a vision-in-the-loop PyBullet tracker using proportional navigation.

The Python API (its names load on first use, so that ``import pbtrack`` stays quick)::

    import pbtrack
    scenario = pbtrack.load_scenario("chase_vision", overrides={"guidance.N": 4}, seed=3)
    result = pbtrack.run(scenario)            # RunResult: .metrics, .trajectory (columns)
    result = pbtrack.run(scenario, tracker=my_policy)  # any object with act(observation)
    with pbtrack.Episode(scenario) as episode:
        tracker = pbtrack.Tracker(scenario)
        observation = episode.reset(seed=4)
        while not episode.done:
            observation = episode.step(tracker.act(observation))
    pbtrack.register("detector", "my_blob", MyDetector)  # perception.detector: my_blob
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_EXPORTS = {
    "load_scenario": "pbtrack.resolve",
    "Scenario": "pbtrack.config.schema",
    "ScenarioError": "pbtrack.errors",
    "run": "pbtrack.sim.runner",
    "RunResult": "pbtrack.sim.runner",
    "Episode": "pbtrack.env.episode",
    "Observation": "pbtrack.env.types",
    "Command": "pbtrack.env.types",
    "OracleView": "pbtrack.env.types",
    "Truth": "pbtrack.env.types",
    "Tracker": "pbtrack.tracker.tracker",
    "Decision": "pbtrack.tracker.tracker",
    "LosEstimate": "pbtrack.perception.estimate",
    "Detection": "pbtrack.perception.detector",
    "LawInput": "pbtrack.guidance.controller",
    "GoalState": "pbtrack.goal.motion",
    "PluginError": "pbtrack.errors",
    "Policy": "pbtrack.sim.runner",
    "register": "pbtrack.plugins",
}
"""Each public name and the module it lives in."""

__all__ = [
    "Command",
    "Decision",
    "Detection",
    "Episode",
    "GoalState",
    "LawInput",
    "LosEstimate",
    "Observation",
    "OracleView",
    "PluginError",
    "Policy",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "Tracker",
    "Truth",
    "__version__",
    "load_scenario",
    "register",
    "run",
]

if TYPE_CHECKING:  # for type checkers and editors; at run time the names load lazily
    from pbtrack.config.schema import Scenario
    from pbtrack.env.episode import Episode
    from pbtrack.env.types import Command, Observation, OracleView, Truth
    from pbtrack.errors import PluginError, ScenarioError
    from pbtrack.goal.motion import GoalState
    from pbtrack.guidance.controller import LawInput
    from pbtrack.perception.detector import Detection
    from pbtrack.perception.estimate import LosEstimate
    from pbtrack.plugins import register
    from pbtrack.resolve import load_scenario
    from pbtrack.sim.runner import Policy, RunResult, run
    from pbtrack.tracker.tracker import Decision, Tracker


def _register_with_gymnasium() -> None:
    """``gymnasium.make("pbtrack/Track-v0", ...)`` after ``import pbtrack``, wherever
    Gymnasium (the ``gym`` extra) is installed; nothing is imported where it is not."""
    if importlib.util.find_spec("gymnasium") is None:
        return
    try:
        from gymnasium.envs.registration import register, registry
    except ImportError:  # a broken Gymnasium must not break pbtrack
        return
    if "pbtrack/Track-v0" not in registry:
        register(id="pbtrack/Track-v0", entry_point="pbtrack.gym.env:TrackEnv")


_register_with_gymnasium()


def __dir__() -> list[str]:
    """The public API alone (not this module's own imports), for completion and ``dir``."""
    return sorted(__all__)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'pbtrack' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
