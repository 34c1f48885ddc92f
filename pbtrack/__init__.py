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
import importlib.machinery
import importlib.util
import sys
import types
from collections.abc import Sequence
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


def _register() -> None:
    try:
        from gymnasium.envs.registration import register, registry
    except ImportError:  # a broken Gymnasium must not break pbtrack
        return
    from pbtrack.env_ids import ENV_ID, SPLIT_IDS

    if ENV_ID not in registry:
        register(id=ENV_ID, entry_point="pbtrack.gym.env:TrackEnv")
    for split, env_id in SPLIT_IDS.items():
        if env_id not in registry:
            register(
                id=env_id, entry_point="pbtrack.gym.splits:make_split", kwargs={"split": split}
            )


class _Loader:
    """Gymnasium's own loader, which registers pbtrack's environment once it has run."""

    def __init__(self, inner: Any) -> None:
        self._inner = inner

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType | None:
        return self._inner.create_module(spec)

    def exec_module(self, module: types.ModuleType) -> None:
        self._inner.exec_module(module)
        _register()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


class _WhenGymnasiumLoads:
    """Registers ``pbtrack/Track-v0`` the moment Gymnasium is imported: a process that never
    imports it (the command line, ``pbtrack eval``'s workers) does not pay its 0.1 s."""

    def find_spec(
        self, name: str, path: Sequence[str] | None, target: types.ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if name != "gymnasium":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        if spec is not None and spec.loader is not None:
            spec.loader = _Loader(spec.loader)
        return spec


def _register_with_gymnasium() -> None:
    """``gymnasium.make("pbtrack/Track-v0", ...)`` after ``import pbtrack``, wherever
    Gymnasium (the ``gym`` extra) is installed, whichever of the two is imported first."""
    if "gymnasium" in sys.modules:
        _register()
    elif importlib.util.find_spec("gymnasium") is not None:
        sys.meta_path.insert(0, _WhenGymnasiumLoads())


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
