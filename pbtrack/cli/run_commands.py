"""``pbtrack run``, ``dataset``, ``validate``, ``schema``, ``scenarios`` and ``paper``."""

from __future__ import annotations

import argparse
import functools
import logging
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pbtrack.cli.exits import EXIT_OK

log = logging.getLogger("pbtrack")


def cmd_run(args: argparse.Namespace) -> int:
    from pbtrack.output.plot_worker import PlotWorker

    with PlotWorker() as plotter:  # matplotlib loads on the other core while this one runs
        return _run(args, plotter)


def _run(args: argparse.Namespace, plotter: Any) -> int:
    from pbtrack.env.placement import scenario_obstacles
    from pbtrack.errors import ScenarioError
    from pbtrack.output.folders import StagedFolder, default_folder
    from pbtrack.output.run_dir import write_run
    from pbtrack.output.video import Recording
    from pbtrack.resolve import load_scenario
    from pbtrack.sim.runner import run_scenario

    scenario = load_scenario(
        args.scenario, args.overrides, seed=args.seed, vary_start=args.vary_start
    )
    if (args.video or args.frames) and scenario.perception.mode != "vision":
        raise ScenarioError(
            args.scenario,
            "perception.mode",
            "--video and --frames record the onboard camera: they need 'vision' "
            "(add --set perception.mode=vision)",
        )
    if args.video and (scenario.camera.width % 2 or scenario.camera.height % 2):
        raise ScenarioError(
            args.scenario,
            "camera.width",
            "--video needs an even camera.width and camera.height (H.264's 4:2:0 colour) "
            f"(got {scenario.camera.width}×{scenario.camera.height})",
        )
    try:  # a random field or distractors that cannot be placed: now, naming the file
        scenario_obstacles(scenario)
    except ScenarioError as exc:
        raise ScenarioError(args.scenario, exc.key, exc.problem) from None
    makers = _run_loggers(args.log)
    out = args.out if args.out is not None else default_folder(scenario.name)
    log.info("running %s (seed %d) into %s", scenario.name, scenario.seed, out)
    with StagedFolder(out, numbered=args.out is None) as folder:
        staging = folder.staging
        with Recording(staging, scenario, args.video, args.frames) as recording:
            result = run_scenario(
                scenario,
                sinks=[recording] if args.video or args.frames else (),
                logs=[functools.partial(make, staging) for make in makers],
            )
        write_run(staging, result, plotter)
    m = result.metrics
    if m["captured"]:
        outcome = f"caught the goal at t = {m['capture_time']:.2f} s"
    else:
        outcome = (
            f"ended ({m['end_reason']}) at t = {m['sim_time']:.2f} s, "
            f"min range {m['min_range']:.2f} m"
        )
    print(
        f"{scenario.name}: {outcome}; path {m['path_length']:.1f} m, final LOS "
        f"{m['final_los_deg']:.2f}°, {m['realtime_factor']:.3g}× real time\n"
        f"outputs in {folder.path}"
    )
    return EXIT_OK


def _run_loggers(log_format: str | None) -> list[Callable[..., Any]]:
    """Makers of a run's observers, each called with the staging folder and the episode:
    the log asked for (its extra checked now, before the run) and, on a terminal,
    the progress line (nothing in a pipe, a log or CI)."""
    makers: list[Callable[..., Any]] = []
    if log_format == "mcap":
        from pbtrack.output.mcap_log import McapLog, require_foxglove

        require_foxglove()
        makers.append(lambda staging, episode: McapLog(staging / "run.mcap", episode))
    elif log_format == "rerun":
        from pbtrack.output.rerun_log import RerunLog, require_rerun

        require_rerun()
        makers.append(lambda staging, episode: RerunLog(staging / "run.rrd", episode))
    if sys.stderr.isatty():
        from pbtrack.output.progress import RunProgress

        makers.append(lambda staging, episode: RunProgress(episode, sys.stderr))
    return makers


def cmd_dataset(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from pbtrack.config.load import is_suite, read_scenario_mapping, resolve_scenario_path
    from pbtrack.env.placement import scenario_obstacles
    from pbtrack.errors import ScenarioError
    from pbtrack.eval.suite import bundled_suites, load_suite
    from pbtrack.output.dataset import CATEGORY, Coco, DatasetLog
    from pbtrack.output.folders import StagedFolder
    from pbtrack.resolve import load_scenario
    from pbtrack.sim.runner import run_scenario
    from pbtrack.world import World

    source = args.source
    a_suite = source.removesuffix(".yaml") in bundled_suites()
    if not a_suite:
        path = resolve_scenario_path(source)
        a_suite = is_suite(read_scenario_mapping(path, source))
    if a_suite:
        if args.seed is not None:
            raise ScenarioError("--seed", None, "a suite has its own seeds; leave --seed out")
        suite = load_suite(source, args.overrides)
        runs = [(e.id, load_scenario(e.base, e.overrides, seed=e.seed)) for e in suite.episodes]
    else:
        runs = [(source, load_scenario(source, args.overrides, seed=args.seed))]
    vision = [(label, s) for label, s in runs if s.perception.mode == "vision"]
    if not vision:
        raise ScenarioError(
            source, "perception.mode", "the dataset is camera frames: it needs 'vision'"
        )
    for label, scenario in vision:  # a field that cannot be placed: now, naming the episode
        try:
            scenario_obstacles(scenario)
        except ScenarioError as exc:
            raise ScenarioError(f"{source} ({label})", exc.key, exc.problem) from None
    if len(vision) < len(runs):
        left_out = len(runs) - len(vision)
        print(
            f"pbtrack: {left_out} oracle episode{'s' * (left_out > 1)} left out (no camera)",
            file=sys.stderr,
        )
    coco = Coco(f"pbtrack dataset {source}")
    with StagedFolder(args.out) as folder, World() as world:
        for label, scenario in tqdm(vision, desc="episodes", unit="episode", disable=None):
            logs = [lambda episode, label=label: DatasetLog(folder.staging, label, coco, episode)]
            run_scenario(scenario, world, logs=logs)
        coco.write(folder.staging / "annotations.json")
    images = len(coco.data["images"])
    boxes = sum(a["category_id"] == CATEGORY["id"] for a in coco.data["annotations"])
    decoys = len(coco.data["annotations"]) - boxes
    episodes = f"{len(vision)} episode{'s' * (len(vision) > 1)}"
    also = f" ({decoys} decoy boxes)" if decoys else ""
    print(f"{images} frames, {boxes} with the goal's box{also}, of {episodes}: {folder.path}")
    return EXIT_OK


def cmd_validate(args: argparse.Namespace) -> int:
    from pbtrack.eval.suite import validate_file

    print(validate_file(args.file, args.overrides))
    return EXIT_OK


def cmd_schema(args: argparse.Namespace) -> int:
    import json

    from pbtrack.config.reference import json_schema

    print(json.dumps(json_schema(), indent=2, ensure_ascii=False))
    return EXIT_OK


def cmd_scenarios(args: argparse.Namespace) -> int:
    from pbtrack.assets import bundled_scenarios
    from pbtrack.resolve import load_scenario

    names = bundled_scenarios()
    width = max(map(len, names), default=0)
    for name in names:
        description = load_scenario(name).description.strip().splitlines()
        print(f"{name:<{width}}  {description[0] if description else ''}")
    return EXIT_OK


def cmd_paper(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from pbtrack.config.load import parse_override
    from pbtrack.output.folders import StagedFolder, default_folder
    from pbtrack.paper import EXPERIMENTS, experiment_runs, run_paper
    from pbtrack.resolve import load_scenario

    overrides = dict(parse_override(text) for text in args.overrides)
    names = list(
        dict.fromkeys(n.removesuffix(".yaml") for n in args.experiments)
        if args.experiments
        else (name for name, _ in EXPERIMENTS)
    )
    total = sum(len(experiment_runs(load_scenario(name, overrides))) for name in names)
    started = time.perf_counter()
    out = args.out if args.out is not None else default_folder("paper")
    with (
        StagedFolder(out, numbered=args.out is None) as folder,
        tqdm(total=total, unit="run", disable=not sys.stderr.isatty()) as bar,
    ):

        def progress(experiment: str, label: str) -> None:
            bar.set_postfix_str(f"{Path(experiment).name} {label}")
            bar.update()
            log.info("%s: %s done", experiment, label)

        rows = run_paper(folder.staging, overrides, names, on_run=progress)
    assert folder.path is not None
    caught = sum(r.captured for r in rows)
    print(
        f"{len(rows)} runs, {caught} caught, in {time.perf_counter() - started:.1f} s\n"
        f"report: {folder.path / 'paper.md'}"
    )
    return EXIT_OK
