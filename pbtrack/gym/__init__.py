"""pbtrack as a Gymnasium environment: ``gymnasium.make("pbtrack/Track-v0", scenario=...)``.

Needs the optional extra: ``pip install 'pbtrack[gym]'``. ``import pbtrack`` registers the
environment wherever Gymnasium is installed; this package holds the environment
(:class:`TrackEnv`), its rewards, the policies that come with it (:class:`TrackerPolicy`,
:class:`RandomPolicy`) and the evaluation of a policy on a suite.
"""

from __future__ import annotations

try:
    import gymnasium  # noqa: F401
except ImportError as exc:  # pragma: no cover - the message is the point
    raise ImportError(
        "pbtrack.gym needs Gymnasium, an optional extra: pip install 'pbtrack[gym]'"
    ) from exc

from pbtrack.env_ids import ENV_ID
from pbtrack.gym.env import TrackEnv
from pbtrack.gym.policies import Policy, RandomPolicy, TrackerPolicy

__all__ = ["ENV_ID", "Policy", "RandomPolicy", "TrackEnv", "TrackerPolicy"]
