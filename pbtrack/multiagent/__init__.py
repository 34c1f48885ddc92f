"""pbtrack as a two-agent environment (PettingZoo's Parallel API): ``pursuer`` (the robot,
as ``pbtrack/Track-v0`` has it) against ``evader`` (the goal, driven by its own action).

Needs the optional extra: ``pip install 'pbtrack[multiagent]'``.
"""

from __future__ import annotations

try:
    import pettingzoo  # noqa: F401
except ImportError as exc:  # pragma: no cover - the message is the point
    raise ImportError(
        "pbtrack.multiagent needs PettingZoo, an optional extra: pip install 'pbtrack[multiagent]'"
    ) from exc

from pbtrack.multiagent.env import EVADER, PURSUER, TrackParallelEnv, parallel_env
from pbtrack.multiagent.evader import Commanded, RandomEvader

__all__ = ["EVADER", "PURSUER", "Commanded", "RandomEvader", "TrackParallelEnv", "parallel_env"]
