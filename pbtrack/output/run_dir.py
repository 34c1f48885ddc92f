"""A run's output files (docs/user-guide.md lists them)."""

from __future__ import annotations

from pathlib import Path

from pbtrack.output.files import write_columns_csv, write_json, write_yaml
from pbtrack.output.plots import plot_histogram, plot_los, plot_paths
from pbtrack.sim.runner import RunResult


def write_run(out_dir: Path, result: RunResult) -> None:
    """Write ``scenario.yaml``, ``trajectory.csv``, ``path.png`` (and in vision mode
    ``frames.csv`` and ``los.png``) and, last, ``metrics.json``.

    Each file is written atomically; ``metrics.json`` comes last, so a folder that has it is
    complete.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    write_yaml(out_dir / "scenario.yaml", result.scenario.model_dump(mode="json"))
    write_columns_csv(out_dir / "trajectory.csv", result.trajectory)
    if result.frames is not None:
        write_columns_csv(out_dir / "frames.csv", result.frames)
        plot_los(out_dir / "los.png", result.trajectory, result.scenario.name)
    metrics = result.metrics
    outcome = "caught" if metrics["captured"] else metrics["end_reason"]
    plot_paths(
        out_dir / "path.png",
        result.scenario,
        [(f"robot (N={result.trajectory['N'][0]:g})", result.trajectory, result.switches)],
        f"{result.scenario.name}: {outcome} at t = {metrics['sim_time']:.1f} s",
        obstacles=result.obstacles,
    )
    if result.engagement is not None:
        plot_histogram(out_dir / "histogram.png", result.engagement, result.scenario.lidar.range)
    write_json(out_dir / "metrics.json", metrics)
