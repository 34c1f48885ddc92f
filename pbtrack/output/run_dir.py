"""A run's output files (docs/user-guide.md lists them)."""

from __future__ import annotations

from pathlib import Path

from pbtrack.output.files import write_columns_csv, write_json, write_yaml
from pbtrack.output.plot_worker import Job, PlotWorker
from pbtrack.sim.runner import RunResult


def write_run(out_dir: Path, result: RunResult, plotter: PlotWorker | None = None) -> None:
    """Write ``scenario.yaml``, ``trajectory.csv``, ``path.png`` (and in vision mode
    ``frames.csv`` and ``los.png``) and, last, ``metrics.json``; the figures drawn by
    ``plotter`` (another core's process, while the tables are written) where one is given.

    Each file is written atomically; ``metrics.json`` comes last, so a folder that has it is
    complete.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    worker = plotter if plotter is not None else PlotWorker.here()
    worker.start(figures(out_dir, result))
    write_yaml(out_dir / "scenario.yaml", result.scenario.model_dump(mode="json"))
    write_columns_csv(out_dir / "trajectory.csv", result.trajectory)
    if result.frames is not None:
        write_columns_csv(out_dir / "frames.csv", result.frames)
    worker.finish()
    write_json(out_dir / "metrics.json", result.metrics)


def figures(out_dir: Path, result: RunResult) -> list[Job]:
    """A run's figures, as jobs of :mod:`pbtrack.output.plots`."""
    metrics, scenario = result.metrics, result.scenario
    outcome = "caught" if metrics["captured"] else metrics["end_reason"]
    jobs: list[Job] = []
    if result.frames is not None:
        jobs.append(("plot_los", (out_dir / "los.png", result.trajectory, scenario.name), {}))
    jobs.append(
        (
            "plot_paths",
            (
                out_dir / "path.png",
                scenario,
                [(f"robot (N={result.trajectory['N'][0]:g})", result.trajectory, result.switches)],
                f"{scenario.name}: {outcome} at t = {metrics['sim_time']:.1f} s",
            ),
            {"obstacles": result.obstacles},
        )
    )
    if result.engagement is not None:
        path = out_dir / "histogram.png"
        jobs.append(("plot_histogram", (path, result.engagement, scenario.lidar.range), {}))
    return jobs
