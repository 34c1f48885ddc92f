"""One episode, run in a worker process (a local pool's or a Ray worker's).

Each worker process keeps one PyBullet world and rebuilds it for every episode, so memory
does not grow with the number of episodes (PyBullet does not free shapes on reset). An
episode that raises is returned as failed, with its error: it never stops the suite.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import time
import traceback
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from pbtrack import plugins
from pbtrack.output.folders import safe_name
from pbtrack.resolve import load_scenario
from pbtrack.sensors.lidar import set_ray_threads
from pbtrack.sim.metrics import los_error_by_range
from pbtrack.sim.runner import LogFactory, RunResult, run_scenario
from pbtrack.world import World

METRICS = (
    "captured",
    "end_reason",
    "capture_time",
    "sim_time",
    "min_range",
    "final_range",
    "path_length",
    "collisions",
    "min_clearance",
    "capture_radius",
    "los_rmse_all_deg",
    "los_rmse_in_view_deg",
    "los_p95_deg",
    "detection_rate",
    "tracking_rate",
    "wrong_target_fraction",
    "false_detections",
    "longest_loss_s",
    "render_fraction",
    "frames",
    "frames_dropped",
    "range_rmse",
    "final_los_deg",
    "time_in_avoidance",
    "avoidance_switches",
    "searches",
    "reacquisitions",
    "time_in_search",
    "back_offs",
    "circle_fit_centre_rmse",
    "circle_fit_radius_rmse",
)
"""What an episode's record keeps of its run's metrics. All are deterministic: the same
episode gives the same values on any executor. Wall time is kept apart, under ``timing``."""
RANGE_EDGES = [2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 50.0]
"""Range bins of ``los_error_by_range`` [m]."""


@functools.cache
def _world() -> World:
    """This process's one world (each worker process is a separate interpreter)."""
    set_ray_threads(1)  # the workers use the cores already
    return World()


def run_episode(spec: dict[str, Any]) -> dict[str, Any]:
    """Run the episode ``spec`` (an :class:`~pbtrack.eval.suite.Episode`'s ``spec()``) and
    return its record: the spec, ``status`` (``ok`` or ``failed``), ``metrics`` or
    ``error``, and ``timing``."""
    started = time.perf_counter()
    record: dict[str, Any] = {k: v for k, v in spec.items() if k != "log"}  # log: a worker's
    try:
        scenario = load_scenario(spec["base"], spec["overrides"], seed=spec["seed"])
        with _episode_log(spec) as (logs, name):
            result = run_scenario(scenario, _world(), logs=logs)
        record.update(status="ok", metrics=record_metrics(result))
        if name is not None:
            record["log_file"] = f"logs/{name}"
        timing = {
            "wall_time_s": result.metrics["wall_time_s"],
            "realtime_factor": result.metrics["realtime_factor"],
        }
    except (Exception, SystemExit) as exc:  # recorded, and the suite goes on
        record.update(
            status="failed",
            error=f"{type(exc).__name__}: {exc}",
            traceback=traceback.format_exc(limit=8)[-4000:],
        )
        timing = {}
    timing["episode_s"] = time.perf_counter() - started
    record["timing"] = timing
    return record


def run_registered(spec: dict[str, Any], registered: list[tuple[str, str, str]]) -> dict[str, Any]:
    """:func:`run_episode` in a process that is first given the parent's registered
    plug-ins (a Ray task's: Ray's workers are not started by pbtrack)."""
    plugins.restore(registered)
    return run_episode(spec)


LOG_SUFFIX = {"mcap": ".mcap", "rerun": ".rrd"}


@contextlib.contextmanager
def _episode_log(spec: dict[str, Any]) -> Iterator[tuple[list[LogFactory], str | None]]:
    """The episode's logger, when the suite asks for logs: written under a temporary name
    and renamed into ``logs/`` once the episode has run (a failed episode leaves none)."""
    asked = spec.get("log")
    if not asked:
        yield [], None
        return
    folder = Path(asked["folder"])
    name = safe_name(spec["id"]) + LOG_SUFFIX[asked["format"]]
    partial = folder / f".{name}.partial-{os.getpid()}"
    partial.unlink(missing_ok=True)
    if asked["format"] == "mcap":
        from pbtrack.output.mcap_log import McapLog as Log
    else:
        from pbtrack.output.rerun_log import RerunLog as Log  # type: ignore[assignment]
    try:
        yield [lambda episode: Log(partial, episode)], name
        os.replace(partial, folder / name)
    finally:
        partial.unlink(missing_ok=True)


def record_metrics(result: RunResult) -> dict[str, Any]:
    """What an episode's record keeps of its run: :data:`METRICS`, and the LOS error by
    range under vision."""
    metrics = {key: _plain(result.metrics.get(key)) for key in METRICS}
    if result.frames is not None:
        metrics["los_error_by_range"] = [
            _plain(v) for v in los_error_by_range(result.trajectory, result.frames, RANGE_EDGES)
        ]
    return metrics


def _plain(value: Any) -> Any:
    """A JSON-safe value: numpy scalars as Python numbers, non-finite floats as None."""
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
