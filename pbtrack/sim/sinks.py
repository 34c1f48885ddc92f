"""What a run's frame sinks (the videos, the PNG frames) are given: each camera frame with
the truth beside it, and once the run is judged, how it ended."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from pbtrack.actuation.base import BaseState
from pbtrack.goal.motion import GoalState
from pbtrack.perception.estimate import LosEstimate
from pbtrack.perception.obstacles import Circle
from pbtrack.sim.judges import FrameRecord
from pbtrack.sim.tick import CameraView, Tick


@dataclass(frozen=True)
class FrameContext:
    """What a frame sink is given at each camera frame: the frame as the tracker took it,
    and the truth beside it."""

    t: float  # [s]
    camera: CameraView  # the frame, its blob and window, judged against the truth
    state: BaseState  # the robot's true pose
    goal: GoalState  # the goal's true state
    estimate: LosEstimate | None  # the tracker's σ̂ and r̂ (None while it has none)
    mode: str  # the guidance mode
    odometry: BaseState  # the robot's pose as it believes it (σ̂ is taken from it)
    circles: tuple[Circle, ...] = ()  # obstacle circles fitted to lidar, in the true world
    decoys: tuple[GoalState, ...] = ()  # each decoy's true state (``world.decoys``)

    @property
    def record(self) -> FrameRecord:
        """The frame against the truth (``frames.csv``'s row)."""
        return self.camera.record


@dataclass(frozen=True)
class Ending:
    """How a run ended, as it was judged: what a frame sink is told once, after the final
    tick and before it is closed."""

    outcome: str  # the metrics' end_reason: captured, false_capture, lost, escaped, timeout…
    t: float  # the final tick's time [s]
    range_true: float  # the true range then [m]
    capture_radius: float  # [m]
    final: FrameContext | None = None
    """The final tick's view, rendered once the run ended, where the last frame written is
    not of that tick (it ended between camera frames, or its frame came late); no
    perception looked at it. None: the last frame written is the final tick's."""


class FrameSink(Protocol):
    """Receives each camera frame of a vision run (a video or PNG writer); one that has a
    ``finish(ending: Ending)`` method (:class:`FinishingSink`) is told how the run ended."""

    def write(self, frame: FrameContext) -> None: ...


class FinishingSink(FrameSink, Protocol):
    """A frame sink that closes on how the run ended (a video's last frames)."""

    def finish(self, ending: Ending) -> None: ...


def frame_context(tick: Tick) -> FrameContext:
    """A tick with a camera frame, as the frame sinks are given it."""
    assert tick.camera is not None and tick.decision is not None
    obstacles = tick.obstacles
    circles = () if obstacles is None or obstacles.scan is None else obstacles.circles_in_world
    return FrameContext(
        tick.t,
        tick.camera,
        tick.truth.base,
        tick.truth.goal,
        tick.decision.estimate,
        tick.decision.mode.value,
        tick.observation.odometry,
        circles,
        tick.truth.decoys,
    )
