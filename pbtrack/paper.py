"""``pbtrack paper``: the paper's experiments, each with all its runs, a figure and a table."""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pbtrack.analysis import (
    closed_form_deviation,
    distance_to_path,
    path_deviation,
    predicted_final_los,
    predicted_los_at_capture,
)
from pbtrack.config.schema import Scenario, StationaryMotion
from pbtrack.errors import ScenarioError
from pbtrack.guidance.avoidance import Switch
from pbtrack.output.files import write_json, write_text
from pbtrack.output.plots import plot_paths
from pbtrack.output.run_dir import write_run
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import RunResult, run_scenario
from pbtrack.world import World

EXPERIMENTS = (
    ("paper/ex1_stationary", "Fig. 6"),
    ("paper/ex2_stationary_c", "Fig. 7"),
    ("paper/ex3_obstacle_los", "Fig. 8"),
    ("paper/ex4_line", "Fig. 9"),
    ("paper/ex5_circle", "Fig. 10"),
    ("paper/ex6_obstacle_moving", "Fig. 11, 12"),
)
"""The bundled experiment scenarios that ``pbtrack paper`` runs, with the paper's figure."""


@dataclass(frozen=True)
class KinematicReference:
    """The same run with ``robot.actuation: kinematic``, to compare a dynamic run with."""

    captured: bool
    capture_time: float | None  # [s]
    final_los: float  # [rad]
    path_deviation: float  # largest distance between the two paths at equal arc length [m]


@dataclass(frozen=True)
class RunRow:
    """One run of an experiment, checked against the paper's closed forms where they apply."""

    experiment: str
    label: str
    nav_constant: float
    c: float  # [rad]
    captured: bool
    capture_time: float | None  # [s]
    final_los: float  # [rad]
    predicted_final_los: float | None  # [rad]; stationary goal only
    los_at_capture: float | None  # [rad] where (31) reaches the capture radius; N > 1 only
    closed_form_deviation: float | None  # max |r − r(σ)| / r0 of (31); stationary, N > 1
    kinematic: KinematicReference | None = None  # the same run on the ideal robot, if compared
    switches: tuple[Switch, ...] = ()  # avoidance-mode switches, with (42)'s c
    through_point_miss: float | None = None  # distance from the (33) point to the path [m]
    collisions: int = 0

    @property
    def final_los_error(self) -> float | None:
        if self.predicted_final_los is None:
            return None
        return self.final_los - self.predicted_final_los


def experiment_runs(base: Scenario) -> list[tuple[str, dict[str, Any]]]:
    """(label, overrides) for each run of an experiment scenario; the base alone if none."""
    if base.experiment is None:
        return [(base.name, {})]
    return [(variant.label, dict(variant.set)) for variant in base.experiment.variants]


def check_run(
    experiment: str, label: str, result: RunResult, kinematic: RunResult | None = None
) -> RunRow:
    scenario, trajectory, metrics = result.scenario, result.trajectory, result.metrics
    n = scenario.guidance.N
    c = float(trajectory["c"][-1])
    stationary = isinstance(scenario.goal.motion, StationaryMotion)
    predicted = deviation = at_capture = None
    n = float(trajectory["N"][0])
    if stationary and not result.switches and (n > 1.0 or math.sin(c) == 0.0):
        predicted = predicted_final_los(trajectory)
        if n > 1.0:
            deviation = closed_form_deviation(trajectory)
            at_capture = predicted_los_at_capture(trajectory, scenario.world.capture_radius)
    point = scenario.guidance.through_point
    miss = None if point is None else distance_to_path(trajectory, *point)
    return RunRow(
        experiment,
        label,
        n,
        c,
        bool(metrics["captured"]),
        metrics["capture_time"],
        float(metrics["final_los"]),
        predicted,
        at_capture,
        deviation,
        None
        if kinematic is None
        else KinematicReference(
            bool(kinematic.metrics["captured"]),
            kinematic.metrics["capture_time"],
            float(kinematic.metrics["final_los"]),
            path_deviation(kinematic.trajectory, trajectory),
        ),
        result.switches,
        miss,
        int(metrics["collisions"]),
    )


_SPELLED = {"π": "pi", "−": "-", "–": "-", "/": "_over_", "*": "x"}
"""Characters of variant labels spelled out in folder names, so that "c = π/4" and
"c = −π/4", or "N = 2" and "N/2", get folders of their own."""


def _slug(label: str, taken: set[str]) -> str:
    """A folder name for ``label``, unlike every name in ``taken`` (then added to it)."""
    spelled = "".join(_SPELLED.get(ch, ch) for ch in label)
    base = re.sub(r"[^A-Za-z0-9.+-]+", "_", spelled).strip("_.")[:80] or "run"
    slug, n = base, 1
    while slug in taken:
        n += 1
        slug = f"{base}-{n}"
    taken.add(slug)
    return slug


def run_paper(
    out_dir: Path,
    overrides: Mapping[str, Any] | None = None,
    experiments: Sequence[str] | None = None,
    on_run: Callable[[str, str], None] | None = None,
) -> list[RunRow]:
    """Run the experiments, write per-run folders, one figure each, ``paper.md`` and ``paper.json``.

    Args:
        out_dir: where everything goes.
        overrides: dotted-key overrides applied to every run, after the variant's own.
        experiments: bundled experiment names; all of :data:`EXPERIMENTS` by default.
        on_run: called with (experiment, label) after each run (for progress).
    """
    overrides = dict(overrides or {})
    compare = overrides.get("robot.actuation") == "dynamic"
    names = list(experiments or [name for name, _ in EXPERIMENTS])
    figures = dict(EXPERIMENTS)
    rows: list[RunRow] = []
    sections: list[str] = []
    with World() as world:
        for name in names:
            base = load_scenario(name, overrides)
            runs: list[tuple[Any, ...]] = []
            obstacles: dict[object, None] = {}  # every run's obstacles, in order, once
            exp_rows: list[RunRow] = []
            folders: set[str] = set()
            for label, variant in experiment_runs(base):
                try:
                    scenario = load_scenario(name, {**variant, **overrides})
                except ScenarioError as exc:
                    raise _variant_error(exc, label, variant, overrides) from None
                result = run_scenario(scenario, world)
                folder = out_dir / Path(name).name / _slug(label, folders)
                write_run(folder, result)
                reference = None
                if compare:
                    reference = run_scenario(
                        load_scenario(
                            name, {**variant, **overrides, "robot.actuation": "kinematic"}
                        ),
                        world,
                    )
                    write_run(folder / "kinematic", reference)
                runs.append((label, result.trajectory, result.switches, result.obstacles))
                obstacles.update(dict.fromkeys(result.obstacles))
                exp_rows.append(check_run(name, label, result, reference))
                if on_run is not None:
                    on_run(name, label)
            short = Path(name).name
            title = base.experiment.title if base.experiment else base.description or name
            plot_paths(out_dir / f"{short}.png", base, runs, title, obstacles=list(obstacles))
            rows.extend(exp_rows)
            sections.append(_section(short, title, figures.get(name, ""), exp_rows))
    write_text(out_dir / "paper.md", _report(sections, overrides))
    write_json(out_dir / "paper.json", {"runs": [_row_json(r) for r in rows]})
    return rows


def _variant_error(
    exc: ScenarioError, label: str, variant: Mapping[str, Any], overrides: Mapping[str, Any]
) -> ScenarioError:
    """A variant that cannot be flown, said of the variant when the key is the variant's
    own (an experiment that sweeps N cannot fly a law that fixes N)."""
    if exc.key in variant and exc.key not in overrides:
        problem = exc.problem.removesuffix(" (set on the command line)").replace(
            "; leave it out", ""
        )
        return ScenarioError(
            exc.source,
            exc.key,
            f"{problem}; variant {label!r} sets it: this experiment cannot fly that law",
        )
    return ScenarioError(exc.source, exc.key, f"{exc.problem} (in variant {label!r})")


def _fmt(value: float | None, spec: str) -> str:
    return "—" if value is None else format(value, spec)


def _deg(value: float | None) -> float | None:
    return None if value is None else math.degrees(value)


def _section(short: str, title: str, figure: str, rows: list[RunRow]) -> str:
    compared = any(r.kinematic is not None for r in rows)
    header = (
        "| run | N | c [°] | caught | capture time [s] | final LOS [°] | predicted [°] "
        "| error [°] | (31) at the capture radius [°] | max path deviation from (31) [% r0] |"
    )
    rule = "|---|---|---|---|---|---|---|---|---|---|"
    if compared:
        header += (
            " kinematic: caught | capture time [s] | final LOS [°] "
            "| dynamic / kinematic capture time | path gap at equal arc length [m] |"
        )
        rule += "---|---|---|---|---|"
    lines = [
        f"## {title}",
        "",
        f"![{short}]({short}.png)" + (f" (the paper's {figure})" if figure else ""),
        "",
        header,
        rule,
    ]
    for r in rows:
        deviation = None if r.closed_form_deviation is None else 100 * r.closed_form_deviation
        line = (
            f"| {r.label} | {r.nav_constant:g} | {math.degrees(r.c):.3f} | "
            f"{'yes' if r.captured else 'NO'} | {_fmt(r.capture_time, '.2f')} | "
            f"{math.degrees(r.final_los):.3f} | {_fmt(_deg(r.predicted_final_los), '.3f')} | "
            f"{_fmt(_deg(r.final_los_error), '.3f')} | {_fmt(_deg(r.los_at_capture), '.3f')} | "
            f"{_fmt(deviation, '.4f')} |"
        )
        if r.kinematic is not None:
            k = r.kinematic
            ratio = (
                r.capture_time / k.capture_time
                if r.capture_time is not None and k.capture_time
                else None
            )
            line += (
                f" {'yes' if k.captured else 'NO'} | {_fmt(k.capture_time, '.2f')} | "
                f"{math.degrees(k.final_los):.3f} | {_fmt(ratio, '.4f')} | "
                f"{k.path_deviation:.3f} |"
            )
        lines.append(line)
    notes = _notes(rows)
    if notes:
        lines += ["", *notes]
    return "\n".join(lines)


def _notes(rows: list[RunRow]) -> list[str]:
    """A section's notes: each through point's N and miss, each switch of the avoidance
    mode against (42)."""
    notes = []
    for r in rows:
        if r.through_point_miss is not None:
            notes.append(
                f"- {r.label}: N = {r.nav_constant:.4f} from (33); the path passes "
                f"{100 * r.through_point_miss:.1f} cm from its point; {r.collisions} collisions."
            )
        for s in r.switches:
            expected = s.c_before + (s.n_before - s.n_after) * s.los
            what = "detour P" if s.kind == "avoid" else "back to navigation"
            notes.append(
                f"- {r.label}: {what} at t = {s.t:.2f} s, σ = {math.degrees(s.los):.3f}°: "
                f"N {s.n_before:g} → {s.n_after:g}, c {math.degrees(s.c_before):.3f}° → "
                f"{math.degrees(s.c_after):.3f}° ((42) gives {math.degrees(expected):.3f}°), "
                f"{s.side} side; {r.collisions} collisions."
            )
    return notes


def _report(sections: list[str], overrides: Mapping[str, Any]) -> str:
    header = [
        "# The paper's experiments, reproduced",
        "",
        "Made by `pbtrack paper`"
        + "".join(f" --set {k}={v}" for k, v in overrides.items())
        + ". The predicted final LOS angle is the stable equilibrium Kσ + c = 2mπ reached from "
        "σ0 by (28); the deviation is the largest distance from the path to the closed-form "
        "path r(σ) of (31) (to its nearest point, in the plane), over r0. Both apply to "
        "stationary goals only. The error is the final LOS less the equilibrium: a run caught "
        "before its LOS has converged (a small K, as Ex. 3's run A with K = 0.38) ends where "
        "(31) reaches the capture radius, the column after it, and there its error is expected.",
        "",
    ]
    return "\n".join(header) + "\n" + "\n\n".join(sections) + "\n"


def _row_json(row: RunRow) -> dict[str, Any]:
    return {
        "experiment": row.experiment,
        "label": row.label,
        "N": row.nav_constant,
        "c": row.c,
        "captured": row.captured,
        "capture_time": row.capture_time,
        "final_los": row.final_los,
        "predicted_final_los": row.predicted_final_los,
        "los_at_capture": row.los_at_capture,
        "closed_form_deviation": row.closed_form_deviation,
        "kinematic": None
        if row.kinematic is None
        else {
            "captured": row.kinematic.captured,
            "capture_time": row.kinematic.capture_time,
            "final_los": row.kinematic.final_los,
            "path_deviation": row.kinematic.path_deviation,
        },
    }
